"""Whole runs of the Go1: one gait, or one transition, with the figures of Tables 5 and 6."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field


from cpg.analysis import classify
from cpg.paper import GAIT_NAMES
from cpg.paper import (
    DEFAULT_PULSE_CURVE,
    EARLY_CHECK_S,
    LATE_CHECK_S,
    PAPER_TRANSITIONS,
    check_pulse_curve,
)
from cpg.transitions import label_at, verdict

from ..engine import DEFAULT_ENGINE, check_engine
from ..model.constants import GAITS_AND_STAND, check_mapping
from ..mapping.mappings import NonFiniteTargetError
from ..sim.simulation import Go1Simulation, SimConfig, SimulationBlowUpError

DEFAULT_SETTLE_S = 3.0
"""Speeds are averaged after this time (paper: "after the neuron signals ... stabilized")."""
CLASSIFY_WINDOW_S = 3.0
"""Length of the end of the neuron trace the gait classifier reads."""


@dataclass
class RunResult:
    gait: str
    mapping: str
    duration_s: float
    source: str | None = None
    target: str | None = None
    command_time_s: float | None = None
    summary: dict = field(default_factory=dict)
    final_gait: str | None = None
    """Label of the classifier (cpg.analysis.classify) on the last CLASSIFY_WINDOW_S of the hip neurons."""
    reached_target: bool | None = None
    success: bool | None = None
    """Transitions: no fall and verdict "success" (the target at the early and the late check)."""
    error: str | None = None
    events: list = field(default_factory=list)
    pulse_curve: str | None = None
    """The Power Pair edges (cpg.paper.strategies.PULSE_CURVES): the pulse's if the transition had one,
    else the setting the run had (the input resolved, as the store's header says it)."""
    switch_time_s: float | None = None
    """Transitions: when the target gait's parameters took effect (None if they never did)."""
    early_gait: str | None = None
    """Transitions: the network's label after_s after the switch (None if the run ends before)."""
    late_gait: str | None = None
    """Transitions: the same at late_after_s."""
    verdict: str | None = None
    """Transitions: cpg.transitions.outcomes.verdict of early and late, "failure" after a fall or an error."""

    def as_dict(self) -> dict:
        return asdict(self)


def check_checks(after_s: float, late_after_s: float) -> None:
    """The early and late check times: finite, 0 < after_s < late_after_s (one line otherwise)."""
    if not (math.isfinite(after_s) and after_s > 0):
        raise ValueError(f"early check {after_s!r} s: must be a finite number > 0")
    if not (math.isfinite(late_after_s) and late_after_s > after_s):
        raise ValueError(f"late check {late_after_s!r} s: must be finite and > the early check {after_s} s")


def check_run_args(gait, mapping, duration_s, source=None, target=None, command_time_s=None) -> None:
    """Raise ValueError with one line naming the bad value and what is allowed."""
    check_mapping(mapping)
    if duration_s is not None and not (
        isinstance(duration_s, (int, float)) and math.isfinite(duration_s) and duration_s > 0
    ):
        raise ValueError(f"duration {duration_s!r} s: must be a finite number > 0")
    if (source is None) != (target is None):
        raise ValueError("transition: give both --from and --to")
    if source is None:
        if gait not in GAITS_AND_STAND:
            raise ValueError(f"gait {gait!r}: allowed are {', '.join(GAITS_AND_STAND)}")
        return
    for g in (source, target):
        if g not in GAIT_NAMES:
            raise ValueError(f"gait {g!r}: allowed are {', '.join(GAIT_NAMES)}")
    if (source, target) not in PAPER_TRANSITIONS:
        raise ValueError(f"transition {source} -> {target}: allowed are pairs of two different gaits")
    end = math.inf if duration_s is None else duration_s
    if command_time_s is None or not math.isfinite(command_time_s) or not 0 <= command_time_s < end:
        allowed = "[0, inf)" if duration_s is None else f"[0, {duration_s}) (before the end of the run)"
        raise ValueError(f"command time {command_time_s!r} s: allowed range is {allowed}")


SPAN_S = 0.5
"""Runs advance on an absolute grid of this span (and stop at the command time): a fall is
checked at the end of each span, so a run started from a snapshot sees the same spans."""


def drive(sim: Go1Simulation, t_end_s: float, target: str | None = None, command_time_s: float | None = None,
          stop_on_fall: bool = True, plan=None) -> None:
    """Advance ``sim`` to ``t_end_s``, commanding ``target`` at ``command_time_s`` (if given and
    not yet past). Times are taken on the physics step grid: the command at the first step at or
    after ``command_time_s``, the end at the nearest step. Spans end on the SPAN_S grid and at
    the command. Raises what :meth:`Go1Simulation.advance` raises."""
    hz = sim.physics_hz
    end = int(round(t_end_s * hz))
    grid = max(1, int(round(SPAN_S * hz)))
    cmd = None if target is None or command_time_s is None else int(math.ceil(command_time_s * hz - 1e-6))
    commanded = cmd is None or sim.step_count > cmd
    while sim.step_count < end:
        k = sim.step_count
        if not commanded and k >= cmd:
            sim.network.command(target, plan)
            commanded = True
        stop = min((k // grid + 1) * grid, end)
        if not commanded:
            stop = min(stop, cmd)
        sim.advance((stop - k) / hz)
        if stop_on_fall and sim.fallen():
            return
    if not commanded and sim.step_count >= cmd:
        sim.network.command(target, plan)


def drive_transition(sim: Go1Simulation, target: str, command_time_s: float, late_after_s: float = LATE_CHECK_S,
                     stop_on_fall: bool = True, plan=None) -> None:
    """Advance ``sim`` to ``command_time_s``, command ``target``, and go on until ``late_after_s``
    after the target's parameters take effect (or the wait gives up, or a fall). Spans end on
    the SPAN_S grid, as in :func:`drive`, so a run from a snapshot sees the same spans. ``plan``
    (a cpg.paper.strategies.TransitionPlan) replaces the paper's plan for the pair."""
    # to the command's physics step (the first at or after command_time_s), where drive commands
    # it; driving to command_time_s itself rounds to the nearest step and missed the command
    # when that was the step before (10 + 1/3 s)
    drive(sim, math.ceil(command_time_s * sim.physics_hz - 1e-6) / sim.physics_hz, target, command_time_s,
          stop_on_fall, plan)
    while not (stop_on_fall and sim.fallen()):
        switch_s = sim.network.switch_time_s
        if switch_s is not None:  # to the first physics step at or after the late check
            end_s = math.ceil((switch_s + late_after_s) * sim.physics_hz - 1e-6) / sim.physics_hz
            drive(sim, end_s, stop_on_fall=stop_on_fall)
            return
        if sim.network.status == "idle":  # a Wait strategy gave up: the target never took effect
            return
        drive(sim, (math.floor(sim.t_s / SPAN_S + 1e-9) + 1) * SPAN_S, stop_on_fall=stop_on_fall)


def trace_seconds(late_after_s: float) -> float:
    """Length of the neuron trace a transition run keeps so that both checks can be read."""
    return late_after_s + 1.0


def summarize(sim: Go1Simulation, result: RunResult, settle_s: float, after_s: float = EARLY_CHECK_S,
              late_after_s: float = LATE_CHECK_S) -> RunResult:
    """Fill result's figures from the simulation's metrics, neuron trace and network events."""
    source, target, command_time_s = result.source, result.target, result.command_time_s
    summary = sim.metrics.summary(settle_s if source is None else max(settle_s, command_time_s or 0.0))
    result.summary = summary.as_dict()
    t, x, _ = sim.neuron_trace()
    if t.size > 10:
        keep = t >= t[-1] - CLASSIFY_WINDOW_S
        result.final_gait = classify(t[keep], x[keep]).label
    result.events = [{"kind": e.kind, "t_s": e.t_s, "detail": e.detail} for e in list(sim.network.events)]
    plan = sim.network.plan
    # The curve of the pulse the transition used, else the setting in force (the input resolved).
    result.pulse_curve = plan.pulse.curve if plan is not None and plan.pulse is not None else sim.network.pulse_curve
    if target is not None:
        result.reached_target = result.final_gait == target
        result.switch_time_s = sim.network.switch_time_s
        if result.switch_time_s is not None:
            result.early_gait = label_at(t, x, result.switch_time_s, after_s)
            result.late_gait = label_at(t, x, result.switch_time_s, late_after_s)
        judged = verdict(result.early_gait, result.late_gait, target)
        result.verdict = "failure" if (summary.fallen or result.error is not None) else judged
        result.success = result.verdict == "success"
    return result


PHYSICS_HZ_RANGE = (100.0, 20000.0)
"""Physics rates a run accepts (Hz)."""


@dataclass(frozen=True)
class RunSpec:
    """One run of the Go1, validated (one line per bad value): ``gait`` for ``duration_s``, or
    the transition ``source`` -> ``target`` commanded at ``command_time_s`` (``duration_s``
    None: until ``late_after_s`` after its target takes effect). The early and late labels are
    read ``after_s`` and ``late_after_s`` after that; metrics skip the first ``settle_s``."""

    gait: str = "trot"
    mapping: str = "linear"
    duration_s: float | None = 20.0
    source: str | None = None
    target: str | None = None
    command_time_s: float | None = None
    settle_s: float = DEFAULT_SETTLE_S
    stop_on_fall: bool = True
    """A fall ends the run."""
    physics_hz: float = 1000.0
    pulse_curve: str = DEFAULT_PULSE_CURVE
    after_s: float = EARLY_CHECK_S
    late_after_s: float = LATE_CHECK_S
    engine: str = DEFAULT_ENGINE
    """The physics engine (robots.engine.ENGINES)."""

    def __post_init__(self) -> None:
        check_engine(self.engine)
        check_pulse_curve(self.pulse_curve)
        check_checks(self.after_s, self.late_after_s)
        if self.duration_s is None and self.target is None:
            raise ValueError("duration None: allowed only for a transition (--from/--to)")
        check_run_args(self.gait, self.mapping, self.duration_s, self.source, self.target, self.command_time_s)
        if not (math.isfinite(self.settle_s) and self.settle_s >= 0):
            raise ValueError(f"settle {self.settle_s} s: must be >= 0")
        lo, hi = PHYSICS_HZ_RANGE
        if not lo <= self.physics_hz <= hi:
            raise ValueError(f"physics rate {self.physics_hz} Hz: allowed range is [{lo:g}, {hi:g}]")


def run(spec: RunSpec, keep_samples: bool = False) -> tuple[RunResult, dict | None]:
    """One run (:class:`RunSpec`). Returns the result and (if ``keep_samples``) the metric arrays.

    A transition with ``duration_s`` None runs until ``late_after_s`` after its target takes
    effect (:func:`drive_transition`); its labels are read where the run reaches the checks.
    A fall stops the run early when ``stop_on_fall``; a non-finite target or a blow-up stops it
    with ``error`` set and every sample so far kept.
    """
    gait, mapping, duration_s, source, target = spec.gait, spec.mapping, spec.duration_s, spec.source, spec.target
    command_time_s, settle_s, stop_on_fall = spec.command_time_s, spec.settle_s, spec.stop_on_fall
    after_s, late_after_s = spec.after_s, spec.late_after_s
    start_gait = source if source is not None else gait
    result = RunResult(start_gait if source is None else f"{source}->{target}", mapping, duration_s,
                       source, target, command_time_s)
    if target is None:
        trace_s = 4.0
    else:  # long enough to read both checks
        trace_s = trace_seconds(late_after_s) if duration_s is None else max(4.0, float(duration_s))
    sim = Go1Simulation(start_gait, mapping, SimConfig(physics_hz=spec.physics_hz, trace_s=trace_s, engine=spec.engine))
    sim.network.pulse_curve = spec.pulse_curve
    try:
        if duration_s is None:
            drive_transition(sim, target, command_time_s, late_after_s, stop_on_fall)
        else:
            drive(sim, float(duration_s), target, command_time_s, stop_on_fall)
    except (NonFiniteTargetError, SimulationBlowUpError) as exc:
        result.error = str(exc)
    result.duration_s = sim.t_s
    summarize(sim, result, settle_s, after_s, late_after_s)
    samples = sim.metrics.as_dict() if keep_samples else None
    sim.close()
    return result, samples
