"""Simulation thread: issue 13's features on the dashboard's running simulation: steering, heading hold, the
terrain, the slope reflex and the figure-eight track (robots.sim.steering, terrain, reflex, track).

:class:`Features` is the simulation loop's collaborator for them, on the loop's thread only. It
holds a :class:`robots.experiments.guided.GuidedLoop` (the one loop that updates controllers between
physics spans) whose controllers the page switches on and off; :meth:`Features.advance` is
what the loop advances the simulation with. What the page sees of it is a
:class:`FeatureReadout` (in the loop's readout) and a :class:`ReflexFeed` (for its plot).
"""

from __future__ import annotations

import math
from typing import Callable

from robots.experiments import Guidance, GuidedLoop, make_follower
from robots.features import ReflexSwitch, SlopeReflex, check_reflex
from robots.sim import Go1Simulation
from robots.sim import HeadingHold
from robots.features import check_follow

from ..protocol.features import FeatureReadout, ReflexFeed


def rebuilt_world(sim: Go1Simulation, terrain: str) -> Go1Simulation:
    """A new simulation on ``terrain`` with sim's network, mapping and configuration, at its
    start (network reset to its gait); ``sim`` is closed. A failure leaves ``sim`` as it was."""
    gait = "stand" if sim.standing else sim.network.gait
    new = Go1Simulation(gait, sim.mapping, sim.config, sim.network, terrain=terrain)
    try:
        new.reset(gait)
    except BaseException:
        new.close()  # no physics world left behind
        raise
    sim.close()
    return new


class Features:
    """The features the page switched on, applied to ``sim`` (see the module's docstring).

    ``say``: the loop's message line (a completed lap is reported there).
    """

    def __init__(self, sim: Go1Simulation, say: Callable[[str], None]):
        self.say = say
        self.turn = 0.0
        self.hold_heading = False
        self.track: str | None = None
        self.follow = "pose"
        self.reflex_setting: str | None = None
        self.laps = 0
        self._lap_start_s = 0.0
        self._switches_taken = 0
        self.guided = GuidedLoop(sim, Guidance())
        self.restart(sim)

    @property
    def sim(self) -> Go1Simulation:
        return self.guided.sim

    # ------------------------------------------------------------ commands
    def restart(self, sim: Go1Simulation) -> None:
        """Fresh controllers on ``sim`` at its start (after a reset or a new world), the same switches."""
        self.guided = GuidedLoop(sim, Guidance())
        self.set_reflex(self.reflex_setting)
        self._new_follower()
        self.set_hold(self.hold_heading)
        self.laps = 0

    def set_turn(self, turn: float) -> None:
        self.turn = float(turn)
        self._steer()

    def set_hold(self, enabled: bool) -> None:
        """Heading hold toward the heading at its first update (now). While a track is followed
        the follower steers and the hold waits (robots.experiments.guided.Guidance: one steering source)."""
        self.hold_heading = bool(enabled)
        self.guided.hold = HeadingHold() if enabled and self.track is None else None
        self._steer()

    def set_track(self, track: str | None, follow: str = "pose") -> None:
        """Follow ``track`` with the ``follow`` follower (the heading hold waits meanwhile) or stop;
        a waiting hold then holds the heading the robot has when the track is left, not the one
        it had before."""
        self.track, self.follow = track, check_follow(follow)
        self._new_follower()
        self.set_hold(self.hold_heading)

    def set_reflex(self, setting: str | None) -> None:
        """The reflex with these settings, reading the torques from the next step; None: off."""
        self.reflex_setting = setting
        sim = self.sim
        if setting is None:
            if self.guided.reflex is not None:
                self.guided.reflex.detach(sim)
            self.guided.reflex = None
        else:
            self.guided.reflex = SlopeReflex(check_reflex(setting))
            self.guided.reflex.attach(sim)
        self._switches_taken = 0

    def _new_follower(self) -> None:
        follower = make_follower(self.track, self.follow) if self.track is not None else None
        if follower is not None:
            follower.attach(self.sim)  # the camera's line, drawn once into each world
        self.guided.follower = follower
        self.guided.completed_s = None
        self._lap_start_s = self.sim.t_s
        self._steer()

    def _steer(self) -> None:
        """The slider's turn input when no controller steers (steering stays off until it is used)."""
        g = self.guided
        if g.hold is None and g.follower is None and (self.turn != 0.0 or self.sim.steering is not None):
            self.sim.set_steering(self.turn)

    # ------------------------------------------------------------- advance
    def advance(self, span_s: float) -> None:
        """Advance the simulation by span_s with the controllers on; a completed lap of the
        track is reported and the next lap begins."""
        g, sim = self.guided, self.sim
        end = sim.step_count + int(round(span_s * sim.physics_hz))
        g.advance(span_s, stop_on_fall=False)
        if g.completed_s is not None:
            follower = g.follower
            self.laps += 1
            self.say(f"{self.track} lap {self.laps} completed in {g.completed_s - self._lap_start_s:.1f} s, "
                     f"mean path error {follower.mean_path_error_m:.3f} m (max {follower.max_path_error_m:.3f} m)")
            self._new_follower()
            rest = end - sim.step_count
            if rest > 0:
                g.advance(rest / sim.physics_hz, stop_on_fall=False)

    def take_switches(self) -> list[ReflexSwitch]:
        """The reflex's gait changes since the last call."""
        reflex = self.guided.reflex
        if reflex is None:
            return []
        fresh = min(reflex.switch_count - self._switches_taken, len(reflex.switches))
        self._switches_taken = reflex.switch_count
        return list(reflex.switches)[len(reflex.switches) - fresh:]

    # ------------------------------------------------------------- reading
    def readout(self) -> FeatureReadout:
        g, sim = self.guided, self.sim
        if g.follower is not None:
            steering = "track follower" if self.follow == "pose" else "camera follower"
        elif g.hold is not None:
            steering = "heading hold"
        else:
            side = "left" if self.turn > 0 else "right" if self.turn < 0 else "straight"
            steering = f"turn {self.turn:+.2f} ({side})" if sim.steering is not None else "off"
        follower = g.follower
        return FeatureReadout(
            turn=self.turn, hold_heading=self.hold_heading, track=self.track, follow=self.follow, steering=steering,
            terrain=sim.world.terrain, terrain_seed=sim.world.terrain_seed, reflex=self.reflex_setting,
            reflex_gait=g.reflex.detected_gait if g.reflex is not None else None,
            reflex_switches=g.reflex.switch_count if g.reflex is not None else 0,
            track_progress=follower.progress_m / follower.track.length_m if follower is not None else math.nan,
            mean_path_error_m=follower.mean_path_error_m if follower is not None else math.nan, laps=self.laps,
        )

    def reflex_feed(self) -> ReflexFeed | None:
        reflex = self.guided.reflex
        if reflex is None:
            return None
        return ReflexFeed(reflex.signals, reflex.settings.uphill_nm, reflex.settings.downhill_nm)
