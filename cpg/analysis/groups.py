"""Permutations of neurons and the groups they generate (section 2, Appendix B), in the paper's
cycle notation, composed as eq. (group operation): ``(s1 * s2)(x) = s1(s2(x))``. Generic: no
gait and no network here (those are :mod:`cpg.analysis.symmetry`)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Iterable

import numpy as np


@dataclass(frozen=True, order=True)
class Permutation:
    """A permutation of 1..n; ``images[i - 1]`` is sigma(i). 1-based everywhere."""

    images: tuple[int, ...]

    def __post_init__(self) -> None:
        images = tuple(int(v) for v in self.images)
        if sorted(images) != list(range(1, len(images) + 1)):
            raise ValueError(f"images {self.images}: must be a rearrangement of 1..{len(images)}")
        object.__setattr__(self, "images", images)

    @property
    def degree(self) -> int:
        return len(self.images)

    @classmethod
    def identity(cls, degree: int) -> "Permutation":
        if degree < 1:
            raise ValueError(f"degree = {degree}: must be >= 1")
        return cls(tuple(range(1, degree + 1)))

    @classmethod
    def from_cycles(cls, notation: str, degree: int | None = None) -> "Permutation":
        """Parse cycle notation: "(1324)(5768)"; "e" or "()" is the identity.

        Neurons are single digits, or separated by commas for degrees above 9: "(1,10)".
        ``degree`` defaults to the largest neuron mentioned.
        """
        text = notation.replace(" ", "")
        cycles: list[list[int]] = []
        if text not in ("", "e", "()", "1"):
            if not (text.startswith("(") and text.endswith(")")):
                raise ValueError(f"cycle notation {notation!r}: expected e.g. '(1324)(5768)'")
            for body in text[1:-1].split(")("):
                if not body:
                    continue
                parts = body.split(",") if "," in body else list(body)
                if not all(p.isdigit() and int(p) >= 1 for p in parts):
                    raise ValueError(f"cycle notation {notation!r}: neurons must be integers >= 1")
                cycles.append([int(p) for p in parts])
        mentioned = [v for c in cycles for v in c]
        if len(mentioned) != len(set(mentioned)):
            raise ValueError(f"cycle notation {notation!r}: a neuron appears twice")
        n = max(mentioned, default=1) if degree is None else int(degree)
        if mentioned and max(mentioned) > n:
            raise ValueError(f"cycle notation {notation!r}: neuron {max(mentioned)} exceeds degree {n}")
        images = list(range(1, n + 1))
        for c in cycles:
            for a, b in zip(c, c[1:] + c[:1]):
                images[a - 1] = b
        return cls(tuple(images))

    def cycles(self) -> str:
        """Cycle notation without fixed points, each cycle starting at its smallest neuron;
        the identity is "()"."""
        seen: set[int] = set()
        out = []
        sep = "," if self.degree > 9 else ""
        for start in range(1, self.degree + 1):
            if start in seen or self(start) == start:
                continue
            cycle = [start]
            seen.add(start)
            nxt = self(start)
            while nxt != start:
                cycle.append(nxt)
                seen.add(nxt)
                nxt = self(nxt)
            out.append("(" + sep.join(str(v) for v in cycle) + ")")
        return "".join(out) or "()"

    def __str__(self) -> str:
        return self.cycles()

    def __call__(self, neuron: int) -> int:
        if not 1 <= neuron <= self.degree:
            raise ValueError(f"neuron {neuron}: allowed range is 1..{self.degree}")
        return self.images[neuron - 1]

    def __mul__(self, other: "Permutation") -> "Permutation":
        """eq. (group operation): (self * other)(x) = self(other(x))."""
        if not isinstance(other, Permutation):
            return NotImplemented
        if other.degree != self.degree:
            raise ValueError(f"degrees {self.degree} and {other.degree}: must be equal to compose")
        return Permutation(tuple(self.images[v - 1] for v in other.images))

    def inverse(self) -> "Permutation":
        inv = [0] * self.degree
        for i, v in enumerate(self.images, start=1):
            inv[v - 1] = i
        return Permutation(tuple(inv))

    def __pow__(self, exponent: int) -> "Permutation":
        result = Permutation.identity(self.degree)
        base = self if exponent >= 0 else self.inverse()
        for _ in range(abs(int(exponent))):
            result = result * base
        return result

    def is_identity(self) -> bool:
        return self.images == tuple(range(1, self.degree + 1))

    def order(self) -> int:
        """Smallest m >= 1 with sigma^m = e (the lcm of the cycle lengths)."""
        m, p = 1, self
        while not p.is_identity():
            p, m = p * self, m + 1
        return m

    def as_index(self) -> np.ndarray:
        """0-based image array: ``as_index()[i] = sigma(i + 1) - 1``."""
        return np.array(self.images, dtype=int) - 1


def generate_group(generators: Iterable[Permutation]) -> frozenset[Permutation]:
    """The group generated by the given permutations (closure under composition)."""
    gens = list(generators)
    if not gens:
        raise ValueError("generators: need at least one permutation")
    e = Permutation.identity(gens[0].degree)
    group = {e}
    frontier = [e]
    while frontier:
        new = []
        for g in frontier:
            for s in gens:
                h = g * s
                if h not in group:
                    group.add(h)
                    new.append(h)
        frontier = new
    return frozenset(group)
