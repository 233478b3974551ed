"""Successful intervals computed live for what is on the sliders (issue 11).

For the pair in force (the gait running now -> the chosen target) and its strategy, the
outcome map the way ``cpg windows`` draws it (the strategy without its wait, with the
pulse and pulse curve in force) from a snapshot of the live network
(:func:`cpg.outcome_maps.live_outcome_map`): the source runs on from the snapshot for four
paper periods, then N command times branch from it. It runs in a worker process of its
own (:class:`cpg.executor.Executor`, one local process: the physics thread keeps its core),
progressively (:data:`STAGES` command times), and a newer request cancels what is left of
the older one. Wiring only: the map is cpg's.
"""

from __future__ import annotations

import concurrent.futures as cf
import threading
import time
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass, field
from typing import Callable, TYPE_CHECKING

import numpy as np

from cpg.constants import Couplings
from cpg.executor import Executor
from cpg.live import LiveNetwork
from cpg.outcome_maps import OutcomeMap, live_map_tasks, map_from_rows
from cpg.plans import plan_for
from cpg.strategies import WAITING_STRATEGIES, PowerPairPulse
from cpg.transitions import SourceStart, TransitionRun
from cpg.windows import FInterval, best_window

from .probes import network_settings, params_hash

if TYPE_CHECKING:
    from .commands import SetProbe

STAGES = (32, 128, 256)
"""Command times of the coarse map and of its refinements."""
CHUNK_TRIALS = 16
"""Command times per task: a newer request cancels the tasks not yet started."""
WORKER_NICENESS = 5
"""The worker process yields the CPU to the physics thread and the browser (os.nice)."""
SETTLE_S = 0.5
"""A request waits this long for a newer one (a slider being dragged) before it runs."""


@dataclass(frozen=True)
class MapRequest:
    """What the map is computed for: a snapshot of the live network and the pair in force."""

    start: SourceStart
    source: str
    target: str
    strategy: str
    """The plan's strategy; the map runs it without its wait."""
    window: tuple[float, float] | None
    pulse: PowerPairPulse | None
    pulse_curve: str
    couplings: Couplings
    hip_drive: float
    """f^h of neuron 1 in force (with the couplings: what the page says it computed for)."""
    params_hash: str = ""
    """app.probes.params_hash of the network's parameters: the probes run with these."""

    def describe(self) -> str:
        c = self.couplings
        return (f"{self.source} -> {self.target}, {self.strategy}, f^h {self.hip_drive:g}, alpha {c.alpha:g}, "
                f"beta {c.beta:g}, gamma {c.gamma:g}, delta {c.delta:g}, pulse edges {self.pulse_curve}"
                + (f", parameters #{self.params_hash}" if self.params_hash else ""))


@dataclass(frozen=True)
class MapProgress:
    """Where the computation stands; ``outcome_map`` is the last finished stage's map."""

    request: MapRequest
    done: int
    total: int
    outcome_map: OutcomeMap | None = None
    intervals: tuple[FInterval, ...] = ()
    best: FInterval | None = None
    error: str = ""
    finished: bool = False
    wall_s: float = 0.0
    """Wall time since the request started running."""

    def text(self) -> str:
        if self.error:
            return f"successful intervals: failed ({self.error})"
        found = ", ".join(f"[{iv.low:.2f}, {iv.high:.2f}]" for iv in self.intervals) or "none"
        return (f"successful intervals: {self.done} of {self.total} commands; found {found} "
                f"(for {self.request.describe()})")


@dataclass
class _Job:
    request: MapRequest
    generation: int
    put_s: float = field(default_factory=time.perf_counter)


class LiveIntervals:
    """The worker process and the thread that feeds it; ``report`` gets each MapProgress."""

    def __init__(self, report: Callable[[MapProgress], None], run: TransitionRun = TransitionRun(),
                 stages: tuple[int, ...] = STAGES):
        self.report = report
        self.run = run
        self.stages = tuple(stages)
        self._lock = threading.Lock()
        self._wake = threading.Event()
        self._stop = threading.Event()
        self._job: _Job | None = None
        self._generation = 0
        self._executor: Executor | None = None
        self._thread = threading.Thread(target=self._serve, name="cpg8-intervals", daemon=True)

    def start(self) -> "LiveIntervals":
        self._executor = Executor(workers=1, niceness=WORKER_NICENESS).__enter__()
        self._thread.start()
        return self

    def stop(self, timeout_s: float = 10.0) -> None:
        """End now: a map in progress is dropped and its worker process terminated (a chunk may
        take minutes on a loaded machine; stopping the server does not wait for it)."""
        self._stop.set()
        self._wake.set()
        if self._executor is not None:
            self._executor.abort()
        self._thread.join(timeout_s)
        self._executor = None

    def request(self, request: MapRequest) -> None:
        """Compute for ``request`` from now on; what is left of the previous one is dropped."""
        with self._lock:
            self._generation += 1
            self._job = _Job(request, self._generation)
        self._wake.set()

    def _current(self, generation: int) -> bool:
        with self._lock:
            return generation == self._generation and not self._stop.is_set()

    def _serve(self) -> None:
        while not self._stop.is_set():
            self._wake.wait(0.5)
            self._wake.clear()
            with self._lock:
                job, self._job = self._job, None
            if job is None:
                continue
            time.sleep(max(0.0, SETTLE_S - (time.perf_counter() - job.put_s)))
            if not self._current(job.generation):
                continue
            try:
                self._compute(job)
            except Exception as exc:  # a failed map is reported, never ends the server
                self.report(MapProgress(job.request, 0, self.stages[-1], error=f"{type(exc).__name__}: {exc}",
                                        finished=True))

    def _compute(self, job: _Job) -> None:
        r, t0 = job.request, time.perf_counter()
        last: MapProgress | None = None
        rows: dict[float, dict] = {}  # by command time: the stages' grids nest, each adds times
        for n in self.stages:
            plan, settle_s, tasks = live_map_tasks(r.start, r.source, r.target, r.strategy, n, self.run, r.pulse,
                                                   r.pulse_curve, CHUNK_TRIALS, skip_times_s=tuple(rows))
            executor = self._executor
            if executor is None or not self._current(job.generation):
                return
            try:
                futures = [executor.submit(task) for task in tasks]
            except RuntimeError:  # the pool was shut down under us: stopping
                if not self._current(job.generation):
                    return
                raise
            for k, future in enumerate(futures):
                if not self._current(job.generation):
                    for f in futures[k:]:
                        f.cancel()
                    return
                try:
                    chunk_rows = future.result()
                except (cf.CancelledError, BrokenProcessPool):
                    if not self._current(job.generation):  # stopped: the worker was terminated
                        return
                    raise
                for row in chunk_rows:
                    rows[row["command_time_s"]] = row
                self.report(MapProgress(r, min(len(rows), n), n, last.outcome_map if last else None,
                                        last.intervals if last else (), last.best if last else None,
                                        wall_s=time.perf_counter() - t0))
            m = map_from_rows(plan, [rows[t] for t in sorted(rows)], settle_s, self.run)
            ivs = tuple(m.intervals())
            last = MapProgress(r, n, n, m, ivs, best_window(ivs), finished=n == self.stages[-1],
                               wall_s=time.perf_counter() - t0)
            self.report(last)


def map_request(network: LiveNetwork, probe: "SetProbe") -> MapRequest | None:
    """A snapshot of the idle ``network`` and the pair of ``probe`` (app.commands.SetProbe) as
    a request; None when the probe's target is the gait running (no pair)."""
    if probe.target == network.gait:
        return None
    plan = plan_for(network.gait, probe.target, probe.strategy, probe.pulse, probe.window,
                    pulse_curve=None if probe.pulse is not None else network.pulse_curve)
    stepper = network.stepper
    start = SourceStart(np.array(stepper.state[0]), stepper.params, stepper.step_index)
    return MapRequest(start, network.gait, probe.target, plan.strategy, plan.window, plan.pulse,
                      network.pulse_curve, network.couplings, float(network.hip.drive),
                      params_hash(network_settings(network)))


def prediction_text(progress: MapProgress | None, network: LiveNetwork, probe_target: str) -> str:
    """What the map says of the next command to ``probe_target``: it executes at F(x1) now
    (Switch, Power Pair) or where F enters the Wait window, and the map's outcome there."""
    if progress is None or progress.outcome_map is None or probe_target != progress.request.target:
        return ""
    r, f_now = progress.request, network.f_x1
    if r.strategy in WAITING_STRATEGIES and r.window is not None and not r.window[0] <= f_now <= r.window[1]:
        f_exec, where = r.window[0], f"when F(x1) enters [{r.window[0]:.2f}, {r.window[1]:.2f}]"
    else:
        f_exec, where = f_now, f"now, at F(x1) = {f_now:.2f}"
    label = predicted_outcome(progress, f_exec)
    return f"executes {where}; the map predicts {label}" if label else ""


def predicted_outcome(progress: MapProgress | None, f_x1: float) -> str | None:
    """The map's outcome for a command executed at F(x1) = f_x1 (cpg.outcome_maps.OutcomeMap.outcome_at;
    None without a map)."""
    if progress is None or progress.outcome_map is None:
        return None
    return progress.outcome_map.outcome_at(f_x1)
