"""Argument types for the three command lines (``python -m cpg``, ``python -m robots``,
``cpg-dashboard``): each names the value and the allowed range in one line.

Not numerics: argparse helpers only, and the flags the command lines share (``--dt``,
``--pulse-curve``, the early and late checks ``--after``/``--late``). A transition pair is spelled FROM:TO everywhere
(``bound:trot``; FROM->TO is read as well, but needs quoting in a shell).
"""

from __future__ import annotations

import argparse
import math

from ..paper.constants import DEFAULT_DT_S, GAIT_NAMES, MAX_DT_S
from ..paper.strategies import DEFAULT_PULSE_CURVE, EARLY_CHECK_S, LATE_CHECK_S, PULSE_CURVES, TRANSITION_PAIRS


class InputError(ValueError):
    """Bad input from the command line."""


class OneLineParser(argparse.ArgumentParser):
    """argparse, but a usage error is one line and exit code 2 (the usage stays in --help)."""

    def error(self, message: str):
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def number(text: str) -> float:
    """A finite number."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"{text!r}: must be a finite number")
    return value


def _holds(value, ok: bool, text: str, rule: str):
    """value if ok, else the one-line error "TEXT: must be RULE"."""
    if not ok:
        raise argparse.ArgumentTypeError(f"{text}: must be {rule}")
    return value


def positive(text: str) -> float:
    value = number(text)
    return _holds(value, value > 0, text, "> 0")


def non_negative(text: str) -> float:
    value = number(text)
    return _holds(value, value >= 0, text, ">= 0")


def _integer(text: str) -> int:
    try:
        return int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a whole number") from None


def count(text: str) -> int:
    """A whole number >= 1."""
    value = _integer(text)
    return _holds(value, value >= 1, text, ">= 1")


def dt(text: str) -> float:
    """An RK4 step in (0, MAX_DT_S] s."""
    value = number(text)
    if not 0.0 < value <= MAX_DT_S:
        raise argparse.ArgumentTypeError(f"dt = {text}: allowed range is (0, {MAX_DT_S:g}] s")
    return value


def port(text: str) -> int:
    value = _integer(text)
    if not 1 <= value <= 65535:
        raise argparse.ArgumentTypeError(f"--port {value}: allowed range is [1, 65535]")
    return value


def parse_pair(text: str) -> tuple[str, str]:
    """(source, target) from FROM:TO (or FROM->TO); ValueError naming the value otherwise."""
    cleaned = text.strip().replace(" ", "")
    parts = tuple(cleaned.split("->")) if "->" in cleaned else tuple(cleaned.split(":"))
    if len(parts) != 2 or parts not in TRANSITION_PAIRS:
        raise ValueError(f"transition pair {text!r}: allowed are FROM:TO of two different gaits among "
                         f"{', '.join(GAIT_NAMES)}")
    return parts  # type: ignore[return-value]


def pair(text: str) -> tuple[str, str]:
    """argparse type of one FROM:TO pair."""
    try:
        return parse_pair(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def pair_list(text: str) -> list[tuple[str, str]]:
    """argparse type of a comma list of pairs, ``bound:trot,walk:pace``."""
    return [pair(item) for item in text.split(",") if item.strip()]


def seed_list(text: str) -> list[int]:
    """argparse type of random seeds: ``LO:HI`` (LO, LO+1, ..., HI-1) or ``S1,S2,...``, whole numbers >= 0."""
    try:
        if ":" in text:
            lo, hi = (int(part) for part in text.split(":"))
            seeds = list(range(lo, hi))
        else:
            seeds = [int(part) for part in text.split(",") if part.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"seeds {text!r}: give LO:HI or S1,S2,... of whole numbers") from None
    if not seeds or min(seeds) < 0:
        raise argparse.ArgumentTypeError(f"seeds {text!r}: need at least one seed, each >= 0")
    return seeds


# ---------------------------------------------------------------------------
# Flags the command lines share


def add_dt(p) -> None:
    p.add_argument("--dt", type=dt, default=DEFAULT_DT_S, help=f"RK4 step in s, (0, {MAX_DT_S:g}] (default {DEFAULT_DT_S:g})")


def add_pulse_curve(p, default: str | None = None, what: str = "shape of the Power Pair edges") -> None:
    """--pulse-curve, one of cpg.paper.strategies.PULSE_CURVES (``default`` None: each plan's own)."""
    p.add_argument("--pulse-curve", choices=tuple(PULSE_CURVES), default=default,
                   help=f"{what} (default {DEFAULT_PULSE_CURVE}: the authors' code; paper_text: Appendix C's text)")


def add_checks(p, value=positive, early: str = "early outcome this long after the target takes effect",
               late: str = "late outcome") -> None:
    """--after and --late: the early and late checks after the target takes effect, s (type ``value``)."""
    p.add_argument("--after", type=value, default=EARLY_CHECK_S, help=f"{early}, s (default {EARLY_CHECK_S:g})")
    p.add_argument("--late", type=value, default=LATE_CHECK_S, help=f"{late}, s (> --after; default {LATE_CHECK_S:g})")
