"""Argument types for the three command lines (``python -m cpg``, ``python -m robots``,
``cpg-dashboard``): each names the value and the allowed range in one line.

Not numerics: argparse helpers only, and the flags the command lines share (``--dt``,
``--pulse-curve``, the early and late checks ``--after``/``--late``). A transition pair is spelled FROM:TO everywhere
(``bound:trot``; FROM->TO is read as well, but needs quoting in a shell). Every list flag takes
its values apart (``--pairs walk:trot bound:trot``) or as one comma list (:func:`add_list`).
"""

from __future__ import annotations

import argparse
import math
from typing import Any, Callable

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


def choice_of(allowed, what: str) -> Callable[[str], str]:
    """argparse type of one of ``allowed`` (an item of a list flag whose items are names)."""
    allowed = tuple(allowed)

    def read(text: str) -> str:
        if text not in allowed:
            raise argparse.ArgumentTypeError(f"{what} {text!r}: allowed are {', '.join(allowed)}")
        return text

    read.__name__ = what
    return read


def whole(text: str) -> int:
    """A whole number."""
    return _integer(text)


class ListFlag(argparse.Action):
    """A list flag: its values given apart, ``--pairs walk:trot bound:trot`` (the form the help
    documents), as one comma list, ``--pairs walk:trot,bound:trot``, or both; the same list."""

    def __call__(self, parser, namespace, values, option_string=None):
        setattr(namespace, self.dest, [item for token in values for item in token])


def add_list(p, flag: str, item: Callable[[str], Any], split: bool = True, **kwargs) -> None:
    """A list flag (:class:`ListFlag`) whose items ``item`` reads, each naming a bad value in one
    line: the one form of every list flag of the command lines. ``split`` False: ``item`` reads
    a whole token into a list itself (the seeds' LO:HI)."""

    def token(text: str) -> list:
        if not split:
            return list(item(text))
        parts = [part.strip() for part in text.split(",") if part.strip()]
        if not parts:
            raise argparse.ArgumentTypeError(f"{text!r}: give at least one value")
        return [item(part) for part in parts]

    token.__name__ = getattr(item, "__name__", "value")
    p.add_argument(flag, type=token, nargs="+", action=ListFlag, **kwargs)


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


def add_kernel(p) -> None:
    """--kernel, one of cpg.model.integrate.KERNELS: the compiled kernel the trials run on."""
    from ..model.integrate import KERNELS

    p.add_argument("--kernel", choices=KERNELS, default=KERNELS[0],
                   help="compiled RK4 kernel: exact (libm's exp, default) or vector (a polynomial exp "
                        "vectorised across trials; bench/bench_vector_kernel.py measures both)")


def add_refine(p) -> None:
    """--refine STRIDE and --full: an outcome map refined at its edges, or the plain map (the default)."""
    from ..sweeps.outcome_maps import REFINE_STRIDE

    p.add_argument("--refine", type=count, default=1, metavar="STRIDE",
                   help="refine the map at its edges: a trial at every STRIDE-th command, then only between "
                        "neighbours whose outcomes differ, the rest filled from neighbours (e.g. "
                        f"{REFINE_STRIDE}; it can miss outcome islands narrower than STRIDE commands, "
                        "docs/reproduction.md 3.7); default 1: a trial at every command")
    p.add_argument("--full", action="store_true", help="the plain map, a trial at every command (overrides --refine)")


def map_stride(args) -> int:
    """The stride of the map ``--refine`` / ``--full`` ask for (1: the plain map)."""
    return 1 if args.full else int(args.refine)


def add_pulse_curve(p, default: str | None = None, what: str = "shape of the Power Pair edges") -> None:
    """--pulse-curve, one of cpg.paper.strategies.PULSE_CURVES (``default`` None: each plan's own)."""
    p.add_argument("--pulse-curve", choices=tuple(PULSE_CURVES), default=default,
                   help=f"{what} (default {DEFAULT_PULSE_CURVE}: the authors' code; paper_text: Appendix C's text)")


def add_checks(p, value=positive, early: str = "early outcome this long after the target takes effect",
               late: str = "late outcome") -> None:
    """--after and --late: the early and late checks after the target takes effect, s (type ``value``)."""
    p.add_argument("--after", type=value, default=EARLY_CHECK_S, help=f"{early}, s (default {EARLY_CHECK_S:g})")
    p.add_argument("--late", type=value, default=LATE_CHECK_S, help=f"{late}, s (> --after; default {LATE_CHECK_S:g})")
