"""Compiled fixed-step RK4 for the network (numba). Held to :mod:`cpg.network` by the tests.

The same equations as :func:`cpg.network.vector_field`, written per trial and per
neuron so that numba compiles them to a loop with no temporaries. Trials run in
parallel threads (``prange``). Indices here are 0-based.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from .pulse import pulse_drive

# Fast-math without the no-NaN and no-Inf assumptions, so that the finiteness check stays.
_FAST = {"reassoc", "contract", "afn", "arcp", "nsz"}


@numba.njit(cache=True, fastmath=_FAST, error_model="numpy", inline="always")
def _logistic(u):
    if u >= 0.0:
        return 1.0 / (1.0 + math.exp(-u))
    e = math.exp(u)
    return e / (1.0 + e)


@numba.njit(cache=True, fastmath=_FAST, error_model="numpy")
def _derivative(s, out, n, t, a, f, k1, k2, w, links, origin, p_start, p_dur, p_rise, p_fall, p_peak, p_end, p_mask, p_curve, b, p, q):
    tau = t - p_start[n]
    pulsing = tau >= 0.0 and tau < p_dur[n]
    last_k2 = math.nan
    last_sin = 0.0
    for i in range(8):
        coupling = 0.0
        for m in range(links.shape[1]):
            j = links[i, m]
            if j >= 0:
                coupling += w[n, j, i] * s[0, j]
        drive = f[n, i]
        if pulsing and p_mask[n, i] > 0.0:
            drive = pulse_drive(tau, p_dur[n], p_rise[n], p_fall[n], f[n, i], p_peak[n, i], p_end[n, i], p_curve[n])
        sine = 0.0
        if k1[n, i] != 0.0:
            if k2[n, i] != last_k2:  # neurons of a layer usually share k2: one sin per layer
                last_k2 = k2[n, i]
                last_sin = math.sin(last_k2 * (t - origin[n]))
            sine = k1[n, i] * last_sin
        fc = drive * (1.0 + sine + coupling)
        x = s[0, i]
        out[0, i] = a[n, i] * (_logistic(fc + b * s[1, i] - b * s[2, i]) - x)
        out[1, i] = x - p * s[1, i]
        out[2, i] = x - q * s[2, i]


@numba.njit(cache=True, fastmath=_FAST, error_model="numpy", inline="always")
def _euler_stage(out, s, h, k):
    """out = s + h k: the state at which RK4 evaluates its next stage."""
    for r in range(3):
        for i in range(8):
            out[r, i] = s[r, i] + h * k[r, i]


@numba.njit(cache=True, fastmath=_FAST, error_model="numpy")
def _advance_one(state, n, t0, dt, n_steps, record_every, records, bad, *args):
    s = state[n].copy()
    k1 = np.empty((3, 8))
    k2 = np.empty((3, 8))
    k3 = np.empty((3, 8))
    k4 = np.empty((3, 8))
    tmp = np.empty((3, 8))
    half = 0.5 * dt
    for step in range(n_steps):
        t = t0 + step * dt
        _derivative(s, k1, n, t, *args)
        _euler_stage(tmp, s, half, k1)
        _derivative(tmp, k2, n, t + half, *args)
        _euler_stage(tmp, s, half, k2)
        _derivative(tmp, k3, n, t + half, *args)
        _euler_stage(tmp, s, dt, k3)
        _derivative(tmp, k4, n, t + dt, *args)
        for r in range(3):
            for i in range(8):
                s[r, i] += dt / 6.0 * (k1[r, i] + 2.0 * k2[r, i] + 2.0 * k3[r, i] + k4[r, i])
        for r in range(3):
            for i in range(8):
                if not math.isfinite(s[r, i]):
                    bad[n, 0] = step + 1
                    bad[n, 1] = i
                    return
        state[n, :, :] = s
        if record_every > 0 and (step + 1) % record_every == 0:
            row = (step + 1) // record_every - 1
            for i in range(8):
                records[row, n, i] = s[0, i]
            if records.shape[2] > 8:  # F(x1) too (Appendix C, eq. Function_neuron1), dx1/dt exact
                _derivative(s, tmp, n, t + dt, *args)
                records[row, n, 8] = s[0, 0] if tmp[0, 0] >= 0.0 else 2.0 - s[0, 0]


@numba.njit(cache=True, fastmath=_FAST, error_model="numpy", parallel=True)
def advance_parallel(state, t0, dt, n_steps, record_every, records, bad, *args):
    for n in numba.prange(state.shape[0]):
        _advance_one(state, n, t0, dt, n_steps, record_every, records, bad, *args)


@numba.njit(cache=True, fastmath=_FAST, error_model="numpy")
def advance_serial(state, t0, dt, n_steps, record_every, records, bad, *args):
    for n in range(state.shape[0]):
        _advance_one(state, n, t0, dt, n_steps, record_every, records, bad, *args)


@numba.njit(cache=True, fastmath=_FAST, error_model="numpy")
def steps_until_window(state, t0, dt, max_steps, lo, hi, bad, *args):
    """Steps of trial 0 (state (1, 3, 8), not changed) until F(x1) first lies in [lo, hi].

    F(x1) = x1 if dx1/dt >= 0 else 2 - x1 (Appendix C, eq. Function_neuron1) is checked
    before each step, from the given state on; returns max_steps if it never enters, and
    stops early (bad[0, 0] >= 0) if the state blows up.
    """
    s = state.copy()
    d = np.empty((3, 8))
    no_records = np.empty((0, 1, 8))
    for k in range(max_steps):
        t = t0 + k * dt
        _derivative(s[0], d, 0, t, *args)
        x1 = s[0, 0, 0]
        f = x1 if d[0, 0] >= 0.0 else 2.0 - x1
        if lo <= f <= hi:
            return k
        _advance_one(s, 0, t, dt, 1, 0, no_records, bad, *args)
        if bad[0, 0] >= 0:
            return k
    return max_steps


def senders_of(weights: np.ndarray) -> np.ndarray:
    """For each receiver i, the senders j with a non-zero weight in any trial (-1 pads). Shape (8, m)."""
    used = np.any(weights != 0.0, axis=0)  # (8 senders, 8 receivers)
    width = max(1, int(used.sum(axis=0).max()))
    table = np.full((8, width), -1, dtype=np.int64)
    for i in range(8):
        senders = np.flatnonzero(used[:, i])
        table[i, : senders.size] = senders
    return table


def kernel_args(params) -> tuple:
    """The parameter arrays in the order the kernels take them."""
    c = np.ascontiguousarray
    st = params.stein
    return (
        c(params.rate_per_s, float), c(params.drive, float), c(params.sine_gain, float),
        c(params.sine_rad_per_s, float), c(params.weights, float),
        senders_of(params.weights),
        c(params.clock_origin_s, float),
        c(params.pulse_start_s, float), c(params.pulse_duration_s, float),
        c(params.pulse_rise_fraction, float), c(params.pulse_fall_fraction, float),
        c(params.pulse_peak_drive, float), c(params.pulse_end_drive, float),
        c(params.pulse_mask, float), c(params.pulse_curve, float), float(st.adaptation), float(st.y_rate_per_s), float(st.z_rate_per_s),
    )
