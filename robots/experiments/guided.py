"""Runs with feedback (issue 13): steering, heading hold, the backward network, a terrain, the
slope reflex and the figure-eight track, in one loop that updates its controllers between steps.

:class:`Guidance` says which features are on (validated, one line per bad value);
:class:`GuidedLoop` holds a simulation with its controllers and advances it in spans of
:data:`CONTROL_PERIOD_S`, updating the controllers before each; :func:`run_guided` builds the
simulation (the network setting, the terrain), runs the loop and returns the run's figures: the :class:`robots.experiments.runs.RunResult` of an ordinary run (:func:`robots.experiments.runs.summarize`)
and :class:`GuidedFigures` (heading, path error, the reflex's switches).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

from cpg.paper import check_network_setting
from cpg.transitions import LiveNetwork

from ..engine import DEFAULT_ENGINE
from ..model.constants import check_mapping
from ..mapping.mappings import NonFiniteTargetError
from ..features.reflex import SlopeReflex, check_reflex
from .runs import DEFAULT_SETTLE_S, RunResult, check_run_args, summarize
from ..sim.simulation import CHUNK_S, Go1Simulation, SimConfig, SimulationBlowUpError
from ..sim.steering import HeadingHold, check_turn
from ..model.terrain import check_terrain
from ..features.camera import CameraFollower
from ..features.track import PathFollower, TrackFollower, check_follow, check_track, make_track

CONTROL_PERIOD_S = CHUNK_S
"""The controllers (heading hold, track follower, reflex) are updated this often (20 Hz): the
simulation's network chunk, so a guided run whose controllers change nothing is bit-identical
to an ordinary run (spans that split a chunk shift the network's rounding by 1e-15, which the
contacts amplify within seconds; measured)."""


@dataclass(frozen=True)
class Guidance:
    """Which features a run has on. Defaults: none (an ordinary run).

    ``turn``: a constant turn input in [-1, 1] (positive: left); ``hold_heading``: heading
    feedback toward the starting heading; ``network``: "forward" or "backward"
    (cpg.paper.constants.NETWORK_SETTINGS); ``terrain``: robots.model.terrain.TERRAIN_NAMES; ``reflex``:
    None or a setting of robots.features.reflex.REFLEX_SETTINGS; ``track``: None or "figure8";
    ``follow``: what steers along the track, "pose" or "camera" (robots.features.track.FOLLOW_MODES).
    """

    turn: float | None = None
    hold_heading: bool = False
    network: str = "forward"
    terrain: str = "flat"
    reflex: str | None = None
    track: str | None = None
    follow: str = "pose"

    def __post_init__(self) -> None:
        if self.turn is not None:
            check_turn(self.turn)
        check_network_setting(self.network)
        check_terrain(self.terrain)
        if self.reflex is not None:
            check_reflex(self.reflex)
        if self.track is not None:
            check_track(self.track)
        check_follow(self.follow)
        if self.follow != "pose" and self.track is None:
            raise ValueError(f"follow {self.follow!r}: needs a track (--track figure8)")
        steering = [name for name, on in (("a turn input", self.turn is not None),
                                          ("heading hold", self.hold_heading),
                                          ("a track", self.track is not None)) if on]
        if len(steering) > 1:
            raise ValueError(f"steering: give one of a turn input, heading hold or a track, not {' and '.join(steering)}")

    @property
    def any(self) -> bool:
        return self != Guidance()


@dataclass
class GuidedFigures:
    """What a guided run measures beside the ordinary figures."""

    network: str
    terrain: str
    turn: float | None
    heading_change_rad: float
    """Unwrapped yaw at the end (or the fall) minus at the start."""
    final_heading_rad: float
    """The base's yaw at the end, in (-pi, pi]."""
    hold_heading: bool = False
    track: str | None = None
    follow: str | None = None
    """What steered along the track (robots.features.track.FOLLOW_MODES), None without a track."""
    track_completed: bool | None = None
    track_progress: float | None = None
    """Fraction of the track's length covered."""
    track_time_s: float | None = None
    """When the track was completed (None if it was not)."""
    mean_path_error_m: float | None = None
    max_path_error_m: float | None = None
    line_lost_s: float | None = None
    """The camera follower: how long the line was not seen in all (None: another follower)."""
    forks_passed: int | None = None
    """The camera follower: the forks of the track it passed (its branch plan's index)."""
    reflex: str | None = None
    reflex_switches: list = field(default_factory=list)
    """The gait changes the reflex commanded: t_s, source, target, mean_torque_nm."""

    def as_dict(self) -> dict:
        return asdict(self)


def figures_lines(f: GuidedFigures) -> list[str]:
    """The guided figures as the lines ``python -m robots run`` prints under the ordinary ones."""
    lines = [f"  network         {f.network}   terrain {f.terrain}",
             f"  heading         {f.heading_change_rad:.3f} rad change ({math.degrees(f.heading_change_rad):.1f} deg), "
             f"final {f.final_heading_rad:.3f} rad"]
    if f.track is not None:
        done = f"completed at {f.track_time_s:.2f} s" if f.track_completed else f"not completed ({100 * f.track_progress:.0f} %)"
        lines.append(f"  track           {f.track} {done}, followed by the {f.follow} follower")
        if f.line_lost_s is not None:
            lines.append(f"  camera          line not seen {f.line_lost_s:.2f} s, {f.forks_passed} forks passed")
        lines.append(f"  path error      mean {f.mean_path_error_m:.3f} m, max {f.max_path_error_m:.3f} m")
    if f.reflex is not None:
        switches = ", ".join(f"{s['source']}->{s['target']} at {s['t_s']:.2f} s" for s in f.reflex_switches)
        lines.append(f"  reflex          {f.reflex}: {switches or 'no switch'}")
    return lines


def check_guided_args(gait: str, mapping: str, duration_s: float, guidance: Guidance) -> None:
    """One-line ValueErrors for a guided run's arguments."""
    check_mapping(mapping)
    check_run_args(gait, mapping, duration_s)
    if not isinstance(guidance, Guidance):
        raise ValueError(f"guidance {guidance!r}: give a robots.experiments.guided.Guidance")
    if guidance.reflex is not None and gait == "stand":
        raise ValueError("reflex: needs a walking gait, not stand")


def make_simulation(gait: str, mapping: str, guidance: Guidance, physics_hz: float = 1000.0,
                    trace_s: float = 4.0, engine: str = DEFAULT_ENGINE) -> Go1Simulation:
    """The simulation of a guided run in ``engine``: the network setting's couplings and the terrain."""
    config = SimConfig(physics_hz=physics_hz, trace_s=trace_s, engine=engine)
    network = LiveNetwork("walk" if gait == "stand" else gait, dt_s=config.cpg_dt_s,
                          couplings=check_network_setting(guidance.network))
    return Go1Simulation(gait, mapping, config, network, terrain=guidance.terrain)


def make_follower(track: str, follow: str = "pose") -> PathFollower:
    """The follower of ``track`` (robots.features.track.TRACK_NAMES) that ``follow`` names (FOLLOW_MODES)."""
    if check_follow(follow) == "camera":
        return CameraFollower(make_track(track))
    return TrackFollower(make_track(track))


class GuidedLoop:
    """A simulation with its controllers (heading hold, track follower, reflex) from ``guidance``:
    :meth:`advance` steps it in spans of CONTROL_PERIOD_S and updates the controllers before each."""

    def __init__(self, sim: Go1Simulation, guidance: Guidance):
        self.sim = sim
        self.guidance = guidance
        self.hold = HeadingHold() if guidance.hold_heading else None
        self.follower: PathFollower | None = (
            make_follower(guidance.track, guidance.follow) if guidance.track is not None else None)
        if self.follower is not None:
            self.follower.attach(sim)
        self.reflex = SlopeReflex(check_reflex(guidance.reflex)) if guidance.reflex is not None else None
        if guidance.turn is not None:
            sim.set_steering(guidance.turn)
        if self.reflex is not None:
            self.reflex.attach(sim)
        self.completed_s: float | None = None
        """When the track was completed (None: not yet, or no track)."""

    def advance(self, span_s: float, stop_on_fall: bool = True) -> None:
        """Advance by span_s (whole physics steps), stopping early at a fall (if stop_on_fall)
        or when the track is completed. The controllers are updated at every multiple of
        CONTROL_PERIOD_S (in physics steps), however the spans are cut (the dashboard's are 10 ms)."""
        sim = self.sim
        end = sim.step_count + int(round(span_s * sim.physics_hz))
        tick = max(1, int(round(CONTROL_PERIOD_S * sim.physics_hz)))
        while sim.step_count < end and self.completed_s is None:
            if sim.step_count % tick == 0:
                for controller in (self.hold, self.follower, self.reflex):
                    if controller is not None:
                        controller.update(sim)
                if self.follower is not None and self.follower.completed:
                    self.completed_s = sim.t_s
                    break
            next_tick = (sim.step_count // tick + 1) * tick
            sim.advance((min(next_tick, end) - sim.step_count) / sim.physics_hz)
            if stop_on_fall and sim.fallen():
                break


def run_guided(gait: str = "trot", mapping: str = "fitted", duration_s: float = 20.0,
               guidance: Guidance = Guidance(), settle_s: float = DEFAULT_SETTLE_S, stop_on_fall: bool = True,
               physics_hz: float = 1000.0, keep_samples: bool = False, engine: str = DEFAULT_ENGINE,
               ) -> tuple[RunResult, GuidedFigures, dict | None]:
    """One guided run of ``duration_s`` (a track run stops when the track is completed).

    Returns the ordinary result, the guided figures and (if keep_samples) the metric arrays,
    with the reflex's signal history and the follower's history added under "reflex" and
    "track".
    """
    check_guided_args(gait, mapping, duration_s, guidance)
    result = RunResult(gait, mapping, duration_s)
    sim = make_simulation(gait, mapping, guidance, physics_hz, engine=engine)
    loop = GuidedLoop(sim, guidance)
    try:
        loop.advance(duration_s, stop_on_fall)
    except (NonFiniteTargetError, SimulationBlowUpError) as exc:
        result.error = str(exc)
    result.duration_s = sim.t_s
    summarize(sim, result, settle_s)
    yaw = sim.metrics.yaw
    figures = GuidedFigures(
        network=guidance.network, terrain=guidance.terrain, turn=guidance.turn,
        heading_change_rad=float(result.summary["heading_drift_rad"]),
        final_heading_rad=float(math.remainder(yaw[-1], 2 * math.pi)) if yaw.size else math.nan,
        hold_heading=guidance.hold_heading, track=guidance.track, reflex=guidance.reflex,
        follow=guidance.follow if guidance.track is not None else None,
    )
    follower, reflex = loop.follower, loop.reflex
    if follower is not None:
        figures.track_completed = loop.completed_s is not None
        figures.track_progress = follower.progress_m / follower.track.length_m
        figures.track_time_s = loop.completed_s
        figures.mean_path_error_m = follower.mean_path_error_m
        figures.max_path_error_m = follower.max_path_error_m
        if isinstance(follower, CameraFollower):
            figures.line_lost_s, figures.forks_passed = follower.lost_s, follower.forks_passed
    if reflex is not None:
        figures.reflex_switches = [s._asdict() for s in reflex.switches]
    samples = None
    if keep_samples:
        samples = sim.metrics.as_dict()
        if reflex is not None:
            samples["reflex"] = {k: v.tolist() for k, v in reflex.signal_history().items()}
        if follower is not None:
            rows = follower.history.snapshot()
            samples["track"] = {name: rows[:, i].tolist() for i, name in enumerate(follower.history.columns)}
    sim.close()
    return result, figures, samples
