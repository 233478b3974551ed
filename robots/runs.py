"""Whole runs of the Go1: one gait, or one transition, with the figures of Tables 5 and 6."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

import numpy as np

from cpg.classify import classify
from cpg.constants import GAIT_NAMES, PAPER_TRANSITIONS

from .constants import GAITS_AND_STAND, MAPPING_NAMES
from .mappings import NonFiniteTargetError
from .sim import Go1Simulation, SimulationBlowUpError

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
    """Label of the classifier (cpg.classify) on the last CLASSIFY_WINDOW_S of the hip neurons."""
    reached_target: bool | None = None
    success: bool | None = None
    """Transitions: no fall and the network reaches the target gait (Table 6)."""
    error: str | None = None
    events: list = field(default_factory=list)

    def as_dict(self) -> dict:
        return asdict(self)


def check_run_args(gait, mapping, duration_s, source=None, target=None, command_time_s=None) -> None:
    """Raise ValueError with one line naming the bad value and what is allowed."""
    if mapping not in MAPPING_NAMES:
        raise ValueError(f"mapping {mapping!r}: allowed are {', '.join(MAPPING_NAMES)}")
    if not (isinstance(duration_s, (int, float)) and math.isfinite(duration_s) and duration_s > 0):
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
    if command_time_s is None or not math.isfinite(command_time_s) or not 0 <= command_time_s < duration_s:
        raise ValueError(
            f"command time {command_time_s!r} s: allowed range is [0, {duration_s}) (before the end of the run)"
        )


SPAN_S = 0.5
"""Runs advance on an absolute grid of this span (and stop at the command time): a fall is
checked at the end of each span, so a run started from a snapshot sees the same spans."""


def drive(sim: Go1Simulation, t_end_s: float, target: str | None = None, command_time_s: float | None = None,
          stop_on_fall: bool = True) -> None:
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
            sim.network.command(target)
            commanded = True
        stop = min((k // grid + 1) * grid, end)
        if not commanded:
            stop = min(stop, cmd)
        sim.advance((stop - k) / hz)
        if stop_on_fall and sim.fallen():
            return
    if not commanded and sim.step_count >= cmd:
        sim.network.command(target)


def summarize(sim: Go1Simulation, result: RunResult, settle_s: float) -> RunResult:
    """Fill result's figures from the simulation's metrics, neuron trace and network events."""
    source, target, command_time_s = result.source, result.target, result.command_time_s
    summary = sim.metrics.summary(settle_s if source is None else max(settle_s, command_time_s or 0.0))
    result.summary = summary.as_dict()
    t, x = sim.neuron_trace()
    if t.size > 10:
        keep = t >= t[-1] - CLASSIFY_WINDOW_S
        result.final_gait = classify(t[keep], x[keep]).label
    events = getattr(sim.network, "events", [])
    result.events = [
        {"kind": getattr(e, "kind", str(e)), "t_s": getattr(e, "t_s", None), "detail": str(getattr(e, "detail", ""))}
        for e in list(events)
    ]
    if target is not None:
        result.reached_target = result.final_gait == target
        result.success = bool(result.reached_target and not summary.fallen and result.error is None)
    return result


def run(
    gait: str = "trot",
    mapping: str = "linear",
    duration_s: float = 20.0,
    source: str | None = None,
    target: str | None = None,
    command_time_s: float | None = None,
    settle_s: float = DEFAULT_SETTLE_S,
    stop_on_fall: bool = True,
    physics_hz: float = 1000.0,
    keep_samples: bool = False,
) -> tuple[RunResult, dict | None]:
    """One run. Returns the result and (if keep_samples) the metric arrays.

    A fall stops the run early when stop_on_fall; a non-finite target or a blow-up
    stops it with ``error`` set and every sample so far kept.
    """
    check_run_args(gait, mapping, duration_s, source, target, command_time_s)
    start_gait = source if source is not None else gait
    result = RunResult(start_gait if source is None else f"{source}->{target}", mapping, duration_s,
                       source, target, command_time_s)
    sim = Go1Simulation(start_gait, mapping, physics_hz=physics_hz)
    try:
        drive(sim, float(duration_s), target, command_time_s, stop_on_fall)
    except (NonFiniteTargetError, SimulationBlowUpError) as exc:
        result.error = str(exc)
    summarize(sim, result, settle_s)
    samples = sim.metrics.as_dict() if keep_samples else None
    sim.close()
    return result, samples
