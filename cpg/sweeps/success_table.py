"""The 20-transition success table (section "Gait transition strategy"'s claim).

Three variants: the paper's strategies and windows, plain Switch, and the paper's
strategies with windows found from outcome maps (:mod:`cpg.sweeps.outcome_maps`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

from ..paper.constants import GAIT_NAMES
from ..paper.strategies import (
    COMMAND_START_S,
    DEFAULT_PULSE_CURVE,
    LATE_CHECK_S,
    PAPER_TRANSITIONS,
    TRANSITION_PAIRS,
)
from ..model.integrate import Progress
from .outcome_maps import MapGrid, OutcomeMap, map_from_rows, map_plan, map_tasks
from .windows import best_window
from ..transitions.outcomes import verdict_counts
from ..transitions.plans import command_span_s
from .tasks import Runner, run_serially
from ..transitions.runner import TransitionRun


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
    """Success / settling / failure counts (:data:`cpg.transitions.outcomes.VERDICTS`)."""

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


def table_jobs(pairs: Sequence[tuple[str, str]], variants: Sequence[str]) -> list[tuple]:
    """The outcome maps a table needs, (pair, kind), in run order; runs that coincide once.
    Kinds: "paper", "switch", "power_pair_map" (Power Pair without its wait, for (c)), and
    "found" (the paper's strategy in the window found from one of the two before)."""
    for v in variants:
        if v not in VARIANTS:
            raise ValueError(f"variant {v!r}: allowed are {', '.join(VARIANTS)}")
    jobs: list[tuple] = []
    for pair in pairs:
        paper = PAPER_TRANSITIONS[pair]
        if "paper" in variants or ("found" in variants and not paper.kind.waits):
            jobs.append((pair, "paper"))
        if "switch" in variants or ("found" in variants and paper.kind.waits and not paper.kind.pulses):
            if paper.strategy != "switch" or "paper" not in variants:
                jobs.append((pair, "switch"))
        if "found" in variants and paper.kind.waits and paper.kind.pulses:
            jobs.append((pair, "power_pair_map"))
        if "found" in variants and paper.kind.waits:
            jobs.append((pair, "found"))
    return jobs


def success_table(
    n_trials: int = 500,
    pairs: Sequence[tuple[str, str]] = TRANSITION_PAIRS,
    variants: Sequence[str] = VARIANTS,
    settle_s: float = COMMAND_START_S,
    run: TransitionRun = TransitionRun(late_after_s=LATE_CHECK_S),
    entry_margin: float = 0.0,
    progress: Progress | None = None,
    pulse_curve: str | None = None,
    runner: Runner | None = None,
    chunk: int = 100,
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
    pulse (default: the plans', :data:`cpg.paper.strategies.DEFAULT_PULSE_CURVE`).
    The maps run as tasks of ``chunk`` command times through ``runner`` (default: in this
    process), in two rounds: every map but the "found" ones, then those (their windows come
    from the first round).
    """
    jobs = table_jobs(pairs, variants)
    total = sum(n_trials for _ in jobs)
    done = [0]

    def run_maps(round_jobs: list[tuple]) -> None:
        tasks, spans = [], []
        for key, plan, times in round_jobs:
            part = map_tasks(plan, times, run, settle_s, chunk, label=key[1])
            spans.append((key, plan, len(tasks), len(tasks) + len(part)))
            tasks += part
        if runner is None:
            def sub(k, _n):
                if progress is not None:
                    progress(done[0] + k, total)
            rows = run_serially(tasks, sub)
        else:
            rows = runner(tasks)
        done[0] += sum(len(t.keys) for t in tasks)
        for key, plan, a, b in spans:
            maps[key] = map_from_rows(plan, [r for part in rows[a:b] for r in part], settle_s, run)

    def planned(pair, strategy, pulse=None, window=None):
        return map_plan(*pair, strategy, MapGrid(n_trials, None, settle_s), pulse, window, pulse_curve)

    maps: dict[tuple, OutcomeMap] = {}
    table = SuccessTable(settings={
        "n_trials": n_trials, "settle_s": settle_s, "after_s": run.after_s, "late_after_s": run.late_after_s,
        "dt_s": run.dt_s, "entry_margin": entry_margin,
        "pulse_curve": pulse_curve or DEFAULT_PULSE_CURVE,
        "command_span_s": {s: command_span_s(s) for s in GAIT_NAMES},
        "success": "classifier label after_s (late: late_after_s) after the target takes effect equals the target gait",
        "settling": "unstable at after_s and the target at late_after_s",
    })
    first = []
    for pair, kind in jobs:
        paper = PAPER_TRANSITIONS[pair]
        if kind == "paper":
            first.append(((pair, kind), *planned(pair, None)))
        elif kind == "switch":
            first.append(((pair, kind), *planned(pair, "switch")))
        elif kind == "power_pair_map":
            first.append(((pair, kind), *planned(pair, "power_pair", pulse=paper.pulse)))
    run_maps(first)
    windows: dict[tuple, tuple] = {}
    second = []
    for pair, kind in jobs:
        if kind != "found":
            continue
        paper = PAPER_TRANSITIONS[pair]
        base = maps[(pair, "power_pair_map" if paper.kind.pulses else "switch")]
        ivs = base.intervals()
        best = best_window(ivs)
        windows[pair] = (best, ivs, base)
        if best is None:
            maps[(pair, kind)] = base
            done[0] += n_trials
        else:
            second.append(((pair, kind), *planned(pair, paper.strategy, paper.pulse, best.as_window(entry_margin))))
    if second:
        run_maps(second)
    for pair in pairs:
        paper = PAPER_TRANSITIONS[pair]
        if "paper" in variants:
            table.entries.append(_entry(maps[(pair, "paper")], "paper"))
        if "switch" in variants:
            m = maps.get((pair, "switch")) or maps[(pair, "paper")]
            table.entries.append(_entry(m, "switch"))
        if "found" in variants:
            if paper.kind.waits:
                best, ivs, base = windows[pair]
                note = "found intervals: " + ", ".join(
                    f"[{iv.low:.3f}, {iv.high:.3f}]{' (wraps)' if iv.wraps else ''} {iv.success_fraction:.0%}"
                    for iv in ivs[:4]
                ) if ivs else "no successful interval: ran without waiting"
                table.entries.append(_entry(maps[(pair, "found")], "found", note))
            else:
                table.entries.append(_entry(maps[(pair, "paper")], "found", "no window in this strategy: same as (a)"))
    table.settings["found_windows"] = {
        f"{s}->{t}": (None if w[0] is None else w[0].to_dict()) for (s, t), w in windows.items()
    }
    return table
