"""Spatiotemporal symmetries of a gait (Appendix B, "Symmetry of gait", the H/K theorem).

From a trace of hip neurons 1-4 (:func:`spatiotemporal_symmetries`) or from ideal lags
(:func:`symmetries_from_lags`): the set H of (sigma, theta) in D4 x [0, 1) with
x_{sigma(i)}(t) = x_i(t + theta T) for all i, its spatial part K (theta = 0) and the
cyclic quotient H/K with the phase shift each coset carries. D4 and its names are in
:mod:`cpg.analysis.d4`, the network's automorphisms in :mod:`cpg.analysis.automorphisms`;
:func:`analyse_gait` puts Table "subgroup" beside both.

Convention check (Appendix B, walk): omega(1/4) with omega(1) = 3 says
x_3(t) = x_1(t + 1/4), the row of Table "subgroup".
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from .automorphisms import AutomorphismReport, network_automorphisms
from .classify import ClassifierSettings, circular_difference, classify
from ..paper.constants import GAIT_SYMMETRIES, Couplings, GaitSymmetry, check_gait
from .d4 import D4, D4_NAMES, d4_name, subgroup_name
from .groups import Permutation
from ..model.integrate import simulate
from ..model.network import coupling_weights, gait_params

# Preferred coset representatives when naming H/K: rotations before reflections,
# but k before omega^2 so the quotients read as the paper's (pace, bound: Z2(k)).
_REPRESENTATIVE_ORDER = ("e", "omega", "k", "omega^2", "omega^3", "k omega", "k omega^2", "k omega^3")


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


def element_shift(lags, sigma: Permutation) -> tuple[float, float]:
    """The phase shift theta (cycles in [0, 1)) that fits (sigma, theta) best to the pattern whose
    neurons 2-4 lag neuron 1 by ``lags``, and the largest circular error of the relation
    phi_{sigma(i)} - phi_i = theta over i (with x_i(t) = x_1(t + phi_i), phi_i = -lag_i)."""
    phi = np.concatenate([[0.0], -_lags_array(lags)]) % 1.0  # neuron i at index i-1
    d = phi[sigma.as_index()] - phi  # theta candidates, one per neuron
    theta = float(np.angle(np.exp(2j * np.pi * d).mean()) / (2 * np.pi)) % 1.0
    err = float(np.abs(circular_difference(d - theta)).max())
    if abs(circular_difference(theta)) < 1e-9:
        theta = 0.0
    return theta, err


def _lags_array(lags) -> np.ndarray:
    arr = np.asarray(lags, dtype=float)
    if arr.shape != (3,) or not np.all(np.isfinite(arr)):
        raise ValueError(f"lags {lags!r}: need three finite phase lags (neurons 2, 3, 4), cycles")
    return arr % 1.0


def _report(lags: np.ndarray, tolerance: float, waveform) -> SymmetryReport:
    if not 0.0 < tolerance < 0.25:
        raise ValueError(f"tolerance = {tolerance}: allowed range is (0, 0.25) cycle")
    elements = []
    for name in D4_NAMES:
        p = D4[name]
        idx = p.as_index()
        theta, err = element_shift(lags, p)
        if err > tolerance:
            continue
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
        permuted, shifted = _overlay(self.t, self.x, idx, theta * self.period_s, self.mask)
        rms = np.sqrt(np.mean((permuted - shifted) ** 2, axis=0)) / np.maximum(self.swing, 1e-12)
        return float(rms.max())


def _overlay(t: np.ndarray, x: np.ndarray, idx: np.ndarray, shift_s: float, mask: np.ndarray):
    """x_{sigma(i)}(t) and x_i(t + theta T) (columns i) at the samples of ``mask``; ``idx`` is
    sigma as 0-based indices (idx[i] = sigma(i+1) - 1), shift_s = theta T."""
    tt = t[mask]
    shifted = np.stack([np.interp(tt + shift_s, t, x[:, i]) for i in range(x.shape[1])], axis=1)
    return x[mask][:, idx], shifted


WAVEFORM_TOLERANCE = 0.1
"""A relation x_sigma(i)(t) = x_i(t + theta T) holds on a trace when the RMS of the difference is
at most this fraction of each neuron's swing (with the lags within 0.05 cycle)."""


@dataclass(frozen=True)
class ElementOverlay:
    """Appendix B's relation x_{sigma(i)}(t) = x_i(t + theta T) for one (sigma, theta), side by
    side on a trace: ``permuted[:, i]`` is x_{sigma(i)}(t), ``shifted[:, i]`` is x_i(t + theta T)."""

    t_s: np.ndarray
    permuted: np.ndarray
    shifted: np.ndarray
    rms_error: np.ndarray
    """RMS of their difference per neuron i over x_i's swing (what H's waveform check bounds)."""
    shift_s: float = 0.0
    """theta T, the time shift of the right-hand side, s."""

    @property
    def worst_rms(self) -> float:
        return float(np.nanmax(self.rms_error)) if self.rms_error.size and np.isfinite(self.rms_error).any() \
            else math.nan

    def holds(self, waveform_tolerance: float = WAVEFORM_TOLERANCE) -> bool:
        """The relation holds on the trace as :func:`spatiotemporal_symmetries` checks it."""
        return bool(self.worst_rms <= waveform_tolerance)


def element_overlay(t_s, x, sigma: Permutation, shift_cycles: float, period_s: float) -> ElementOverlay:
    """Both sides of (sigma, theta)'s relation on the trace t_s (m,), x (m, n) (column i-1 is
    neuron i; sigma of degree n), at the samples whose t + theta T is still in the trace."""
    t, xs = np.asarray(t_s, float), np.asarray(x, float)
    if xs.ndim != 2 or xs.shape != (t.size, sigma.degree):
        raise ValueError(f"x of shape {xs.shape}: expected ({t.size}, {sigma.degree}) for a permutation of "
                         f"degree {sigma.degree}")
    if not (math.isfinite(shift_cycles) and math.isfinite(period_s) and period_s > 0):
        raise ValueError(f"shift {shift_cycles!r} cycles, period {period_s!r} s: need finite values, period > 0")
    shift_s = (shift_cycles % 1.0) * period_s
    mask = t + shift_s <= t[-1]
    permuted, shifted = _overlay(t, xs, sigma.as_index(), shift_s, mask)
    swing = xs.max(axis=0) - xs.min(axis=0)
    rms = np.sqrt(np.mean((permuted - shifted) ** 2, axis=0)) / np.maximum(swing, 1e-12) if mask.any() \
        else np.full(xs.shape[1], np.nan)
    return ElementOverlay(t[mask], permuted, shifted, rms, shift_s)


def spatiotemporal_symmetries(
    t_s: np.ndarray,
    x_hip: np.ndarray,
    tolerance: float = 0.05,
    waveform_tolerance: float | None = WAVEFORM_TOLERANCE,
    n_cycles: int = 6,
) -> SymmetryReport:
    """H, K and H/K of a trace of the hip neurons: t_s (m,), x_hip (m, 4) (columns = neurons 1-4).

    The lags come from :func:`cpg.analysis.classify.classify` over the last ``n_cycles`` cycles;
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
    reading = classify(t, x, ClassifierSettings(n_cycles=n_cycles))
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


@dataclass
class GaitSymmetryAnalysis:
    """Table "subgroup" beside the symmetries of the template pattern and of a simulated trace."""

    gait: str
    paper: GaitSymmetry
    template: SymmetryReport
    measured: SymmetryReport
    automorphisms: AutomorphismReport
    duration_s: float
    analyse_s: float


def analyse_gait(gait: str, dt_s: float = 1e-4, duration_s: float = 10.0, analyse_s: float = 2.0) -> GaitSymmetryAnalysis:
    """Simulate the gait of Table "gait parameter" from the paper's initial state for
    ``duration_s`` and analyse the last ``analyse_s`` seconds (``python -m cpg symmetry``)."""
    check_gait(gait)
    if not (math.isfinite(analyse_s) and 0.0 < analyse_s < duration_s):
        raise ValueError(f"analyse_s = {analyse_s}: must be > 0 and < duration_s = {duration_s}")
    row = GAIT_SYMMETRIES[gait]
    run = simulate(gait_params(gait), duration_s, dt_s, record_every=max(1, int(round(1e-3 / dt_s))))
    sel = run.t_s >= run.t_s[-1] - analyse_s - 1e-12
    return GaitSymmetryAnalysis(
        gait, row, symmetries_from_lags(row.lags), spatiotemporal_symmetries(run.t_s[sel], run.x[sel, 0, :4]),
        network_automorphisms(coupling_weights(Couplings())), duration_s, analyse_s,
    )
