"""Simulation thread (requests) and the live map's own thread (cpg8-intervals, feeding one worker process): successful intervals computed live for what is on the sliders (issue 11).

For the pair in force (the gait running now -> the chosen target) and its strategy, the
outcome map the way ``cpg windows`` draws it (the strategy without its wait, with the
pulse and pulse curve in force: :func:`cpg.sweeps.outcome_maps.plan_without_wait`) from a snapshot
of the live network (:func:`cpg.sweeps.outcome_maps.live_map_tasks`): the source runs on from the
snapshot for four paper periods, then N command times branch from it, each judged at the early
and the late check (:data:`LIVE_RUN`). It runs in a worker process of its
own (:class:`cpg.edge.executor.Executor`, one local process: the physics thread keeps its core),
progressively, and a newer request cancels what is left of the older one: first a
:data:`PREVIEW` of 128 command times at a 1 ms step (about a tenth of the work; measured against
the 0.1 ms map in docs/app-performance.md), then :data:`STAGES` command times at the live
network's own step, which replace the preview once they hold as many commands. Wiring only:
the map is cpg's.
"""

from __future__ import annotations

import concurrent.futures as cf
import threading
import time
from dataclasses import dataclass, field, replace
from typing import Callable, TYPE_CHECKING

import numpy as np

from cpg.edge import Executor
from cpg.transitions import LiveNetwork
from cpg.sweeps import live_map_tasks, map_from_rows, plan_without_wait
from cpg.transitions import plan_for
from cpg.paper import LATE_CHECK_S, STRATEGIES
from cpg.transitions import SourceStart, TransitionRun
from cpg.sweeps import best_window

from ..protocol.live_map import MapProgress, MapRequest, predicted_outcome
from .probes import network_settings, params_hash

if TYPE_CHECKING:
    from ..protocol.commands import SetProbe

LIVE_RUN = TransitionRun(late_after_s=LATE_CHECK_S)
"""Each branch judged as ``cpg windows`` judges it: the classifier's label at the early check
(EARLY_CHECK_S after the target takes effect; success, and the intervals, read from it) and at
the late check (LATE_CHECK_S: a branch unstable early and the target late is settling, the
paper's "unstable transition process"). The step is replaced by each request's."""
STAGES = (32, 128, 256)
"""Command times of the coarse map and of its refinements, at the live network's step."""


@dataclass(frozen=True)
class Preview:
    """A first, quick map: ``n_commands`` command times at the step ``dt_s`` (the run's
    start resampled onto it, cpg.transitions.runner.SourceStart.on_grid)."""

    n_commands: int = 128
    dt_s: float = 1e-3


PREVIEW = Preview()
CHUNK_TRIALS = 16
"""Command times per task. Tasks go to the worker one at a time, so a newer request starts
once the chunk in progress is done (16 trials at 0.1 ms: about 0.3 s of one core)."""
WORKER_NICENESS = 19
"""The worker process runs on what the physics thread and the browser leave (os.nice): on the
quiet machine the exact 128-command map came as fast at 19 as at 5 (docs/app-performance.md)."""
SETTLE_S = 0.5
"""A request waits this long for a newer one (a slider being dragged) before it runs."""


@dataclass
class _Job:
    request: MapRequest
    generation: int
    put_s: float = field(default_factory=time.perf_counter)


class LiveIntervals:
    """The worker process and the thread that feeds it; ``report`` gets each MapProgress."""

    def __init__(self, report: Callable[[MapProgress], None], run: TransitionRun = LIVE_RUN,
                 stages: tuple[int, ...] = STAGES, preview: Preview | None = PREVIEW):
        self.report = report
        self.run = run
        """How the trials are run and judged; its step is replaced by each request's."""
        self.stages = tuple(stages)
        self.preview = preview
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
        shown: MapProgress | None = None

        def progress(done: int, total: int, **fields) -> MapProgress:
            base = shown or MapProgress(r, 0, total)
            return MapProgress(r, done, total, base.outcome_map, base.intervals, base.best, map_dt_s=base.map_dt_s,
                               wall_s=time.perf_counter() - t0, **fields)

        if self.preview is not None and self.preview.dt_s != r.dt_s:
            run = replace(self.run, dt_s=self.preview.dt_s)
            rows = self._rows(job, r.start.on_grid(r.dt_s, run.dt_s), run, self.preview.n_commands, {}, None)
            if rows is None:
                return
            m = map_from_rows(*rows, run)
            ivs = tuple(m.intervals())
            shown = MapProgress(r, 0, self.stages[-1], m, ivs, best_window(ivs), map_dt_s=run.dt_s)
            self.report(progress(0, self.stages[-1]))
        run = replace(self.run, dt_s=r.dt_s)
        rows: dict[float, dict] = {}  # by command time: the stages' grids nest, each adds times
        for n in self.stages:
            found = self._rows(job, r.start, run, n, rows, lambda done: self.report(progress(min(done, n), n)))
            if found is None:
                return
            m = map_from_rows(*found, run)
            if shown is None or m.n_trials >= shown.outcome_map.n_trials or n == self.stages[-1]:
                ivs = tuple(m.intervals())
                shown = MapProgress(r, n, n, m, ivs, best_window(ivs), map_dt_s=run.dt_s)
            self.report(progress(n, n, finished=n == self.stages[-1]))

    def _rows(self, job: _Job, start: SourceStart, run: TransitionRun, n: int, rows: dict[float, dict],
              on_chunk: Callable[[int], None] | None):
        """The rows of an ``n``-command map through the worker, adding to ``rows`` (by command time;
        those already there are not run again); (plan, rows in time order, settle time), or None
        when a newer request or stop came first."""
        r = job.request
        plan = plan_without_wait(r.source, r.target, r.strategy, r.pulse, r.pulse_curve)
        settle_s, tasks = live_map_tasks(start, plan, n, run, CHUNK_TRIALS, skip_times_s=tuple(rows))
        for task in tasks:  # one at a time: a newer request waits for one chunk at most
            executor = self._executor
            if executor is None or not self._current(job.generation):
                return None
            try:
                chunk_rows = executor.submit(task).result()
            except (RuntimeError, cf.CancelledError):  # the pool shut down or broken (RuntimeError) under us
                if not self._current(job.generation):  # stopped: the worker was terminated
                    return None
                raise
            for row in chunk_rows:
                rows[row["command_time_s"]] = row
            if on_chunk is not None:
                on_chunk(len(rows))
        return plan, [rows[t] for t in sorted(rows)], settle_s


def map_request(network: LiveNetwork, probe: "SetProbe") -> MapRequest | None:
    """A snapshot of the idle ``network`` and the pair of ``probe`` (app.protocol.commands.SetProbe) as
    a request; None when the probe's target is the gait running (no pair)."""
    if probe.target == network.gait:
        return None
    plan = plan_for(network.gait, probe.target, probe.strategy, probe.pulse, probe.window,
                    pulse_curve=None if probe.pulse is not None else network.pulse_curve)
    stepper = network.stepper
    start = SourceStart(np.array(stepper.state[0]), stepper.params, stepper.step_index)
    return MapRequest(start, network.gait, probe.target, plan.strategy, plan.window, plan.pulse,
                      network.pulse_curve, network.couplings, float(network.hip.drive),
                      params_hash(network_settings(network)), network.dt_s)


def prediction_text(progress: MapProgress | None, network: LiveNetwork, probe_target: str) -> str:
    """What the map says of the next command to ``probe_target``: it executes at F(x1) now
    (Switch, Power Pair) or where F enters the Wait window, and the map's outcome there at the
    early check (and the late one, when the map has it)."""
    if progress is None or progress.outcome_map is None or probe_target != progress.request.target:
        return ""
    r, f_now = progress.request, network.f_x1
    if STRATEGIES[r.strategy].waits and r.window is not None and not r.window[0] <= f_now <= r.window[1]:
        f_exec, where = r.window[0], f"when F(x1) enters [{r.window[0]:.2f}, {r.window[1]:.2f}]"
    else:
        f_exec, where = f_now, f"now, at F(x1) = {f_now:.2f}"
    label = predicted_outcome(progress, f_exec)
    if not label:
        return ""
    m = progress.outcome_map
    late = "" if m.late_outcome is None else f", {m.late_outcome[m.nearest_trial(f_exec)]} at {m.late_after_s:g} s"
    return f"executes {where}; the map predicts {label} at {m.after_s:g} s{late}"
