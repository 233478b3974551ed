"""f^h of a stimulated neuron during a Power Pair pulse (Appendix C, Fig. "driving signals").

One implementation for both integrators: :func:`pulse_drive` is a numba ufunc, so the
numpy reference (:func:`cpg.model.network.effective_drive`) calls it on arrays and the compiled
kernel (:mod:`cpg.model._kernel`) calls it on scalars.

A pulse of length T_P rises over T_R = eta_R T_P from the source f to the peak R_P f,
holds, and falls over the last T_F = eta_F T_P to the target's f. Both edges follow the
same progress function p(t, T_edge) from 0 to 1, chosen by the curve
(:data:`cpg.paper.strategies.PULSE_CURVES`):

* ``paper_text`` -- p = log10(1 + 9 t / T_edge): eq. (rising edge falling edge) read
  literally (log10 over [1, 10] rising; log_0.1 over [0.1, 1] falling is the same shape
  mirrored, 1 + log10(0.1 + 0.9 t / T_edge)).
* ``authors`` -- p = log10(1 + t / r) / log10(1 + T_edge / r) with r = 1e-4 s: the authors'
  released implementation tabulates log10(i), i = 1 .. T_edge / dt + 1, one value per RK
  step of dt = r; written as a function of time it is the same curve at any step.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from ..paper.strategies import AUTHORS_PULSE_RESOLUTION_S, PULSE_CURVES, check_pulse_curve

PAPER_TEXT_CODE = 0.0
AUTHORS_CODE = 1.0
_CODES = {"paper_text": PAPER_TEXT_CODE, "authors": AUTHORS_CODE}
assert set(_CODES) == set(PULSE_CURVES)


def curve_code(name: str) -> float:
    """The number that stands for a pulse curve inside the parameter arrays."""
    return _CODES[check_pulse_curve(name)]


@numba.njit(cache=True, inline="always")
def _progress(t_s, edge_s, code):
    """How far along an edge of length edge_s the drive is at t_s in [0, edge_s]: 0 .. 1."""
    if edge_s <= 0.0:
        return 1.0
    if code == AUTHORS_CODE:
        r = AUTHORS_PULSE_RESOLUTION_S
        return math.log10(1.0 + t_s / r) / math.log10(1.0 + edge_s / r)
    return math.log10(1.0 + 9.0 * t_s / edge_s)


@numba.vectorize(["float64(float64, float64, float64, float64, float64, float64, float64, float64)"], cache=True)
def pulse_drive(tau_s, duration_s, rise_fraction, fall_fraction, start_drive, peak_drive, end_drive, code):
    """f at tau_s in [0, duration_s) after the pulse started (paper: T_P, eta_R, eta_F; R_P f in peak_drive).

    Broadcasts like any numpy ufunc; ``code`` from :func:`curve_code`.
    """
    rise_s = rise_fraction * duration_s
    fall_s = fall_fraction * duration_s
    if tau_s < rise_s:
        return start_drive + (peak_drive - start_drive) * _progress(max(tau_s, 0.0), rise_s, code)
    fall_start_s = duration_s - fall_s
    if tau_s < fall_start_s:
        return peak_drive
    return peak_drive - (peak_drive - end_drive) * _progress(min(tau_s - fall_start_s, fall_s), fall_s, code)


def pulse_envelope(tau_s, duration_s: float, rise_fraction: float, fall_fraction: float, curve: str):
    """The pulse's shape at tau_s after its start: 0 off, 1 at the peak R_P f (the rise and fall
    of :func:`pulse_drive` from 0 to 1 and back to 0); 0 outside [0, duration_s). For plots."""
    tau = np.asarray(tau_s, float)
    shape = pulse_drive(tau, duration_s, rise_fraction, fall_fraction, 0.0, 1.0, 0.0, curve_code(curve))
    return np.where((tau >= 0.0) & (tau < duration_s), shape, 0.0)
