"""Symmetry of the network and of its gaits (section 2, eq. (generator difference), Appendix B).

* :class:`Permutation` -- an immutable permutation of neurons 1..n in the paper's
  cycle notation, composed as eq. (group operation): ``(s1 * s2)(x) = s1(s2(x))``.
* :func:`generate_group` -- the closure of a set of generators.
* ``D4`` -- the eight elements of D4 on the hip neurons, from omega = (1324) and
  k = (13)(24), named as eq. (1): e, omega, omega^2, omega^3, k, k omega, ...
  (``k omega`` is the product k * omega: apply omega first).
* :func:`network_automorphisms` -- which of omega, kappa, lambda (and which elements
  of the group they generate) preserve the weighted coupling graph W.
* :func:`spatiotemporal_symmetries` -- from a trace of hip neurons 1-4: the set H of
  (sigma, theta) in D4 x [0, 1) with x_{sigma(i)}(t) = x_i(t + theta T) for all i,
  its spatial part K (theta = 0) and the cyclic quotient H/K with the phase shift
  each coset carries.

Convention check (Appendix B, walk): omega(1/4) with omega(1) = 3 says
x_3(t) = x_1(t + 1/4), the row of Table "subgroup".
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from fractions import Fraction
from types import MappingProxyType
from typing import Iterable, Mapping

import numpy as np

from .classify import circular_difference, classify
from .constants import D4_GENERATORS, EIGHT_NEURON_GENERATORS, GAIT_SYMMETRIES, N_NEURONS, Couplings, check_gait
from .integrate import simulate
from .network import coupling_weights, gait_params


# ---------------------------------------------------------------------------
# Permutations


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


# ---------------------------------------------------------------------------
# D4 on the four hip neurons (section 2, eq. (1))

OMEGA = Permutation.from_cycles(D4_GENERATORS["omega"], 4)
K_REFLECTION = Permutation.from_cycles(D4_GENERATORS["k"], 4)

D4_NAMES = ("e", "omega", "omega^2", "omega^3", "k", "k omega", "k omega^2", "k omega^3")
D4: Mapping[str, Permutation] = MappingProxyType(
    {
        name: (K_REFLECTION if name.startswith("k") else Permutation.identity(4)) * OMEGA**power
        for name, power in zip(D4_NAMES, (0, 1, 2, 3, 0, 1, 2, 3))
    }
)
"""The elements of eq. (1), e.g. D4["k omega"] = k * omega = (34)."""
_D4_NAME_OF = {p: name for name, p in D4.items()}

# Preferred coset representatives when naming H/K: rotations before reflections,
# but k before omega^2 so the quotients read as the paper's (pace, bound: Z2(k)).
_REPRESENTATIVE_ORDER = ("e", "omega", "k", "omega^2", "omega^3", "k omega", "k omega^2", "k omega^3")


def d4_name(p: Permutation) -> str:
    """Name of an element of D4 as in eq. (1)."""
    if p not in _D4_NAME_OF:
        raise ValueError(f"permutation {p}: not an element of D4 = <(1324), (13)(24)>")
    return _D4_NAME_OF[p]


def _subgroup(*names: str) -> frozenset[Permutation]:
    return generate_group([D4[n] for n in names]) if names else frozenset({D4["e"]})


SUBGROUPS_OF_D4: Mapping[str, frozenset[Permutation]] = MappingProxyType(
    {
        "1": _subgroup(),
        "Z2(omega^2)": _subgroup("omega^2"),
        "Z2(k)": _subgroup("k"),
        "Z2(k omega)": _subgroup("k omega"),
        "Z2(k omega^2)": _subgroup("k omega^2"),
        "Z2(k omega^3)": _subgroup("k omega^3"),
        "Z4(omega)": _subgroup("omega"),
        "D2(k, omega^2)": _subgroup("k", "omega^2"),
        "D2(k omega, omega^2)": _subgroup("k omega", "omega^2"),
        "D4(k, omega)": _subgroup("k", "omega"),
    }
)
"""All ten subgroups of D4, in the notation of Table "subgroup"."""


def subgroup_name(elements: Iterable[Permutation]) -> str:
    """Name of a subgroup of D4 in the notation of Table "subgroup"."""
    s = frozenset(elements)
    for name, group in SUBGROUPS_OF_D4.items():
        if group == s:
            return name
    raise ValueError(f"{sorted(str(p) for p in s)}: not a subgroup of D4")


# ---------------------------------------------------------------------------
# The eight-neuron network (eq. (generator difference))

EIGHT_GENERATORS: Mapping[str, Permutation] = MappingProxyType(
    {name: Permutation.from_cycles(c, N_NEURONS) for name, c in EIGHT_NEURON_GENERATORS.items()}
)
LAYER_SWAP_D4 = Permutation.from_cycles("(13)(24)(57)(68)", N_NEURONS)
"""k acting on both layers; eq. (generator difference) says kappa = lambda . this."""


def eight_neuron_group() -> frozenset[Permutation]:
    """The group generated by omega, kappa and lambda on neurons 1-8."""
    return generate_group(EIGHT_GENERATORS.values())


def is_automorphism(sigma: Permutation, weights: np.ndarray, atol: float = 1e-12) -> bool:
    """sigma preserves the weighted coupling graph: W[sigma(j), sigma(i)] = W[j, i] for all j, i."""
    w = _check_weights(weights)
    if sigma.degree != w.shape[0]:
        raise ValueError(f"permutation of degree {sigma.degree} for a {w.shape[0]}-neuron network")
    p = sigma.as_index()
    return bool(np.allclose(w[np.ix_(p, p)], w, rtol=0.0, atol=atol))


def _check_weights(weights: np.ndarray) -> np.ndarray:
    w = np.asarray(weights, dtype=float)
    if w.ndim != 2 or w.shape[0] != w.shape[1]:
        raise ValueError(f"weights of shape {w.shape}: expected a square (n, n) matrix, e.g. (8, 8)")
    if not np.all(np.isfinite(w)):
        raise ValueError("weights: must be finite")
    return w


@dataclass(frozen=True)
class AutomorphismReport:
    """Which symmetries of eq. (generator difference) the weighted network keeps."""

    generators: Mapping[str, bool]
    """omega, kappa, lambda: is each an automorphism of W?"""
    elements: frozenset[Permutation]
    """Elements of <omega, kappa, lambda> that are automorphisms (a subgroup)."""
    group_order: int
    """Order of <omega, kappa, lambda>."""
    name: str
    """"Z4(omega)" when the kept elements are exactly <omega>; else their generators."""
    full: frozenset[Permutation]
    """All automorphisms of W among the n! permutations of the neurons."""


def graph_automorphisms(weights: np.ndarray, atol: float = 1e-12) -> frozenset[Permutation]:
    """Every permutation of the neurons that preserves W (brute force over n!, n <= 8)."""
    w = _check_weights(weights)
    n = w.shape[0]
    if n > 8:
        raise ValueError(f"{n} neurons: brute force is limited to n <= 8")
    perms = np.array(list(itertools.permutations(range(n))), dtype=int)  # (n!, n)
    permuted = w[perms[:, :, None], perms[:, None, :]]  # W[p(j), p(i)]
    keep = np.all(np.abs(permuted - w[None]) <= atol, axis=(1, 2))
    return frozenset(Permutation(tuple(p + 1)) for p in perms[keep])


def network_automorphisms(weights: np.ndarray, atol: float = 1e-12) -> AutomorphismReport:
    """Which of omega, kappa, lambda and of the group they generate preserve W (8, 8).

    W[j, i] is the weight from neuron j to neuron i (``cpg.network.coupling_weights``);
    sigma is an automorphism when W[sigma(j), sigma(i)] = W[j, i] for all j, i.
    """
    w = _check_weights(weights)
    if w.shape != (N_NEURONS, N_NEURONS):
        raise ValueError(f"weights of shape {w.shape}: expected (8, 8)")
    gens = {name: is_automorphism(p, w, atol) for name, p in EIGHT_GENERATORS.items()}
    group = eight_neuron_group()
    kept = frozenset(p for p in group if is_automorphism(p, w, atol))
    omega_group = generate_group([EIGHT_GENERATORS["omega"]])
    if kept == omega_group:
        name = "Z4(omega)"
    elif kept == group:
        name = "<omega, kappa, lambda>"
    else:
        kept_gens = [n for n, ok in gens.items() if ok]
        name = f"order {len(kept)}" + (f" containing <{', '.join(kept_gens)}>" if kept_gens else "")
    return AutomorphismReport(MappingProxyType(gens), kept, len(group), name, graph_automorphisms(w, atol))


# ---------------------------------------------------------------------------
# Spatiotemporal symmetries of a gait (Appendix B, "Symmetry of gait", H/K theorem)


def shift_name(theta: float, tolerance: float = 0.05) -> str:
    """A phase shift in cycles as "0", "1/4", "1/2", "3/4", or two decimals if not near k/4."""
    q = round(theta * 4) / 4
    if abs(theta - q) <= tolerance:
        f = Fraction(q % 1.0).limit_denominator(4)
        return str(f)
    return f"{theta % 1.0:.2f}"


@dataclass(frozen=True)
class SpatiotemporalElement:
    """(sigma, theta): x_{sigma(i)}(t) = x_i(t + theta T) for all hip neurons i."""

    name: str
    permutation: Permutation
    shift: float
    """theta, cycles in [0, 1)."""
    lag_error: float
    """Largest circular error, over i, of the lag relation (cycles)."""
    waveform_error: float
    """Largest RMS of x_{sigma(i)}(t) - x_i(t + theta T) over the swing of x_i; nan from lags only."""

    @property
    def label(self) -> str:
        """e.g. "omega(1/4)"."""
        return f"{self.name}({shift_name(self.shift)})"


@dataclass(frozen=True)
class Coset:
    """A left coset g K of H/K with the phase shift its elements carry."""

    representative: str
    members: tuple[str, ...]
    shift: float


@dataclass(frozen=True)
class SymmetryReport:
    """H, K and H/K of one periodic pattern of the hip neurons."""

    lags: tuple[float, float, float]
    elements: tuple[SpatiotemporalElement, ...]
    H: frozenset[Permutation]
    K: frozenset[Permutation]
    H_name: str
    """Name of H in Table "subgroup" notation, e.g. "D2(k, omega^2)"."""
    K_name: str
    cosets: tuple[Coset, ...]
    """H/K, the identity coset K first, then by powers of the generating coset."""
    H_over_K: str
    """The cyclic quotient with the phase shift of its generator, e.g. "Z2(omega^2(1/2))"."""
    H_over_K_short: str
    """The same without the shift, as in Table "subgroup": "Z2(omega^2)"."""
    cyclic: bool
    """H/K is cyclic (always so for a periodic solution: theta is a homomorphism to the circle)."""


def symmetries_from_lags(lags, tolerance: float = 0.05) -> SymmetryReport:
    """H, K, H/K of the pattern whose neuron i lags neuron 1 by lags[i-2] cycles (ideal waveforms).

    With shifts phi_i = -lag_i (x_i(t) = x_1(t + phi_i)), (sigma, theta) is in H when
    phi_{sigma(i)} - phi_i = theta (mod 1) for every i, within ``tolerance`` cycle.
    """
    return _report(_lags_array(lags), tolerance, None)


def _lags_array(lags) -> np.ndarray:
    arr = np.asarray(lags, dtype=float)
    if arr.shape != (3,) or not np.all(np.isfinite(arr)):
        raise ValueError(f"lags {lags!r}: need three finite phase lags (neurons 2, 3, 4), cycles")
    return arr % 1.0


def _report(lags: np.ndarray, tolerance: float, waveform) -> SymmetryReport:
    if not 0.0 < tolerance < 0.25:
        raise ValueError(f"tolerance = {tolerance}: allowed range is (0, 0.25) cycle")
    phi = np.concatenate([[0.0], -lags]) % 1.0  # x_i(t) = x_1(t + phi_i), neuron i at index i-1
    elements = []
    for name in D4_NAMES:
        p = D4[name]
        idx = p.as_index()
        d = phi[idx] - phi  # theta candidates, one per neuron
        theta = float(np.angle(np.exp(2j * np.pi * d).mean()) / (2 * np.pi)) % 1.0
        err = float(np.abs(circular_difference(d - theta)).max())
        if err > tolerance:
            continue
        if abs(circular_difference(theta)) < 1e-9:
            theta = 0.0
        w_err = math.nan if waveform is None else waveform(idx, theta)
        if waveform is not None and w_err > waveform.tolerance:
            continue
        elements.append(SpatiotemporalElement(name, p, theta, err, w_err))
    # Spatial symmetries: theta = 0 within tolerance.
    K_el = [e for e in elements if abs(circular_difference(e.shift)) <= tolerance]
    H = frozenset(e.permutation for e in elements)
    K = frozenset(e.permutation for e in K_el)
    H_name = _safe_subgroup_name(H)
    K_name = _safe_subgroup_name(K)
    shift_of = {e.permutation: e.shift for e in elements}
    cosets, quotient, short, cyclic = _quotient(H, K, shift_of)
    return SymmetryReport(
        tuple(float(v) for v in lags),  # type: ignore[arg-type]
        tuple(elements),
        H,
        K,
        H_name,
        K_name,
        cosets,
        quotient,
        short,
        cyclic,
    )


def _safe_subgroup_name(s: frozenset[Permutation]) -> str:
    try:
        return subgroup_name(s)
    except ValueError:
        return "{" + ", ".join(d4_name(p) for p in sorted(s, key=lambda p: D4_NAMES.index(d4_name(p)))) + "}"


def _quotient(H, K, shift_of):
    """Left cosets gK of K in H, and a name of the cyclic quotient with its generator's shift."""
    if not K or not H or any(h * k not in H for h in H for k in K):
        return (), "not a group", "not a group", False
    ordered = [n for n in _REPRESENTATIVE_ORDER if D4[n] in H]
    cosets: list[frozenset[Permutation]] = []
    for n in ordered:
        c = frozenset(D4[n] * k for k in K)
        if c not in cosets:
            cosets.append(c)
    m = len(cosets)
    if m == 1:
        return (Coset("e", tuple(sorted(d4_name(p) for p in K)), 0.0),), "1", "1", True

    def coset_of(p):
        return next(c for c in cosets if p in c)

    # A generator of the quotient: the first representative whose powers reach every coset.
    for n in ordered:
        g = D4[n]
        powers = [coset_of(g**j) for j in range(m)]
        if len(set(powers)) == m:
            break
    else:
        return tuple(Coset(_rep(c), _names(c), shift_of[next(iter(c))]) for c in cosets), "not cyclic", "not cyclic", False
    out = tuple(Coset(_rep(c) if j else "e", _names(c), shift_of[g**j] if j else 0.0) for j, c in enumerate(powers))
    return out, f"Z{m}({n}({shift_name(shift_of[g])}))", f"Z{m}({n})", True


def _rep(c) -> str:
    return next(n for n in _REPRESENTATIVE_ORDER if D4[n] in c)


def _names(c) -> tuple[str, ...]:
    return tuple(n for n in D4_NAMES if D4[n] in c)


class _WaveformCheck:
    """Direct comparison of x_{sigma(i)}(t) with x_i(t + theta T) over the analysed cycles."""

    def __init__(self, t: np.ndarray, x: np.ndarray, period_s: float, window_s: tuple[float, float], tolerance):
        self.t, self.x, self.period_s, self.tolerance = t, x, period_s, tolerance
        start, end = window_s
        self.mask = (t >= start) & (t <= end - period_s)  # t + theta T stays inside the trace
        sel = (t >= start) & (t <= end)
        self.swing = x[sel].max(axis=0) - x[sel].min(axis=0)

    def __call__(self, idx: np.ndarray, theta: float) -> float:
        tt = self.t[self.mask]
        worst = 0.0
        for i in range(4):
            shifted = np.interp(tt + theta * self.period_s, self.t, self.x[:, i])
            diff = self.x[self.mask, idx[i]] - shifted
            rms = float(np.sqrt(np.mean(diff**2))) / max(float(self.swing[i]), 1e-12)
            worst = max(worst, rms)
        return worst


def spatiotemporal_symmetries(
    t_s: np.ndarray,
    x_hip: np.ndarray,
    tolerance: float = 0.05,
    waveform_tolerance: float | None = 0.1,
    n_cycles: int = 6,
) -> SymmetryReport:
    """H, K and H/K of a trace of the hip neurons: t_s (m,), x_hip (m, 4) (columns = neurons 1-4).

    The lags come from :func:`cpg.classify.classify` over the last ``n_cycles`` cycles;
    (sigma, theta) is kept when the lag relation holds within ``tolerance`` cycle and,
    unless ``waveform_tolerance`` is None, the signals themselves agree: the RMS of
    x_{sigma(i)}(t) - x_i(t + theta T) is at most that fraction of x_i's swing.
    Raises ValueError when the trace has no stable rhythm.
    """
    t = np.asarray(t_s, dtype=float)
    x = np.asarray(x_hip, dtype=float)
    if x.ndim != 2 or x.shape[1] < 4:
        raise ValueError(f"x_hip of shape {x.shape}: expected (m, 4) with hip neurons 1-4")
    x = x[:, :4]
    reading = classify(t, x, n_cycles=n_cycles)
    if not reading.stable:
        raise ValueError(f"trace reads {reading.label!r}: symmetries need a stable periodic rhythm")
    check = None
    if waveform_tolerance is not None:
        window = (t[-1] - (reading.n_cycles + 0.5) * reading.period_s, t[-1])
        if window[0] < t[0]:
            window = (t[0], t[-1])
        check = _WaveformCheck(t, x, reading.period_s, window, waveform_tolerance)
    return _report(np.array(reading.lags), tolerance, check)


def report_as_dict(report: SymmetryReport) -> dict:
    """A JSON-ready summary of a :class:`SymmetryReport` (names and shifts, cycles)."""
    return {
        "lags": list(report.lags),
        "H": report.H_name,
        "K": report.K_name,
        "H_over_K": report.H_over_K,
        "H_over_K_short": report.H_over_K_short,
        "elements": [
            {
                "name": e.name,
                "cycles": str(e.permutation),
                "shift": e.shift,
                "label": e.label,
                "lag_error": e.lag_error,
                "waveform_error": None if math.isnan(e.waveform_error) else e.waveform_error,
            }
            for e in report.elements
        ],
        "cosets": [
            {"representative": c.representative, "members": list(c.members), "shift": c.shift}
            for c in report.cosets
        ],
    }


def describe_gait(
    gait: str, dt_s: float = 1e-4, duration_s: float = 10.0, analyse_s: float = 2.0
) -> tuple[str, dict]:
    """Table "subgroup" beside the symmetries of the template pattern and of a simulated trace.

    Simulates the gait of Table "gait parameter" from the paper's initial state for
    ``duration_s`` and analyses the last ``analyse_s`` seconds. Returns (text, JSON-ready dict).
    Used by ``python -m cpg symmetry --gait G``.
    """
    check_gait(gait)
    if not (math.isfinite(analyse_s) and 0.0 < analyse_s < duration_s):
        raise ValueError(f"analyse_s = {analyse_s}: must be > 0 and < duration_s = {duration_s}")
    row = GAIT_SYMMETRIES[gait]
    ideal = symmetries_from_lags(row.lags)
    run = simulate(gait_params(gait), duration_s, dt_s, record_every=max(1, int(round(1e-3 / dt_s))))
    sel = run.t_s >= run.t_s[-1] - analyse_s - 1e-12
    measured = spatiotemporal_symmetries(run.t_s[sel], run.x[sel, 0, :4])
    auto = network_automorphisms(coupling_weights(Couplings()))

    def line(label, rep: SymmetryReport) -> str:
        els = ", ".join(e.label for e in rep.elements)
        return f"{label}: H = {rep.H_name}, K = {rep.K_name}, H/K = {rep.H_over_K}  [{els}]"

    lags = ", ".join(f"{v:.3f}" for v in measured.lags)
    text = "\n".join(
        [
            f"{gait}: Table 'subgroup' H = {row.H}, K = {row.K}, H/K = {row.H_over_K}; "
            f"lags of x2..x4 {tuple(round(v, 3) for v in row.lags)}",
            line("  template pattern", ideal),
            line(f"  measured (lags {lags}, last {analyse_s:g} s of {duration_s:g} s)", measured),
            f"  network automorphisms (alpha, beta, gamma, delta) = {Couplings().as_tuple()}: "
            f"{auto.name}; omega {auto.generators['omega']}, kappa {auto.generators['kappa']}, "
            f"lambda {auto.generators['lambda']}",
        ]
    )
    data = {
        "gait": gait,
        "paper": {"H": row.H, "K": row.K, "H_over_K": row.H_over_K, "lags": list(row.lags)},
        "template": report_as_dict(ideal),
        "measured": report_as_dict(measured),
        "automorphisms": {"name": auto.name, "generators": dict(auto.generators), "order": len(auto.elements)},
    }
    return text, data
