"""How a transition is judged: the classifier's label at an early and a late check after the
target takes effect, and the verdict drawn from the two (success, settling, failure)."""

from __future__ import annotations

from typing import Sequence

import numpy as np

from ..analysis.classify import UNSTABLE, classify_batch
from ..paper.strategies import CHECK_SPAN_S

SETTLING = "settling"
"""Verdict of a trial that reads "unstable" at the early check and the target at the late one."""
VERDICTS = ("success", SETTLING, "failure")
"""How a trial is counted: the target at both checks (or at the only one), settling, or anything else."""
NEVER_REACHED = "window never reached"
"""Outcome of a Wait trial whose window F(x1) did not enter in time."""
UNFINISHED = "not in effect before the end"
"""Outcome of a single run whose trace ends before the target parameters take effect."""


def verdict(early: str | None, late: str | None, target: str) -> str:
    """"success", "settling" or "failure" of one trial from its early and late labels.

    Success: the target at the early check and, if there is a late check, at the late
    one too. Settling: "unstable" early (the classifier's 5 % stability rule, unchanged)
    and the target late. Everything else fails.
    """
    if late is None:
        return "success" if early == target else "failure"
    if late != target:
        return "failure"
    if early == target:
        return "success"
    return SETTLING if early == UNSTABLE else "failure"


def verdict_counts(verdicts: Sequence[str]) -> dict[str, int]:
    """How many trials have each of :data:`VERDICTS` (all three keys, zeros kept)."""
    return {v: sum(1 for x in verdicts if x == v) for v in VERDICTS}


def label_at(
    t_s: np.ndarray, x: np.ndarray, switch_s: float, check_s: float, span_s: float = CHECK_SPAN_S
) -> str | None:
    """The classifier's label of a trace at ``check_s`` after the target took effect.

    ``t_s`` (m,) and ``x`` (m, 8) are a trace on any clock; the label reads the samples in
    the ``span_s`` before switch_s + check_s (none before switch_s). None when the trace
    does not reach that time or holds fewer than 4 samples there.
    """
    t = np.asarray(t_s, float)
    stop = switch_s + check_s
    if t.size == 0 or stop > t[-1] + 1e-9:
        return None
    sel = (t >= max(switch_s, stop - span_s) - 1e-9) & (t <= stop + 1e-9)
    if sel.sum() < 4:
        return None
    return classify_batch(t[sel] - switch_s, np.asarray(x, float)[sel][:, None, :])[0].label
