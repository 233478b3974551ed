"""Steering: a turn input that scales the joint excursion of each side's legs (issue 13).

Open loop, the network gives all four legs the same excursion and the Go1 goes straight
(and drifts). The authors' released implementation steers with one speed ratio per neuron,
smoothed over a window and clipped to a range, that scales that leg's joint excursion;
their ratios are equal on each side. Ours (our numbers, measured in
docs/robots-reproduction.md, "Steering"):

* a turn input ``turn`` in [-1, 1], positive to the left (yaw grows, counter-clockwise seen
  from above), shortens the inner side (ratio ``1 - INNER_RATIO_SPAN |turn|``) and lengthens the
  outer side (``1 + OUTER_RATIO_SPAN |turn|``); or the two ratios are given directly;
* each ratio is clipped to :data:`RATIO_RANGE`, then averaged over the last
  :data:`SMOOTHING_WINDOW_S` of physics steps (a step of the input becomes a ramp);
* the ratio r of a leg scales the excursion of its thigh and calf about the standing pose:
  q = q_stand + r (q_mapped - q_stand).

:class:`Steering` holds the input and the window; :class:`robots.sim.simulation.Go1Simulation` applies it
to every chunk of targets (``Go1Simulation.set_steering``). :class:`HeadingHold` is the
heading feedback: a proportional turn input toward a target heading, read from the base.
"""

from __future__ import annotations

import math
from typing import Protocol

import numpy as np

from cpg.paper import LEG_OF_PAIR

from ..engine import PhysicsWorld
from ..model.frames import roll_pitch_yaw_xyzw

INNER_RATIO_SPAN = 0.6
"""The inner side's ratio falls by this per unit of |turn| (turn 1: 0.4)."""
OUTER_RATIO_SPAN = 0.2
"""The outer side's ratio grows by this per unit of |turn| (turn 1: 1.2). Measured with the fitted
trot (docs/robots-reproduction.md, "Steering"): a shorter inner side turns faster than a longer
outer one (0.4/1.2: 23 deg/s at 0.41 m/s; 0.6/1.4: 17 deg/s)."""
RATIO_RANGE = (0.2, 1.5)
"""Side ratios are clipped to this range (the authors clip theirs to [0.6, 1.2] around 0.8)."""
SMOOTHING_WINDOW_S = 0.5
"""The ratios are the mean of the clipped input over this window (moving average)."""
TURN_LIMIT = 1.0
"""|turn| may not exceed this."""

LEFT_NEURONS = np.array([leg.startswith("L") for leg in LEG_OF_PAIR] * 2)
"""Which of neurons 1-8 (0-based index) drive a left leg: pairs 1/5 LH and 4/8 LF."""


def check_turn(turn: float) -> float:
    """``turn`` as a float if finite and within [-TURN_LIMIT, TURN_LIMIT], else a one-line ValueError."""
    try:
        value = float(turn)
    except (TypeError, ValueError):
        raise ValueError(f"turn {turn!r}: give a number in [-{TURN_LIMIT:g}, {TURN_LIMIT:g}]") from None
    if not (math.isfinite(value) and abs(value) <= TURN_LIMIT):
        raise ValueError(f"turn {turn!r}: allowed range is [-{TURN_LIMIT:g}, {TURN_LIMIT:g}] (positive: left)")
    return value


def side_ratios(turn: float) -> tuple[float, float]:
    """(left, right) excursion ratios of a turn input, before clipping and smoothing."""
    turn = check_turn(turn)
    inner, outer = 1.0 - INNER_RATIO_SPAN * abs(turn), 1.0 + OUTER_RATIO_SPAN * abs(turn)
    return (inner, outer) if turn >= 0 else (outer, inner)


def _check_side(side: int) -> int:
    if side not in (1, -1):
        raise ValueError(f"steering side {side!r}: allowed are 1 (left turn shortens the left side) or -1")
    return int(side)


class Steering:
    """The side ratios of a turn input, clipped and smoothed over a window of physics steps.

    ``physics_dt_s``: the step the window counts in. The window starts full of 1.0 (no
    steering), so switching steering on ramps in over ``window_s``. ``side``: 1 if a left turn
    shortens the left side, -1 if the right (robots.model.constants.STEERING_SIDE of the mapping).
    """

    def __init__(self, physics_dt_s: float, window_s: float = SMOOTHING_WINDOW_S, side: int = 1):
        if not (math.isfinite(physics_dt_s) and physics_dt_s > 0):
            raise ValueError(f"physics step {physics_dt_s!r} s: must be a finite number > 0")
        if not (math.isfinite(window_s) and window_s >= physics_dt_s):
            raise ValueError(f"smoothing window {window_s!r} s: must be finite and >= one physics step")
        self.window_steps = int(round(window_s / physics_dt_s))
        self._window = np.ones((self.window_steps, 2))  # (left, right) per step, circular
        self._next = 0
        self._command = (1.0, 1.0)
        self.turn: float | None = 0.0
        """The turn input in effect (None after :meth:`set_ratios`)."""
        self.side = _check_side(side)

    def reset(self) -> None:
        """The window back to no steering (ratios 1); the command stays."""
        self._window[:] = 1.0
        self._next = 0

    def set_turn(self, turn: float) -> None:
        """A turn input in [-1, 1], positive to the left; it takes effect over the window."""
        left, right = side_ratios(turn)
        self.set_ratios(*((left, right) if self.side == 1 else (right, left)))
        self.turn = float(turn)

    def set_side(self, side: int) -> None:
        """Another mapping's side (STEERING_SIDE): a turn in force keeps its direction; where the
        side changes the window starts over (no moment of turning the wrong way)."""
        side = _check_side(side)
        if side == self.side:
            return
        self.side = side
        if self.turn is not None:
            self.set_turn(self.turn)
        self.reset()

    def set_ratios(self, left: float, right: float) -> None:
        """The two side ratios directly (clipped to RATIO_RANGE)."""
        for name, value in (("left", left), ("right", right)):
            if not math.isfinite(float(value)):
                raise ValueError(f"{name} ratio {value!r}: must be a finite number")
        lo, hi = RATIO_RANGE
        self._command = (min(max(float(left), lo), hi), min(max(float(right), lo), hi))
        self.turn = None

    @property
    def commanded_ratios(self) -> tuple[float, float]:
        """(left, right) as commanded, clipped, before smoothing."""
        return self._command

    @property
    def ratios(self) -> tuple[float, float]:
        """(left, right) in effect at the last physics step: the window's mean."""
        left, right = self._window.mean(axis=0)
        return float(left), float(right)

    def advance(self, n_steps: int) -> np.ndarray:
        """Push the command for n_steps physics steps; the smoothed (left, right) ratio at each, (n, 2)."""
        out = np.empty((n_steps, 2))
        w, done = self.window_steps, 0
        command = np.array(self._command)
        while done < n_steps:
            k = min(n_steps - done, w)
            index = (self._next + np.arange(k)) % w
            outgoing = self._window[index]
            total = self._window.sum(axis=0)
            out[done:done + k] = (total + np.cumsum(command - outgoing, axis=0)) / w
            self._window[index] = command
            self._next = (self._next + k) % w
            done += k
        return out

    def scaled(self, targets: np.ndarray, stand: np.ndarray) -> np.ndarray:
        """Targets (k, 8) of the next k physics steps with each side's excursion about the
        standing pose stand (8,) scaled by its smoothed ratio (advances the window by k)."""
        ratios = self.advance(targets.shape[0])
        per_neuron = np.where(LEFT_NEURONS, ratios[:, :1], ratios[:, 1:])
        return stand + per_neuron * (targets - stand)


HEADING_GAIN_PER_RAD = 4.0
"""Turn input per radian of heading error of :class:`HeadingHold` (saturates at 0.25 rad)."""


class Steered(Protocol):
    """What :class:`HeadingHold` steers (a robots.sim.simulation.Go1Simulation, named here by what
    it has, so this module does not import the simulation that imports it): its world and steering."""

    world: PhysicsWorld

    def set_steering(self, turn: float | None) -> None: ...


class HeadingHold:
    """Heading feedback: turn = clip(gain (target - heading), -1, 1), heading from the base's yaw.

    ``target_yaw_rad`` None: the heading at the first :meth:`update`. The heading is unwrapped
    across +-pi between updates.
    """

    def __init__(self, target_yaw_rad: float | None = None, gain_per_rad: float = HEADING_GAIN_PER_RAD):
        if not (math.isfinite(gain_per_rad) and gain_per_rad > 0):
            raise ValueError(f"heading gain {gain_per_rad!r} per rad: must be a finite number > 0")
        if target_yaw_rad is not None and not math.isfinite(target_yaw_rad):
            raise ValueError(f"target heading {target_yaw_rad!r} rad: must be a finite number")
        self.gain_per_rad = float(gain_per_rad)
        self.target_yaw_rad = target_yaw_rad
        self.yaw_rad: float | None = None
        """The unwrapped heading at the last update."""

    def turn_for(self, yaw_rad: float) -> float:
        """The turn input for a heading yaw_rad (wrapped or not)."""
        if self.yaw_rad is None:
            self.yaw_rad = float(yaw_rad)
        else:
            self.yaw_rad += math.remainder(yaw_rad - self.yaw_rad, 2 * math.pi)
        if self.target_yaw_rad is None:
            self.target_yaw_rad = self.yaw_rad
        error = self.target_yaw_rad - self.yaw_rad
        return max(-TURN_LIMIT, min(TURN_LIMIT, self.gain_per_rad * error))

    def update(self, sim: Steered) -> float:
        """Read the heading of ``sim`` (a Go1Simulation), set its steering, return the turn input."""
        _, quat = sim.world.base_pose()
        turn = self.turn_for(roll_pitch_yaw_xyzw(quat)[2])
        sim.set_steering(turn)
        return turn
