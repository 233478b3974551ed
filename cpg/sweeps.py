"""Sweeps that reproduce the paper's figures and tables (sections 3-4, Appendix C).

* :func:`outcome_map` -- outcome of one transition as a function of the command time and of
  F(x1) at the command (Fig. "difficulties-in-transitions" (e)-(h)).
* :func:`successful_intervals` -- the intervals of F(x1) where a map's outcome is the target.
* :func:`success_table` -- the 20-transition success table for the paper's strategies,
  plain Switch, and the paper's strategies with automatically found windows.
* :func:`perturbation_test` -- Fig. "5gaits and perturbations"(f).
* :func:`gamma_sweep` -- Fig. "phase relation": hip-knee phase against gamma.

Everything here is pure computation: progress is reported through an optional
``progress(done, total)`` callback, nothing is printed.
"""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass, field
from typing import Callable, Sequence

import numpy as np

from . import _kernel
from .classify import GaitReading, circular_difference, classify_batch
from .constants import (
    COMMAND_START_S,
    DEFAULT_DT_S,
    DEFAULT_PULSE_CURVE,
    EARLY_CHECK_S,
    GAIT_NAMES,
    LATE_CHECK_S,
    GAITS,
    NO_WAIT_STRATEGIES,
    PAPER_TRANSITIONS,
    PERTURBATIONS,
    TRANSITION_PAIRS,
    Couplings,
    WAITING_STRATEGIES,
    PerturbationSchedule,
    check_gait,
    initial_state,
)
from .integrate import check_dt, integrate
from .network import NetworkParams, coupling_weights, gait_params, layer_params
from .transitions import command_grid, command_span_s, plan_for, run_transitions, verdict, verdict_counts

Progress = Callable[[int, int], None]
"""progress(done, total): called after each finished piece of work."""

F_RANGE = 2.0
"""F(x1) lives on a circle of circumference 2: 0 -> 1 while x1 rises, 1 -> 2 while it falls."""


def stack_params(params: Sequence[NetworkParams]) -> NetworkParams:
    """Concatenate several parameter sets along the trial axis (one batched integrate call)."""
    if not params:
        raise ValueError("stack_params: need at least one parameter set")
    fields_ = {}
    for name, value in params[0].__dict__.items():
        if name == "stein":
            fields_[name] = value
        else:
            fields_[name] = np.concatenate([getattr(p, name) for p in params], axis=0)
    return NetworkParams(**fields_)


# ---------------------------------------------------------------------------
# Successful intervals of F(x1)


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
    f_values: np.ndarray | "OutcomeMap",
    success: np.ndarray | None = None,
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
    if isinstance(f_values, OutcomeMap):
        f_values, success = f_values.f_at_command, f_values.success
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


# ---------------------------------------------------------------------------
# Outcome maps (Fig. "difficulties-in-transitions" (e)-(h))


@dataclass
class OutcomeMap:
    """Outcome of one transition for many command times (one trial per command time)."""

    source: str
    target: str
    strategy: str
    window: tuple[float, float] | None
    command_times_s: np.ndarray
    execution_times_s: np.ndarray
    f_at_command: np.ndarray
    f_at_execution: np.ndarray
    outcome: list[str]
    """Early outcome: the classifier's label after_s after the target takes effect."""
    late_outcome: list[str] | None
    """Late outcome, late_after_s after it (None if not run)."""
    success: np.ndarray
    """Early outcome equals the target (what the successful intervals are drawn from)."""
    settle_s: float
    after_s: float
    late_after_s: float | None = None

    @property
    def verdicts(self) -> list[str]:
        """Success / settling / failure of each trial (:func:`cpg.transitions.verdict`)."""
        late = self.late_outcome or [None] * len(self.outcome)
        return [verdict(e, l, self.target) for e, l in zip(self.outcome, late)]

    @property
    def late_success(self) -> np.ndarray | None:
        if self.late_outcome is None:
            return None
        return np.array([o == self.target for o in self.late_outcome], dtype=bool)

    @property
    def n_trials(self) -> int:
        return int(self.command_times_s.size)

    @property
    def success_rate(self) -> float:
        return float(self.success.mean()) if self.success.size else math.nan

    def counts(self, late: bool = False) -> dict[str, int]:
        labels = self.late_outcome if late else self.outcome
        return dict(Counter(labels or []).most_common())

    def intervals(self, **kwargs) -> list[FInterval]:
        return successful_intervals(self.f_at_command, self.success, **kwargs)

    def to_dict(self, trials: bool = False) -> dict:
        d = {
            "source": self.source, "target": self.target, "strategy": self.strategy,
            "window": list(self.window) if self.window else None,
            "n_trials": self.n_trials, "n_success": int(self.success.sum()),
            "success_rate": self.success_rate, "outcomes": self.counts(),
            "settle_s": self.settle_s, "after_s": self.after_s, "late_after_s": self.late_after_s,
            "late_outcomes": None if self.late_outcome is None else self.counts(late=True),
            "n_success_late": None if self.late_outcome is None else int(self.late_success.sum()),
            "verdicts": verdict_counts(self.verdicts),
        }
        if trials:
            late = self.late_outcome or [None] * self.n_trials
            d["trials"] = [
                {"command_time": float(c), "execution_time": float(e), "F_command": float(fc),
                 "F_execution": float(fe), "outcome": o, "late_outcome": lo, "verdict": v, "success": bool(s)}
                for c, e, fc, fe, o, lo, v, s in zip(self.command_times_s, self.execution_times_s,
                                                     self.f_at_command, self.f_at_execution,
                                                     self.outcome, late, self.verdicts, self.success)
            ]
        return d


def outcome_map(
    source: str,
    target: str,
    strategy: str | None = None,
    n_commands: int = 500,
    span_s: float | None = None,
    settle_s: float = COMMAND_START_S,
    after_s: float = EARLY_CHECK_S,
    late_after_s: float | None = None,
    dt_s: float = DEFAULT_DT_S,
    pulse=None,
    window=None,
    clock_restart: bool = True,
    chunk: int = 100,
    progress: Progress | None = None,
    pulse_curve: str | None = None,
) -> OutcomeMap:
    """Run one transition for ``n_commands`` evenly spaced command times and collect the outcomes.

    The source gait settles from Table "initial state" for ``settle_s``; the commands
    then fall over ``span_s`` (default :func:`command_span_s`, at least four cycles).
    ``strategy`` None is the paper's; ``pulse``/``window``/``pulse_curve`` override the plan's.
    """
    check_gait(source), check_gait(target)
    check_dt(dt_s)
    if int(n_commands) != n_commands or n_commands < 1:
        raise ValueError(f"n_commands = {n_commands}: must be an integer >= 1")
    span = command_span_s(source) if span_s is None else float(span_s)
    if not (math.isfinite(span) and span > 0):
        raise ValueError(f"span = {span_s!r} s: must be a finite number > 0")
    plan = plan_for(source, target, strategy, pulse=pulse, window=window, pulse_curve=pulse_curve)
    times = command_grid(n_commands, settle_s, span)
    parts = []
    for k in range(0, n_commands, chunk):
        parts.append(
            run_transitions(
                source, target, times[k: k + chunk], plan=plan, dt_s=dt_s, settle_s=settle_s,
                after_s=after_s, late_after_s=late_after_s, clock_restart=clock_restart,
            )
        )
        if progress is not None:
            progress(min(k + chunk, n_commands), n_commands)
    return _map_from_batches(plan, parts, settle_s, after_s, late_after_s)


def _map_from_batches(plan, parts, settle_s, after_s, late_after_s=None) -> OutcomeMap:
    def cat(name, dtype=float):
        return np.concatenate([np.asarray(getattr(b, name), dtype) for b in parts])

    late = None
    if all(b.late_outcome is not None for b in parts):
        late = [str(v) for b in parts for v in b.late_outcome]
    return OutcomeMap(
        source=plan.source, target=plan.target, strategy=plan.strategy, window=plan.window,
        command_times_s=cat("command_time_s"),
        execution_times_s=cat("execution_time_s"),
        f_at_command=cat("f_at_command"),
        f_at_execution=cat("f_at_execution"),
        outcome=[str(v) for b in parts for v in b.outcome],
        late_outcome=late,
        success=cat("success", bool),
        settle_s=settle_s, after_s=after_s, late_after_s=late_after_s,
    )


def underlying_strategy(strategy: str) -> str:
    """The strategy without waiting: Wait & Switch -> Switch, Wait & Power Pair -> Power Pair."""
    return {"wait_switch": "switch", "wait_power_pair": "power_pair"}.get(strategy, strategy)


def find_window(
    source: str,
    target: str,
    n_commands: int = 500,
    progress: Progress | None = None,
    strategy: str | None = None,
    **kwargs,
) -> tuple[FInterval | None, list[FInterval], OutcomeMap]:
    """Successful F(x1) window for a pair, found from an outcome map of a strategy executed
    without waiting: ``strategy`` ("switch" or "power_pair"; default the paper's strategy
    without its wait), with the pair's paper pulse for Power Pair. Returns
    (best window, all intervals, the map)."""
    check_gait(source, "source gait"), check_gait(target, "target gait")
    if (source, target) not in PAPER_TRANSITIONS:
        raise ValueError(f"transition {source} -> {target}: source and target must differ")
    paper = PAPER_TRANSITIONS[(source, target)]
    base = underlying_strategy(paper.strategy) if strategy is None else strategy
    if base not in NO_WAIT_STRATEGIES:
        raise ValueError(f"strategy {base!r}: windows are found from a strategy that does not wait; "
                         f"allowed are {', '.join(NO_WAIT_STRATEGIES)}")
    pulse = paper.pulse if base == "power_pair" else None
    m = outcome_map(source, target, base, n_commands=n_commands, pulse=pulse, progress=progress, **kwargs)
    ivs = m.intervals()
    return best_window(ivs), ivs, m


# ---------------------------------------------------------------------------
# The 20-transition success table

VARIANTS = ("paper", "switch", "found")
VARIANT_TITLES = {
    "paper": "(a) paper's strategy and windows",
    "switch": "(b) plain Switch",
    "found": "(c) paper's strategy, windows found automatically",
}


@dataclass
class TableEntry:
    source: str
    target: str
    variant: str
    strategy: str
    window: tuple[float, float] | None
    n_trials: int
    n_success: int
    """Trials whose early outcome is the target."""
    outcomes: dict[str, int]
    """Early outcomes."""
    note: str = ""
    n_success_late: int | None = None
    """Trials whose late outcome is the target (None without a late check)."""
    late_outcomes: dict[str, int] | None = None
    verdicts: dict[str, int] = field(default_factory=dict)
    """Success / settling / failure counts (:data:`cpg.transitions.VERDICTS`)."""

    @property
    def rate(self) -> float:
        return self.n_success / self.n_trials if self.n_trials else math.nan

    @property
    def late_rate(self) -> float:
        if self.n_success_late is None or not self.n_trials:
            return math.nan
        return self.n_success_late / self.n_trials

    @property
    def n_settling(self) -> int:
        return self.verdicts.get("settling", 0)

    def to_dict(self) -> dict:
        return {
            "source": self.source, "target": self.target, "variant": self.variant,
            "strategy": self.strategy, "window": list(self.window) if self.window else None,
            "n_trials": self.n_trials, "n_success": self.n_success, "rate": self.rate,
            "n_success_late": self.n_success_late, "late_rate": self.late_rate,
            "n_settling": self.n_settling, "verdicts": self.verdicts,
            "outcomes": self.outcomes, "late_outcomes": self.late_outcomes, "note": self.note,
        }


@dataclass
class SuccessTable:
    entries: list[TableEntry] = field(default_factory=list)
    settings: dict = field(default_factory=dict)

    def entry(self, source: str, target: str, variant: str) -> TableEntry:
        for e in self.entries:
            if (e.source, e.target, e.variant) == (source, target, variant):
                return e
        raise KeyError((source, target, variant))

    def matrix(self, variant: str, late: bool = False) -> np.ndarray:
        """5x5 success rates at the early (or late) check, rows = source gait, columns = target
        gait (nan on the diagonal)."""
        out = np.full((len(GAIT_NAMES), len(GAIT_NAMES)), np.nan)
        for e in self.entries:
            if e.variant == variant:
                out[GAIT_NAMES.index(e.source), GAIT_NAMES.index(e.target)] = e.late_rate if late else e.rate
        return out

    def to_dict(self) -> dict:
        variants = list(dict.fromkeys(e.variant for e in self.entries))
        return {
            "settings": self.settings,
            "entries": [e.to_dict() for e in self.entries],
            "matrices": {
                v: [[None if math.isnan(r) else r for r in row] for row in self.matrix(v)]
                for v in variants
            },
            "late_matrices": {
                v: [[None if math.isnan(r) else r for r in row] for row in self.matrix(v, late=True)]
                for v in variants
            },
        }


def _entry(m: OutcomeMap, variant: str, note: str = "") -> TableEntry:
    late = m.late_success
    return TableEntry(m.source, m.target, variant, m.strategy, m.window, m.n_trials,
                      int(m.success.sum()), m.counts(), note,
                      n_success_late=None if late is None else int(late.sum()),
                      late_outcomes=None if late is None else m.counts(late=True),
                      verdicts=verdict_counts(m.verdicts))


def success_table(
    n_trials: int = 500,
    pairs: Sequence[tuple[str, str]] = TRANSITION_PAIRS,
    variants: Sequence[str] = VARIANTS,
    settle_s: float = COMMAND_START_S,
    after_s: float = EARLY_CHECK_S,
    dt_s: float = DEFAULT_DT_S,
    entry_margin: float = 0.0,
    progress: Progress | None = None,
    late_after_s: float | None = LATE_CHECK_S,
    pulse_curve: str | None = None,
) -> SuccessTable:
    """The 20-transition success table (section "Gait transition strategy"'s claim).

    For each ordered pair: the source gait settles ``settle_s`` from Table "initial
    state"; ``n_trials`` commands fall evenly over at least four cycles
    (:func:`command_span_s`); the outcome is the classifier's label ``after_s`` after
    execution. Variants: "paper" (S.1-S.4 with Appendix C's windows), "switch" (plain
    Switch), "found" (the paper's strategy, windows found as :func:`find_window` does; the
    Switch map doubles as Wait & Switch's no-wait map; ``entry_margin`` see
    :meth:`FInterval.as_window`). Runs that coincide are run once. Every entry also
    counts the outcome ``late_after_s`` after execution and the trials that settle
    (unstable early, the target late); ``pulse_curve`` sets the Power Pair edges of every
    pulse (default: the plans', :data:`cpg.constants.DEFAULT_PULSE_CURVE`).
    """
    for v in variants:
        if v not in VARIANTS:
            raise ValueError(f"variant {v!r}: allowed are {', '.join(VARIANTS)}")
    jobs: list[tuple] = []  # (pair, kind) in run order
    for pair in pairs:
        paper = PAPER_TRANSITIONS[pair]
        if "paper" in variants:
            jobs.append((pair, "paper"))
        if "switch" in variants or ("found" in variants and paper.strategy == "wait_switch"):
            if paper.strategy != "switch" or "paper" not in variants:
                jobs.append((pair, "switch"))
        if "found" in variants and paper.strategy == "wait_power_pair":
            jobs.append((pair, "power_pair_map"))
        if "found" in variants and paper.strategy in WAITING_STRATEGIES:
            jobs.append((pair, "found"))
    total = len(jobs) * n_trials
    done = [0]

    def sub_progress(k, _n):
        if progress is not None:
            progress(done[0] + k, total)

    common = dict(n_commands=n_trials, settle_s=settle_s, after_s=after_s, late_after_s=late_after_s,
                  dt_s=dt_s, progress=sub_progress, pulse_curve=pulse_curve)

    maps: dict[tuple, OutcomeMap] = {}
    table = SuccessTable(settings={
        "n_trials": n_trials, "settle_s": settle_s, "after_s": after_s, "late_after_s": late_after_s,
        "dt_s": dt_s, "entry_margin": entry_margin,
        "pulse_curve": pulse_curve or DEFAULT_PULSE_CURVE,
        "command_span_s": {s: command_span_s(s) for s in GAIT_NAMES},
        "success": "classifier label after_s (late: late_after_s) after the target takes effect equals the target gait",
        "settling": "unstable at after_s and the target at late_after_s",
    })
    windows: dict[tuple, tuple] = {}
    for pair, kind in jobs:
        paper = PAPER_TRANSITIONS[pair]
        if kind == "paper":
            maps[(pair, kind)] = outcome_map(*pair, None, **common)
        elif kind == "switch":
            maps[(pair, kind)] = outcome_map(*pair, "switch", **common)
        elif kind == "power_pair_map":
            maps[(pair, kind)] = outcome_map(*pair, "power_pair", pulse=paper.pulse, **common)
        elif kind == "found":
            base = maps[(pair, "switch" if paper.strategy == "wait_switch" else "power_pair_map")]
            ivs = base.intervals()
            best = best_window(ivs)
            windows[pair] = (best, ivs, base)
            if best is None:
                maps[(pair, kind)] = base
            else:
                maps[(pair, kind)] = outcome_map(*pair, paper.strategy, pulse=paper.pulse,
                                                 window=best.as_window(entry_margin), **common)
        done[0] += n_trials
    for pair in pairs:
        paper = PAPER_TRANSITIONS[pair]
        if "paper" in variants:
            table.entries.append(_entry(maps[(pair, "paper")], "paper"))
        if "switch" in variants:
            m = maps.get((pair, "switch")) or maps[(pair, "paper")]
            table.entries.append(_entry(m, "switch"))
        if "found" in variants:
            if paper.strategy in WAITING_STRATEGIES:
                best, ivs, base = windows[pair]
                note = "found intervals: " + ", ".join(
                    f"[{iv.low:.3f}, {iv.high:.3f}]{' (wraps)' if iv.wraps else ''} {iv.success_fraction:.0%}"
                    for iv in ivs[:4]
                ) if ivs else "no successful interval: ran without waiting"
                table.entries.append(_entry(maps[(pair, "found")], "found", note))
            else:
                m = maps.get((pair, "paper")) or outcome_map(*pair, None, **common)
                table.entries.append(_entry(m, "found", "no window in this strategy: same as (a)"))
    table.settings["found_windows"] = {
        f"{s}->{t}": (None if w[0] is None else w[0].to_dict()) for (s, t), w in windows.items()
    }
    return table


# ---------------------------------------------------------------------------
# Perturbations, Fig. "5gaits and perturbations"(f)


@dataclass
class PerturbationResult:
    gait: str
    before: GaitReading
    after: GaitReading
    kept: bool
    """Same label before and after, and every lag within ``lag_tolerance`` cycle."""
    lag_change: float
    """Largest circular change of a lag (neurons 2-4 behind 1), cycles."""

    def to_dict(self) -> dict:
        return {
            "gait": self.gait, "before": self.before.label, "after": self.after.label,
            "lags_before": list(self.before.lags), "lags_after": list(self.after.lags),
            "kept": self.kept, "lag_change": self.lag_change,
        }


@dataclass
class PerturbationRun:
    results: list[PerturbationResult]
    t_s: np.ndarray
    x: np.ndarray
    """x of every trial, shape (m, n_gaits, 8), sampled every record_every steps."""
    settings: dict


def perturbation_test(
    gaits: Sequence[str] = GAIT_NAMES,
    seed: int = 0,
    end_s: float = 25.0,
    noise_interval_s: float = 0.01,
    dt_s: float = DEFAULT_DT_S,
    schedule: PerturbationSchedule = PERTURBATIONS,
    analyse_s: float = 3.0,
    lag_tolerance: float = 0.05,
    record_every: int = 10,
) -> PerturbationRun:
    """Fig. "5gaits and perturbations"(f): perturb the hip neurons of each gait, compare rhythms.

    How a perturbation enters (the paper does not say; chosen and documented here):
    every perturbation is an instantaneous kick added to x1..x4 (the hip neurons' x).
    The constant 0.1 is added to all four at 11 s; the random one is one uniform draw
    in [-0.08, 0.08] per neuron at 12 s; each noise is a fresh uniform draw per neuron
    every ``noise_interval_s`` inside its interval (13-14 s, 14-15 s). Draws come from
    ``numpy.random.default_rng(seed)``. The rhythm is read over the ``analyse_s``
    before the first perturbation and over the last ``analyse_s`` of the run.
    """
    gaits = [check_gait(g) for g in gaits]
    dt = check_dt(dt_s)
    last_noise_end = max([schedule.random_time_s] + [e for _, e, _ in schedule.noise])
    if not (math.isfinite(end_s) and end_s >= last_noise_end + analyse_s):
        raise ValueError(f"end = {end_s!r} s: must be >= {last_noise_end + analyse_s} s")
    if not (math.isfinite(noise_interval_s) and noise_interval_s >= dt):
        raise ValueError(f"noise interval = {noise_interval_s!r} s: allowed range is [dt, inf)")
    rng = np.random.default_rng(seed)
    params = stack_params([gait_params(g) for g in gaits])
    args = _kernel.kernel_args(params)
    n = len(gaits)
    state = np.repeat(initial_state()[None], n, axis=0)
    step = [0]
    times, xs = [np.zeros(1)], [state[None, :, 0, :].copy()]

    def run_to(t_s: float) -> None:
        nonlocal state
        k = int(round(t_s / dt)) - step[0]
        if k <= 0:
            return
        k_rec = (k // record_every) * record_every
        state, rec = integrate(state, params, step[0] * dt, dt, k_rec, record_every, kernel_args=args)
        if rec.shape[0]:
            times.append(dt * (step[0] + record_every * np.arange(1, rec.shape[0] + 1)))
            xs.append(rec)
        step[0] += k_rec
        if k > k_rec:
            state, _ = integrate(state, params, step[0] * dt, dt, k - k_rec, 0, kernel_args=args)
            step[0] += k - k_rec

    run_to(schedule.constant_time_s)
    state[:, 0, :4] += schedule.constant
    run_to(schedule.random_time_s)
    state[:, 0, :4] += rng.uniform(-schedule.random_amplitude, schedule.random_amplitude, (n, 4))
    for start_s, stop_s, amplitude in schedule.noise:
        run_to(start_s)
        n_kicks = int(round((stop_s - start_s) / noise_interval_s))
        for j in range(n_kicks):
            state[:, 0, :4] += rng.uniform(-amplitude, amplitude, (n, 4))
            run_to(start_s + (j + 1) * noise_interval_s)
    run_to(end_s)
    t = np.concatenate(times)
    x = np.concatenate(xs, axis=0)
    first = schedule.constant_time_s
    sel_before = (t >= first - analyse_s) & (t < first)
    sel_after = t >= t[-1] - analyse_s
    before = classify_batch(t[sel_before], x[sel_before])
    after = classify_batch(t[sel_after], x[sel_after])
    results = []
    for g, b, a in zip(gaits, before, after):
        change = float(np.max(np.abs(circular_difference(a.lags, b.lags))))
        kept = bool(a.label == b.label and math.isfinite(change) and change <= lag_tolerance)
        results.append(PerturbationResult(g, b, a, kept, change))
    settings = {"seed": seed, "end_s": end_s, "noise_interval_s": noise_interval_s, "dt_s": dt,
                "analyse_s": analyse_s, "lag_tolerance": lag_tolerance}
    return PerturbationRun(results, t, x, settings)


# ---------------------------------------------------------------------------
# Gamma sweep, Fig. "phase relation"


@dataclass
class GammaSweep:
    gammas: np.ndarray
    lag_5_behind_1: np.ndarray
    """Phase lag of neuron 5's upward mid-level crossing behind neuron 1's, cycles in [0, 1)."""
    shift_5: np.ndarray
    """phi with x5(t) = x1(t + phi), cycles: Table "subgroup"'s convention, = (1 - lag) mod 1."""
    stable: np.ndarray
    """Neurons 1 and 5 (and the hip layer) on a stable 1:1 limit cycle (classifier's test)."""
    hip_label: list[str]
    period_s: np.ndarray
    settings: dict

    def to_dict(self) -> dict:
        return {
            "settings": self.settings,
            "rows": [
                {"gamma": float(g), "lag_5_behind_1": float(l), "shift_5": float(s),
                 "stable": bool(st), "hip_label": h, "period_s": float(p)}
                for g, l, s, st, h, p in zip(self.gammas, self.lag_5_behind_1, self.shift_5,
                                             self.stable, self.hip_label, self.period_s)
            ],
        }


def gamma_sweep(
    gammas: Sequence[float] | None = None,
    duration_s: float = 20.0,
    analyse_s: float = 5.0,
    dt_s: float = DEFAULT_DT_S,
    gait: str = "walk",
    record_every: int = 10,
    progress: Progress | None = None,
) -> GammaSweep:
    """Fig. "phase relation": sweep gamma (hip-to-knee coupling) with one gait's settings.

    One batched integrate call with per-trial weights. The hip-knee phase is read with the
    classifier's definition (upward mid-level crossings, circular mean) by treating
    neurons (1, 5, 3, 7) as the four columns; the limit cycle counts as stable when that
    reading and the hip layer's are both stable (period, swing and lags within 5 %).
    """
    if gammas is None:
        gammas = np.round(np.linspace(0.0, -1.0, 101), 4)
    g = np.asarray(gammas, float)
    if g.ndim != 1 or g.size == 0 or not np.all(np.isfinite(g)):
        raise ValueError(f"gammas: need a non-empty 1-D array of finite values, got shape {g.shape}")
    dt = check_dt(dt_s)
    if not (math.isfinite(duration_s) and duration_s > analyse_s > 0):
        raise ValueError(f"duration = {duration_s!r} s, analyse = {analyse_s!r} s: need duration > analyse > 0")
    weights = np.stack([coupling_weights(Couplings(gamma=float(v))) for v in g])  # validates range
    spec = GAITS[check_gait(gait)]
    params = layer_params(spec.hip, spec.knee, g.size, couplings=weights)
    n_steps = int(round(duration_s / dt))
    skip = int(round((duration_s - analyse_s) / dt))
    skip -= skip % record_every
    args = _kernel.kernel_args(params)
    state = np.repeat(initial_state()[None], g.size, axis=0)
    chunk = max(1, int(round(1.0 / dt)))  # report progress every simulated second
    done = 0
    while done < skip:
        k = min(chunk, skip - done)
        state, _ = integrate(state, params, done * dt, dt, k, 0, kernel_args=args)
        done += k
        if progress is not None:
            progress(done, n_steps)
    state, rec = integrate(state, params, skip * dt, dt, n_steps - skip, record_every, kernel_args=args)
    if progress is not None:
        progress(n_steps, n_steps)
    t = dt * (skip + record_every * np.arange(1, rec.shape[0] + 1))
    pair = classify_batch(t, rec[:, :, [0, 4, 2, 6]])
    hip = classify_batch(t, rec)
    lag = np.array([r.lags[0] for r in pair])
    stable = np.array([r.stable and h.stable for r, h in zip(pair, hip)])
    return GammaSweep(
        gammas=g, lag_5_behind_1=lag, shift_5=(1.0 - lag) % 1.0, stable=stable,
        hip_label=[h.label for h in hip], period_s=np.array([r.period_s for r in pair]),
        settings={"gait": gait, "duration_s": duration_s, "analyse_s": analyse_s, "dt_s": dt},
    )
