"""The mapping-function library (paper Fig. "control_architecture") and the fitted mapping that reads it.

Step 1 (preparation), for each gait:

1. a designed foot trajectory (:class:`robots.mapping.trajectories.FootTrajectory`, our design:
   the paper's Fig. "control_architecture"(b) gives only pictures);
2. the network is run to its settled gait and one period is cut out;
3. each neuron's signal is *monotonized within its period* -- the idea of F(x1)
   (Appendix C, eq. Function_neuron1) with the signal normalised to its swing:
   s = (x - x_min) / (x_max - x_min), m = s while rising, 2 - s while falling,
   phase = m / 2 in [0, 1) (:func:`monotonized_phase`);
4. inverse kinematics of the planar leg turns the trajectory into thigh and calf
   angles over that period, the leg's time origin being its hip neuron's trough;
5. a periodic shape-preserving cubic spline (scipy PCHIP over the repeated period) maps
   each neuron's phase to its joint's angle.

Step 2 (run): :class:`FittedMapping` computes each neuron's phase from its live signal
(direction from the previous sample) and evaluates the spline of the gait running.
The top-layer mapping (:mod:`robots.mapping.top_layer`) reads the same library.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
from scipy.interpolate import PchipInterpolator

from cpg.analysis import ClassifierSettings, classify
from cpg.paper import DEFAULT_DT_S, GAIT_NAMES
from cpg.model import gait_params
from cpg.model import Stepper

from ..model import kinematics
from ..model.constants import DRIVEN_LOWER_RAD, DRIVEN_UPPER_RAD
from ..ring import RingBuffer
from .trajectories import GAIT_TRAJECTORIES, FootTrajectory

SETTLE_S = 6.0
"""The library cuts its period out of the network after this much time (the gait has settled)."""


def monotonized_phase(x, rising, x_min, x_max) -> np.ndarray:
    """Phase in [0, 1) of a neuron from its value and direction (the idea of F(x1)).

    s = clip((x - x_min) / (x_max - x_min), 0, 1); rising: s / 2, falling: 1 - s / 2.
    Continuous at the peak (s = 1 either way) and, on the circle, at the trough.
    """
    s = np.clip((np.asarray(x, float) - x_min) / (x_max - x_min), 0.0, 1.0)
    return np.mod(np.where(rising, 0.5 * s, 1.0 - 0.5 * s), 1.0)


@dataclass
class GaitLibrary:
    """Library entries of one gait (arrays in neuron order, index i is neuron i+1)."""

    gait: str
    trajectory: FootTrajectory
    period_s: float
    x_min: np.ndarray  # (8,)
    x_max: np.ndarray  # (8,)
    splines: list  # 8 periodic splines, phase -> joint angle (rad)
    phase_to_cycle: list  # 8 tables (phase knots, unwrapped cycle fraction) for linear interpolation
    trough_t_s: np.ndarray  # (8,) time of each neuron's trough that starts its period
    t_s: np.ndarray  # the stretch used, (m,)
    x: np.ndarray  # (m, 8) the neuron signals over that period
    angles_rad: np.ndarray  # (m, 8) the designed joint angles over that period

    def joint_angles(self, phase: np.ndarray) -> np.ndarray:
        """Joint angles for phases of neurons 1..8: shape (8,) or (m, 8), all eight splines at once."""
        return self._stacked(phase)

    @functools.cached_property
    def _stacked(self) -> "_StackedSplines":
        """The eight splines evaluated together (built on first use)."""
        return _StackedSplines(self.splines)

    def cycle_of(self, neuron_index: int, phase) -> np.ndarray:
        """Fraction of the period since its leg's hip-neuron trough, at this phase of a neuron (0-based index)."""
        knots, cyc = self.phase_to_cycle[neuron_index]
        u = knots[0] + np.mod(np.asarray(phase, float) - knots[0], 1.0)
        return np.mod(np.interp(u, knots, cyc), 1.0)


def _monotone_knots(phase: np.ndarray, values: np.ndarray, min_step: float = 1e-9):
    """Phase made non-decreasing (unwrapped, running max), then strictly increasing knots."""
    unwrapped = np.unwrap(phase, period=1.0)
    unwrapped = unwrapped - np.floor(unwrapped[0])
    mono = np.maximum.accumulate(unwrapped)
    keep = [0]
    for k in range(1, mono.size):
        if mono[k] - mono[keep[-1]] >= min_step and mono[k] < mono[0] + 1.0 - min_step:
            keep.append(k)
    keep = np.array(keep)
    return mono[keep], values[keep], keep


def build_gait_library(gait: str, trajectory: FootTrajectory | None = None, dt_s: float = DEFAULT_DT_S) -> GaitLibrary:
    """Step 1 of the two-step framework for one gait."""
    if gait not in GAIT_NAMES:
        raise ValueError(f"gait {gait!r}: allowed are {', '.join(GAIT_NAMES)}")
    trajectory = GAIT_TRAJECTORIES[gait] if trajectory is None else trajectory
    stepper = Stepper(gait_params(gait), dt_s)
    stepper.advance(SETTLE_S)
    t, x = stepper.advance(2.0, 1)
    # Period of neuron 1 from its upward mid-level crossings.
    mid = 0.5 * (x[:, 0].max() + x[:, 0].min())
    up = np.flatnonzero((x[:-1, 0] < mid) & (x[1:, 0] >= mid))
    if up.size < 4:
        raise RuntimeError(f"gait {gait}: network shows no rhythm after {SETTLE_S} s")
    period_steps = int(round((up[-1] - up[0]) / (up.size - 1)))
    period_s = period_steps * dt_s
    # Window: one period per neuron starting at its trough before a crossing, taken from
    # a three-period stretch so every neuron's trough lies inside.
    seg = slice(up[0], up[0] + 3 * period_steps)
    ts, xs = t[seg], x[seg]
    x_min = xs.min(axis=0)
    x_max = xs.max(axis=0)
    dx = np.gradient(xs, axis=0)
    rising = dx > 0
    n = period_steps
    troughs = np.empty(8, dtype=int)
    for i in range(8):
        # the last minimum before the steep rise in the middle period
        mid_i = 0.5 * (x_max[i] + x_min[i])
        ups = np.flatnonzero((xs[:-1, i] < mid_i) & (xs[1:, i] >= mid_i))
        ups = ups[(ups >= n) & (ups < 2 * n)]
        u0 = ups[0]
        lo = max(0, u0 - n // 2)
        troughs[i] = lo + int(np.argmin(xs[lo:u0 + 1, i]))
    splines, tables = [], []
    angles = np.empty((n, 8))
    for i in range(8):
        leg = i % 4
        hip_trough = troughs[leg]
        # Hip and knee of a leg are fitted over the same stretch (one period from the hip
        # neuron's trough), so the leg's path is reproduced even where the gait is not
        # exactly periodic (the walk's period varies by about 1 % from cycle to cycle).
        idx = hip_trough + np.arange(n + 1)
        idx = np.clip(idx, 0, len(ts) - 1)
        cycle = ((idx - hip_trough) / n) % 1.0
        q1, q2 = kinematics.inverse(trajectory.foot_xz(cycle))
        theta = q1 if i < 4 else q2
        phase = monotonized_phase(xs[idx, i], rising[idx, i], x_min[i], x_max[i])
        knots, vals, keep = _monotone_knots(phase[:-1], theta[:-1])
        # Periodic, shape-preserving piecewise cubic (PCHIP on the data repeated over
        # three periods): no overshoot, so the map stays within the angles it was fitted on.
        knots_3 = np.concatenate([knots - 1.0, knots, knots + 1.0])
        vals_3 = np.concatenate([vals, vals, vals])
        spline = PchipInterpolator(knots_3, vals_3, extrapolate=False)
        splines.append(_PeriodicSpline(spline, knots[0]))
        cyc_unwrapped = np.unwrap(cycle[:-1][keep], period=1.0)
        tables.append((np.append(knots, knots[0] + 1.0), np.append(cyc_unwrapped, cyc_unwrapped[0] + 1.0)))
        if i < 4:
            angles[:, i] = q1[:-1]
        else:
            angles[:, i] = q2[:-1]
    return GaitLibrary(gait, trajectory, period_s, x_min, x_max, splines, tables, ts[troughs], ts, xs, angles)


class _StackedSplines:
    """The eight periodic splines of a gait evaluated together (one searchsorted, one Horner).

    Each spline is a piecewise cubic (scipy PPoly: breakpoints b, coefficients c (4, n));
    the breakpoint arrays are laid side by side, neuron i shifted by 10 i (every domain
    lies within [-1, 3)), so one sorted array finds every interval at once. The cubic is
    evaluated at u - b[j] with the unshifted breakpoint, as PPoly does.
    """

    SHIFT = 10.0

    def __init__(self, splines: list):
        self.start = np.array([s.start for s in splines])  # (8,)
        breaks, shifted, coeffs = [], [], []
        for i, s in enumerate(splines):
            b, c = s.spline.x, s.spline.c  # (n+1,), (4, n)
            if not (b[0] > -self.SHIFT / 2 and b[-1] < self.SHIFT / 2):
                raise ValueError(f"spline {i + 1}: domain [{b[0]}, {b[-1]}] outside [-5, 5]")
            breaks.append(b)
            shifted.append(b + self.SHIFT * i)
            coeffs.append(np.concatenate([c, np.full((4, 1), np.nan)], axis=1))  # no interval at the last break
        self.breaks = np.concatenate(breaks)
        self.shifted = np.concatenate(shifted)
        self.coeffs = np.concatenate(coeffs, axis=1)  # (4, total)
        self.offset = self.SHIFT * np.arange(len(splines))

    def __call__(self, phase) -> np.ndarray:
        phase = np.asarray(phase, float)
        u = self.start + np.mod(phase - self.start, 1.0)
        j = np.searchsorted(self.shifted, u + self.offset, side="right") - 1
        dx = u - self.breaks[j]
        c = self.coeffs[:, j]
        return ((c[0] * dx + c[1]) * dx + c[2]) * dx + c[3]


class _PeriodicSpline:
    """A periodic piecewise cubic on [start, start + 1), evaluated at any phase."""

    def __init__(self, spline: PchipInterpolator, start: float):
        self.spline = spline
        self.start = start

    def __call__(self, phase):
        u = self.start + np.mod(np.asarray(phase, float) - self.start, 1.0)
        return self.spline(u)


@functools.lru_cache(maxsize=None)
def gait_library(gait: str) -> GaitLibrary:
    """The library entry of one gait with the default trajectory (built once per process)."""
    return build_gait_library(gait)


class PhaseTracker:
    """Direction of each neuron from the previous sample (rising if it has not fallen)."""

    def __init__(self):
        self.reset()

    def reset(self) -> None:
        self.prev = None
        self.rising = np.ones(8, dtype=bool)

    def update(self, x: np.ndarray) -> np.ndarray:
        return self.update_batch(np.asarray(x, float)[None])[0]

    def update_batch(self, xs: np.ndarray) -> np.ndarray:
        """Directions (m, 8) for consecutive samples xs (m, 8); an unchanged value keeps the last direction."""
        xs = np.asarray(xs, float)
        prev = xs[:1] if self.prev is None else self.prev[None]
        d = np.diff(np.concatenate([prev, xs], axis=0), axis=0)
        moved = d != 0
        rows = np.arange(xs.shape[0])[:, None]
        last = np.maximum.accumulate(np.where(moved, rows, -1), axis=0)  # last row that moved
        rising = np.where(last >= 0, np.take_along_axis(d > 0, np.maximum(last, 0), axis=0), self.rising[None])
        self.prev = xs[-1].copy()
        self.rising = rising[-1].copy()
        return rising


CLASSIFY_EVERY_S = 0.2
"""During a transition the fitted mapping reads the hip neurons' rhythm this often (simulated time)."""
CLASSIFY_WINDOW_S = 1.5
CLASSIFY_CYCLES = 4
"""It classifies the last CLASSIFY_CYCLES cycles within the last CLASSIFY_WINDOW_S of hip neurons."""
CLASSIFY_SETTINGS = ClassifierSettings(n_cycles=CLASSIFY_CYCLES)
CLASSIFY_SAMPLE_S = 1e-3
"""Hip neurons are kept for the classifier one sample per CLASSIFY_SAMPLE_S, whatever the physics rate."""


class FittedMapping:
    """Step 2: joint angle = spline of the gait running (phase of the neuron). Clipped to the URDF limits.

    The maps follow the rhythm the neurons actually carry, not the parameters in effect:
    when the network's gait changes, the current gait's maps stay in use until
    :func:`cpg.analysis.classify.classify` (on the last few cycles of hip neurons 1-4, every
    ``CLASSIFY_EVERY_S`` of simulated time) reads a named gait other than the one mapped;
    the targets then cross-fade (raised cosine) from the old maps to that gait's maps over
    one period of the new gait. (Switching at the parameter change made joint targets
    jump by up to 0.38 rad in one step in pronk -> pace, 13x the velocity limit.)
    """

    name = "fitted"

    def __init__(self):
        self.tracker = PhaseTracker()
        self.reset()

    def reset(self) -> None:
        self.tracker.reset()
        self.active: str | None = None  # the gait whose maps are in use
        self.fade_from: str | None = None  # previous maps during a cross-fade
        self.fade_start_s = 0.0
        self.fade_span_s = 0.0
        self.next_classify_s = -math.inf
        n = int(round(CLASSIFY_WINDOW_S / CLASSIFY_SAMPLE_S)) + 1
        self._window = RingBuffer(("t_s", "x1", "x2", "x3", "x4"), n)  # the hip neurons' recent rhythm
        self._last_slot = -1

    def phases(self, x: np.ndarray, gait: str) -> np.ndarray:
        """Phases of x (8,) or of consecutive samples (m, 8)."""
        lib = gait_library(gait)
        x = np.asarray(x, float)
        rising = self.tracker.update_batch(x.reshape(-1, 8)).reshape(x.shape)
        return monotonized_phase(x, rising, lib.x_min, lib.x_max)

    def targets(self, x: np.ndarray, gait: str, t_s: float) -> np.ndarray:
        return self.targets_batch(np.asarray(x, float)[None], gait, np.array([t_s]))[0]

    def _record(self, xs: np.ndarray, t_s: np.ndarray) -> None:
        # One sample per CLASSIFY_SAMPLE_S slot (the first in it), so that the buffer spans
        # CLASSIFY_WINDOW_S at any physics rate (at 1 kHz every physics step is kept).
        slot = np.floor(t_s / CLASSIFY_SAMPLE_S + 1e-6).astype(np.int64)
        first = np.empty(slot.size, dtype=bool)
        first[0] = slot[0] != self._last_slot
        first[1:] = slot[1:] != slot[:-1]
        self._last_slot = int(slot[-1])
        xs, t_s = xs[first], t_s[first]
        if t_s.size:
            self._window.append(np.column_stack([t_s, xs[:, :4]]))

    def _maybe_switch(self, gait: str, t_now: float) -> None:
        """While the mapped gait differs from the network's, classify now and then; on a
        named gait other than the mapped one, start a cross-fade to its maps."""
        if self.active is None:
            self.active = gait
            return
        if gait == self.active or self.fade_from is not None or t_now < self.next_classify_s:
            return
        self.next_classify_s = t_now + CLASSIFY_EVERY_S
        rows = self._window.snapshot()
        try:
            reading = classify(rows[:, 0], rows[:, 1:], CLASSIFY_SETTINGS)
        except ValueError:
            return
        if reading.label in GAIT_NAMES and reading.label != self.active:
            self.fade_from, self.active = self.active, reading.label
            self.fade_start_s = t_now
            self.fade_span_s = gait_library(reading.label).period_s

    def targets_batch(self, xs: np.ndarray, gait: str, t_s: np.ndarray) -> np.ndarray:
        """Targets (m, 8) for consecutive samples xs (m, 8) of one gait (the network's)."""
        xs = np.asarray(xs, float)
        t_s = np.asarray(t_s, float)
        self._record(xs, t_s)
        self._maybe_switch(gait, float(t_s[0]))
        rising = self.tracker.update_batch(xs)
        lib = gait_library(self.active)
        out = lib.joint_angles(monotonized_phase(xs, rising, lib.x_min, lib.x_max))
        if self.fade_from is not None:
            old = gait_library(self.fade_from)
            before = old.joint_angles(monotonized_phase(xs, rising, old.x_min, old.x_max))
            a = np.clip((t_s - self.fade_start_s) / self.fade_span_s, 0.0, 1.0)
            w = (0.5 - 0.5 * np.cos(np.pi * a))[:, None]
            out = before + w * (out - before)
            if a[-1] >= 1.0:
                self.fade_from = None
        return np.clip(out, DRIVEN_LOWER_RAD, DRIVEN_UPPER_RAD)
