"""Gait classifier: reads hip neurons 1-4 and names the rhythm (Table "subgroup").

Definition (all times from the samples given; neurons 1-based in labels, 0-based columns):

1. **Analysed window.** Upward crossings of neuron 1 through its mid-level are found
   over the whole trace; the window runs from the ``n_cycles + 1``-th last crossing to
   the end. Mid-levels are then recomputed over that window and crossings found again.
   Fewer than ``n_cycles + 1`` crossings of neuron 1, or any hip neuron whose swing
   (max - min) in the window is below ``min_swing``, gives ``"no rhythm"``.
2. **Mid-level** of each neuron = (max + min) / 2 over the window. The Stein neuron's
   bursts are strongly asymmetric (short high plateau, long low phase), so the mean
   would sit close to the floor and the crossing time would be sensitive to the
   floor's small ripple; the half-range level cuts the steep rising flank instead.
3. **Upward crossings** of the mid-level, located by linear interpolation between the
   two samples around each crossing (error O(dt^2 x'') -- below 1e-4 cycle at 1 ms).
4. **Phase lag** of neuron i = circular mean over the window's cycles of
   (crossing of neuron i - preceding crossing of neuron 1) / (that cycle's period).
   The circular mean (angle of the mean unit vector) is insensitive to a lag near 0
   wrapping to near 1, which an arithmetic mean is not (pronk, bound, trot all have
   lags of 0).
5. **Nearest template**: the gait of Table "subgroup" (``cpg.paper.constants.GAIT_SYMMETRIES``)
   whose largest circular lag error is smallest. It is accepted if that error is at
   most ``tolerance`` = 0.125 cycle: the templates are 0.25 cycle apart at their
   closest (walk vs. trot, pace or bound), so 0.125 is the largest tolerance at
   which no lag pattern is within reach of two templates. A tighter value rejects
   rhythms the paper calls by name: the literal equations' pace sits 0.10 cycle from
   its template (lags 0.5, 0.60, 0.10), so at 0.05 the paper's pace is never recognised.
6. **Stable** only if, cycle to cycle, the period of neuron 1 and the swing
   (max - min) of each hip neuron change by at most ``stability`` (5 %) of their
   mean, each hip neuron is locked 1:1 to neuron 1 (its consecutive crossings are one
   cycle of neuron 1 apart, within half a cycle), and each lag changes by at most
   ``stability`` cycle between consecutive cycles. Otherwise the label is
   ``"unstable"`` (still reporting lags and nearest template).
   Crossings use a Schmitt trigger: one counts only if the signal has been below
   mid-level - ``hysteresis`` x swing (5 %) since the previous one, so sample noise
   of up to about +-0.01 around the level adds no crossings (measured: the five gaits
   plus uniform noise +-0.01 keep their labels; +-0.02 reads "unstable" except bound).
   Limits: a swing that grows or
   shrinks by more than ~15 % per cycle can leave early cycles of the window below its
   mid-level and read "no rhythm".
7. **Invalid rhythm**: stable, but no template within tolerance. The label is the
   partition of neurons 1-4 into groups that move together: neurons i and j are
   joined when their lags (neuron 1's is 0) differ by at most ``tolerance``
   circularly, and groups are the connected components of that relation (single
   linkage). Each group is written as a bracket with its neurons ascending, brackets
   ordered by their smallest neuron: lags (0, 0, 0.5) for neurons 2-4 give "(123)(4)".
   A partition can coincide with a gait's (e.g. "(13)(24)" with the wrong lag);
   the label then still differs from the gait's name.

Labels: ``"walk" "trot" "pace" "bound" "pronk"``, a partition such as ``"(123)(4)"``,
``"unstable"`` or ``"no rhythm"``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..paper.constants import GAIT_NAMES, GAIT_SYMMETRIES

UNSTABLE = "unstable"
NO_RHYTHM = "no rhythm"
LAG_TOLERANCE = 0.125
"""Largest lag error to a template, cycles: half the smallest gap between templates (step 5)."""
STABILITY = 0.05
"""Largest cycle-to-cycle change of period, swing (relative) and lag (cycles) of a stable rhythm (step 6)."""

@dataclass(frozen=True)
class ClassifierSettings:
    """How the classifier reads a trace (the module docstring's steps), validated."""

    n_cycles: int = 6
    """Cycles of neuron 1 analysed, the last ones of the trace (step 1)."""
    tolerance: float = LAG_TOLERANCE
    """Largest lag error to a template, cycles (step 4)."""
    stability: float = STABILITY
    """Largest cycle-to-cycle change of a stable rhythm (step 5)."""
    min_swing: float = 1e-3
    """Smallest swing of a neuron that counts as oscillating."""
    hysteresis: float = 0.05
    """Re-arm level below the mid-level, a fraction of the swing (step 2)."""

    def __post_init__(self) -> None:
        if isinstance(self.n_cycles, bool) or int(self.n_cycles) != self.n_cycles or self.n_cycles < 2:
            raise ValueError(f"n_cycles = {self.n_cycles}: must be an integer >= 2")
        if not (0.0 < self.tolerance <= 0.25):
            raise ValueError(f"tolerance = {self.tolerance}: allowed range is (0, 0.25] cycle")
        if not (0.0 < self.stability < 1.0):
            raise ValueError(f"stability = {self.stability}: allowed range is (0, 1)")
        if not self.min_swing >= 0.0:
            raise ValueError(f"min_swing = {self.min_swing}: must be >= 0")
        if not 0.0 <= self.hysteresis < 0.5:
            raise ValueError(f"hysteresis = {self.hysteresis}: allowed range is [0, 0.5) of the swing")


CLASSIFIER = ClassifierSettings()
"""The settings every outcome of this project is read with."""

# Lags of neurons 2, 3, 4 behind neuron 1 for each gait, Table "subgroup"; shape (5, 3).
TEMPLATE_LAGS = np.array([GAIT_SYMMETRIES[g].lags for g in GAIT_NAMES], dtype=float)


@dataclass(frozen=True)
class GaitReading:
    """What the classifier read from one trace."""

    label: str
    """Gait name, partition such as "(123)(4)", "unstable" or "no rhythm"."""
    nearest: str
    """Nearest template gait of Table "subgroup" (even if beyond tolerance); "" if no lags."""
    distance: float
    """Largest |circular lag error| to the nearest template, cycles; nan if no lags."""
    lags: tuple[float, float, float]
    """Phase lags of neurons 2, 3, 4 behind neuron 1, cycles in [0, 1); nan if none."""
    period_s: float
    """Mean period of neuron 1 over the analysed cycles; nan if none."""
    stable: bool
    """Period, swings and lags vary by at most the stability bound cycle to cycle."""
    period_variation: float
    """Largest cycle-to-cycle change of neuron 1's period over the mean period."""
    amplitude_variation: float
    """Largest cycle-to-cycle change of a hip neuron's swing over its mean swing."""
    n_cycles: int
    """Number of neuron-1 cycles analysed."""
    lag_variation: float = math.nan
    """Largest cycle-to-cycle change of a per-cycle lag, cycles."""
    partition: str = ""
    """Groups of neurons 1-4 whose lags agree within tolerance, e.g. "(13)(24)"."""

    def is_gait(self, gait: str) -> bool:
        return self.label == gait

    @property
    def is_named_gait(self) -> bool:
        return self.label in GAIT_NAMES


def circular_difference(a, b=0.0):
    """(a - b) wrapped to [-0.5, 0.5) cycles."""
    return (np.asarray(a, float) - np.asarray(b, float) + 0.5) % 1.0 - 0.5


def circular_mean(cycles: np.ndarray, axis: int = -1) -> np.ndarray:
    """Circular mean of phases in cycles, in [0, 1)."""
    ang = 2.0 * np.pi * np.asarray(cycles, float)
    m = np.arctan2(np.sin(ang).mean(axis=axis), np.cos(ang).mean(axis=axis)) / (2.0 * np.pi)
    return m % 1.0


def nearest_template(lags) -> tuple[str, float]:
    """Nearest gait of Table "subgroup" and its largest circular lag error (cycles)."""
    err = np.abs(circular_difference(np.asarray(lags, float)[None, :], TEMPLATE_LAGS)).max(axis=1)
    k = int(np.argmin(err))
    return GAIT_NAMES[k], float(err[k])


def partition_label(lags, tolerance: float = LAG_TOLERANCE) -> str:
    """Neurons 1-4 grouped by agreeing lags (single linkage on the circle), e.g. "(123)(4)"."""
    phase = np.concatenate([[0.0], np.asarray(lags, float)])
    close = np.abs(circular_difference(phase[:, None], phase[None, :])) <= tolerance + 1e-12
    group = list(range(4))
    for i in range(4):  # union-find on 4 nodes
        for j in range(i + 1, 4):
            if close[i, j]:
                gi, gj = group[i], group[j]
                group = [gi if g == gj else g for g in group]
    brackets: dict[int, list[int]] = {}
    for neuron, g in enumerate(group, start=1):
        brackets.setdefault(g, []).append(neuron)
    ordered = sorted(brackets.values(), key=lambda members: members[0])
    return "".join("(" + "".join(str(n) for n in members) + ")" for members in ordered)


def check_trace(t_s, x, batch: bool, columns: int | None = 4):
    """t (m,) and x as (m, n_trials, c): the first ``columns`` of x (None: all; at least 1)."""
    t = np.asarray(t_s, dtype=float)
    xs = np.asarray(x, dtype=float)
    want = 3 if batch else 2
    least = columns or 1
    shape = f"(m, n_trials, k>={least})" if batch else f"(m, k>={least})"
    if t.ndim != 1 or t.size < 2:
        raise ValueError(f"t_s of shape {t.shape}: expected (m,) with m >= 2")
    if xs.ndim != want or xs.shape[0] != t.size or xs.shape[-1] < least:
        raise ValueError(f"x of shape {xs.shape}: expected {shape} with m = {t.size}")
    if not (np.all(np.isfinite(t)) and np.all(np.diff(t) > 0)):
        raise ValueError("t_s: must be finite and strictly increasing")
    xs = xs[..., :columns]
    if not np.all(np.isfinite(xs)):
        raise ValueError("x: hip neurons 1-4 contain non-finite values" if columns == 4 else "x: must be finite")
    if not batch:
        xs = xs[:, None, :]
    return t, np.ascontiguousarray(xs)


def _upward_crossings(
    t: np.ndarray, x: np.ndarray, level: np.ndarray, start: np.ndarray, rearm: np.ndarray | None = None
):
    """Crossing times of x (m, n, c) upward through level (n, c) at samples >= start (n,).

    With ``rearm`` (n, c), a Schmitt trigger: a crossing counts only if the signal was
    below ``rearm`` at some sample since the previous upward crossing (so noise around
    the level cannot add crossings). Returns (trial, neuron, time) sorted by trial,
    neuron, time.
    """
    below = x[:-1] < level
    above = x[1:] >= level
    k, trial, neuron = np.nonzero(below & above)
    order = np.lexsort((k, neuron, trial))
    k, trial, neuron = k[order], trial[order], neuron[order]
    if rearm is not None and k.size:
        # Low samples counted cumulatively; a raw crossing is valid iff a low sample lies
        # between it and the previous raw crossing of the same series (or the window start).
        # The trigger runs from the first sample; only then is the window applied.
        low = np.cumsum(x[:-1] < rearm, axis=0, dtype=np.int32)  # (m-1, n, c)
        here = low[k, trial, neuron]
        same = np.concatenate([[False], (trial[1:] == trial[:-1]) & (neuron[1:] == neuron[:-1])])
        prev = np.where(same, np.concatenate([[0], here[:-1]]), 0)
        keep = here - prev > 0
        k, trial, neuron = k[keep], trial[keep], neuron[keep]
    keep = k >= start[trial]
    k, trial, neuron = k[keep], trial[keep], neuron[keep]
    x0 = x[k, trial, neuron]
    x1 = x[k + 1, trial, neuron]
    frac = (level[trial, neuron] - x0) / (x1 - x0)
    times = t[k] + frac * (t[k + 1] - t[k])
    return trial, neuron, times


def _no_rhythm(
    n_cycles: int = 0, period_s: float = math.nan, period_var: float = math.nan, amp_var: float = math.nan
) -> GaitReading:
    nan = math.nan
    return GaitReading(NO_RHYTHM, "", nan, (nan, nan, nan), period_s, False, period_var, amp_var, n_cycles)


def classify_batch(t_s: np.ndarray, x: np.ndarray, settings: ClassifierSettings = CLASSIFIER) -> list[GaitReading]:
    """Classify many trials: t_s (m,), x (m, n_trials, k>=4), hip neurons 1-4 in columns 0-3.

    Mid-levels, crossings and window selection are vectorised over trials; the per-trial
    remainder works on a few dozen crossing times.
    """
    t, xs = check_trace(t_s, x, True)
    return _classify(t, xs, settings)


def classify(t_s: np.ndarray, x: np.ndarray, settings: ClassifierSettings = CLASSIFIER) -> GaitReading:
    """Classify one trace: t_s (m,), x (m, k>=4) with hip neurons 1-4 in columns 0-3.

    Analyses the last ``n_cycles`` cycles of neuron 1; see the module docstring.
    """
    t, xs = check_trace(t_s, x, False)
    return _classify(t, xs, settings)[0]


def window_crossings(t, xs, settings: ClassifierSettings):
    """Steps 1-3 for xs (m, n, c), column 0 being neuron 1: per trial, whether it has a
    window (enough cycles and swing in every column) and the upward crossing times of each
    column inside it (a list of c arrays)."""
    n_cycles, min_swing, hysteresis = int(settings.n_cycles), float(settings.min_swing), float(settings.hysteresis)
    m, n, c = xs.shape
    # Pass 1: mid-level of neuron 1 over the second half of the trace (a start-up
    # transient, such as Table "initial state"'s x = 1, would lift a whole-trace level
    # above the later cycles), to locate the analysed window.
    late = xs[m // 2 :]
    hi, lo = late.max(axis=0), late.min(axis=0)  # (n, c)
    level = 0.5 * (hi + lo)
    rearm = level - hysteresis * (hi - lo)
    tr, _, tc = _upward_crossings(t, xs[:, :, :1], level[:, :1], np.zeros(n, dtype=int), rearm[:, :1])
    counts = np.bincount(tr, minlength=n)
    ends = np.cumsum(counts)
    has_enough = (counts >= n_cycles + 1) & ((hi[:, 0] - lo[:, 0]) >= min_swing)
    first_of_window = ends - (n_cycles + 1)
    # Window starts at the sample just before the (n_cycles+1)-th last crossing.
    win_t = np.where(has_enough, tc[np.clip(first_of_window, 0, max(tc.size - 1, 0))] if tc.size else 0.0, np.inf)
    start = np.clip(np.searchsorted(t, win_t, side="right") - 1, 0, m - 1)
    # Pass 2: mid-levels over the window, crossings inside it.
    inside = np.arange(m)[:, None] >= start[None, :]  # (m, n)
    hi = np.where(inside[:, :, None], xs, -np.inf).max(axis=0)
    lo = np.where(inside[:, :, None], xs, np.inf).min(axis=0)
    level = 0.5 * (hi + lo)
    swing_ok = np.all((hi - lo) >= min_swing, axis=1) & has_enough
    tr, nr, tc = _upward_crossings(t, xs, level, start, level - hysteresis * (hi - lo))
    key = tr * c + nr
    bounds = np.searchsorted(key, np.arange(c * n + 1))
    crossings = [[tc[bounds[c * trial + i]: bounds[c * trial + i + 1]] for i in range(c)] for trial in range(n)]
    return swing_ok, crossings, level


def _classify(t, xs, settings: ClassifierSettings) -> list[GaitReading]:
    n_cycles, tolerance, stability = int(settings.n_cycles), float(settings.tolerance), float(settings.stability)
    swing_ok, crossings, _ = window_crossings(t, xs, settings)
    out = []
    for trial in range(xs.shape[1]):
        if not swing_ok[trial]:
            out.append(_no_rhythm())
            continue
        out.append(_read_trial(t, xs[:, trial, :], crossings[trial], n_cycles, tolerance, stability))
    return out


def lag_behind(c1: np.ndarray, periods: np.ndarray, ci: np.ndarray):
    """Step 4 for one neuron: the crossings ``ci`` inside neuron 1's cycles ``c1`` (with their
    ``periods``) as phases of neuron 1 (cycle index plus fraction), and their circular mean
    (the lag, cycles in [0, 1)); None when no crossing falls inside."""
    ci = ci[(ci >= c1[0]) & (ci < c1[-1])]
    if ci.size == 0:
        return None
    j = np.searchsorted(c1, ci, side="right") - 1  # preceding crossing of neuron 1
    phase = j + (ci - c1[j]) / periods[j]
    lag = float(circular_mean(phase))
    return (0.0 if abs(lag - 1.0) < 1e-12 else lag), phase


def _read_trial(t, x, crossings, n_cycles, tolerance, stability) -> GaitReading:
    c1 = crossings[0]
    if c1.size < 2:
        return _no_rhythm()
    c1 = c1[-(n_cycles + 1):]
    periods = np.diff(c1)
    n_cyc = periods.size
    period_s = float(periods.mean())
    period_var = float(np.abs(np.diff(periods)).max() / period_s) if n_cyc > 1 else math.nan
    # Swing of each hip neuron in each cycle of neuron 1 (sample index ranges).
    edges = np.searchsorted(t, c1)
    swings = np.maximum.reduceat(x[edges[0]:edges[-1]], edges[:-1] - edges[0], axis=0) - np.minimum.reduceat(
        x[edges[0]:edges[-1]], edges[:-1] - edges[0], axis=0
    )  # (n_cyc, 4)
    amp_var = float((np.abs(np.diff(swings, axis=0)).max(axis=0) / swings.mean(axis=0)).max()) if n_cyc > 1 else math.nan
    # Phase of neuron 1 at each crossing of neuron i: cycle index j plus the fraction
    # (crossing - preceding crossing of neuron 1) / period_j. Its fractional part is the
    # per-cycle lag; 1:1 locking means consecutive crossings are one cycle apart.
    locked = True
    lags = np.empty(3)
    lag_var = 0.0
    for i in range(1, 4):
        behind = lag_behind(c1, periods, crossings[i])
        if behind is None:  # neuron i never crosses upward inside the window
            return _no_rhythm(n_cyc, period_s, period_var, amp_var)
        lags[i - 1], phase = behind  # one phase per crossing inside the window
        # A lag near 0 puts crossings of neuron i within rounding of the window's ends,
        # so n_cyc - 1 to n_cyc + 1 of them fall inside; 1:1 locking is judged by the
        # spacing of their phases (one cycle apart), not by their count alone.
        if phase.size < n_cyc - 1 or phase.size > n_cyc + 1:
            locked = False
        elif phase.size > 1:
            lag_var = max(lag_var, float(np.abs(np.diff(phase) - 1.0).max()))
    if not locked or lag_var >= 0.5:
        locked, lag_var = False, math.inf
    nearest, dist = nearest_template(lags)
    stable = bool(
        locked
        and n_cyc > 1
        and period_var <= stability
        and amp_var <= stability
        and lag_var <= stability
    )
    part = partition_label(lags, tolerance)
    if not stable:
        label = UNSTABLE
    elif dist <= tolerance:
        label = nearest
    else:
        label = part
    return GaitReading(
        label,
        nearest,
        dist,
        tuple(float(v) for v in lags),  # type: ignore[arg-type]
        period_s,
        stable,
        period_var,
        amp_var,
        n_cyc,
        lag_var,
        part,
    )
