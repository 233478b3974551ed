"""Successful intervals of F(x1): where on the cycle a transition succeeds (Appendix C).

F(x1) lives on a circle of circumference 2 (0 -> 1 while x1 rises, 1 -> 2 while it falls);
:func:`successful_intervals` finds the runs of successes along it from an outcome map's
samples, :func:`best_window` picks the one a Wait strategy can use.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np


F_RANGE = 2.0
"""F(x1) lives on a circle of circumference 2: 0 -> 1 while x1 rises, 1 -> 2 while it falls."""


@dataclass(frozen=True)
class FInterval:
    """An interval of F(x1) where a transition succeeds.

    ``low`` and ``high`` are the F of its first and last successful sample. When
    ``wraps`` is true the interval runs from ``low`` up through F = 2 = 0 to ``high``.
    """

    low: float
    high: float
    wraps: bool
    success_fraction: float
    """Successful samples over all samples whose F lies inside the interval."""
    n_success: int
    n_samples: int

    @property
    def width(self) -> float:
        return (self.high - self.low) % F_RANGE if self.wraps else self.high - self.low

    def contains(self, f: np.ndarray) -> np.ndarray:
        f = np.asarray(f, float)
        if self.wraps:
            return (f >= self.low) | (f <= self.high)
        return (f >= self.low) & (f <= self.high)

    def as_window(self, entry_margin: float = 0.0) -> tuple[float, float]:
        """A (low, high) window with low <= high, as :class:`TransitionPlan` takes.

        A wrapping interval is cut at F = 2 = 0 and the part with more successes is kept
        (a Wait window in this project is a plain interval of [0, 2]). F(x1) only
        increases along the cycle, so a Wait strategy executes where F enters the window,
        at its low end; ``entry_margin`` (a fraction of the width) moves that end inwards,
        away from the last failure before the interval.
        """
        if not self.wraps:
            lo, hi = self.low, self.high
        else:
            lo, hi = (self.low, F_RANGE) if F_RANGE - self.low >= self.high else (0.0, self.high)
        if not 0.0 <= entry_margin < 1.0:
            raise ValueError(f"entry margin = {entry_margin}: allowed range is [0, 1)")
        return (lo + entry_margin * (hi - lo), hi)

    def to_dict(self) -> dict:
        return {
            "low": self.low, "high": self.high, "wraps": self.wraps,
            "success_fraction": self.success_fraction,
            "n_success": self.n_success, "n_samples": self.n_samples,
        }


def successful_intervals(
    f_values: np.ndarray,
    success: np.ndarray,
    max_gap_failures: int = 2,
    merge_gap: float = 0.005,
    min_success: int = 2,
) -> list[FInterval]:
    """Intervals of F(x1) in which the outcome is the target, found from samples.

    Samples are sorted by F on the circle [0, 2). Runs of consecutive successes are
    intervals; two runs are merged when the failures between them are tiny: at most
    ``max_gap_failures`` samples, or spanning at most ``merge_gap`` in F. A run that
    reaches F = 2 and one that starts at F = 0 are the same interval (wrap-around).
    Runs with fewer than ``min_success`` successes are dropped. Returned in order of
    decreasing number of successes.
    """
    f = np.asarray(f_values, float)
    ok = np.asarray(success, bool)
    if f.ndim != 1 or ok.shape != f.shape:
        raise ValueError(f"F of shape {f.shape} and success of shape {ok.shape}: need equal 1-D shapes")
    if f.size and not (np.all(np.isfinite(f)) and f.min() >= 0.0 and f.max() <= F_RANGE):
        raise ValueError("F(x1) values: allowed range is [0, 2], finite")
    if max_gap_failures < 0 or merge_gap < 0 or min_success < 1:
        raise ValueError(
            f"max_gap_failures = {max_gap_failures}, merge_gap = {merge_gap}, min_success = "
            f"{min_success}: need >= 0, >= 0, >= 1"
        )
    order = np.argsort(f, kind="stable")
    fs, oks = f[order], ok[order]
    n = fs.size
    if n == 0 or not oks.any():
        return []
    if oks.all():
        return [FInterval(float(fs[0]), float(fs[-1]), False, 1.0, n, n)]
    # Rotate so that the sequence starts right after a failure: no run is cut by the end.
    start = (int(np.flatnonzero(~oks)[-1]) + 1) % n
    idx = (np.arange(n) + start) % n
    fr, okr = fs[idx], oks[idx]
    # Unwrapped F along the rotated sequence (increasing; +2 after passing F = 2).
    fu = fr + F_RANGE * (np.arange(n) + start >= n)
    # Runs of successes as [first, last] indices in the rotated sequence.
    edges = np.diff(np.concatenate([[0], okr.astype(int), [0]]))
    firsts = np.flatnonzero(edges == 1)
    lasts = np.flatnonzero(edges == -1) - 1
    runs = [[int(a), int(b)] for a, b in zip(firsts, lasts)]
    merged = [runs[0]]
    for a, b in runs[1:]:
        prev = merged[-1]
        n_fail = a - prev[1] - 1
        if n_fail <= max_gap_failures or fu[a] - fu[prev[1]] <= merge_gap:
            prev[1] = b
        else:
            merged.append([a, b])
    # The last run may join the first around the circle (through the failures at the end).
    if len(merged) > 1:
        a0, b0 = merged[0]
        a1, b1 = merged[-1]
        n_fail = (n - 1 - b1) + a0
        if n_fail <= max_gap_failures or (fu[a0] + F_RANGE) - fu[b1] <= merge_gap:
            merged[0] = [a1, b0 + n]
            merged.pop()
    fu_ext = np.concatenate([fu, fu + F_RANGE])
    out = []
    for a, b in merged:
        sel = np.arange(a, b + 1) % n
        n_succ = int(okr[sel].sum())
        if n_succ < min_success:
            continue
        low, high = float(fr[a % n]), float(fr[b % n])
        # The interval passes F = 2 = 0 when its ends lie on different turns of the circle.
        wraps = bool(np.floor(fu_ext[a] / F_RANGE) != np.floor(fu_ext[b] / F_RANGE))
        interval = FInterval(low, high, wraps, 1.0, n_succ, 0)
        inside = interval.contains(f)
        n_in = int(inside.sum())
        frac = float(ok[inside].sum() / n_in) if n_in else 0.0
        out.append(FInterval(low, high, wraps, frac, n_succ, n_in))
    out.sort(key=lambda iv: (-iv.n_success, iv.low))
    return out


def best_window(intervals: Sequence[FInterval], min_fraction: float = 0.9) -> FInterval | None:
    """The interval to wait for: most successes among those with success fraction >= min_fraction
    (or the one with the highest fraction if none reaches it)."""
    if not intervals:
        return None
    def usable(iv: FInterval) -> float:  # successes left once a wrapping interval is cut at F = 0
        lo, hi = iv.as_window()
        return iv.n_success * ((hi - lo) / iv.width if iv.wraps and iv.width > 0 else 1.0)

    good = [iv for iv in intervals if iv.success_fraction >= min_fraction]
    if good:
        return max(good, key=lambda iv: (usable(iv) * iv.success_fraction, iv.success_fraction))
    return max(intervals, key=lambda iv: (iv.success_fraction, usable(iv)))
