"""Compiled fixed-step RK4 for the network (numba). Held to :mod:`cpg.model.network` by the tests.

The same equations as :func:`cpg.model.network.vector_field`. The trials are cut into blocks of
at most ``_BLOCK``; inside a block the trial axis is innermost (state (3, 8, B), parameters
(8, B)), so each loop over a block's trials runs over contiguous memory and LLVM
vectorises it. exp and sin stay scalar library calls (no vector math library here), each
in a loop of its own, so that the rest of the step vectorises around them (the "exact" kernel);
the "vector" kernel (``vector=True``) evaluates the logistic with :func:`exp_vector`, a
polynomial exponential that LLVM vectorises with the rest (4 doubles per AVX2 op). Blocks run in
parallel threads (``prange``); which trials share a block depends only on the number of
trials, so serial and parallel runs agree bit for bit. Indices here are 0-based.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from llvmlite import ir
from numba.extending import intrinsic

from .pulse import pulse_drive

# Fast-math without the no-NaN and no-Inf assumptions, so that the finiteness check stays.
_FAST = {"reassoc", "contract", "afn", "arcp", "nsz"}
_BLOCK = 64  # trials per block at most (the vectorised axis)
_LANES = 8  # a block wider than this is padded to a multiple of it (doubles in an AVX-512 register)
_LARGEST = np.finfo(np.float64).max  # |x| <= this: x is finite (not inf, not NaN)
_JIT = dict(cache=True, fastmath=_FAST, error_model="numpy")


@numba.njit(inline="always", **_JIT)
def _logistic(u):
    """1 / (1 + exp(-u)) of eq. (stein model), without overflow for any finite u."""
    e = math.exp(-abs(u))
    return (1.0 if u >= 0.0 else e) / (1.0 + e)


@intrinsic
def _double_of_bits(typingctx, bits):
    """The float64 whose IEEE 754 bit pattern is the int64 ``bits`` (a bit cast, no conversion)."""
    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], ir.DoubleType())
    return numba.types.float64(numba.types.int64), codegen


@intrinsic
def _bits_of_double(typingctx, x):
    """The IEEE 754 bit pattern of the float64 ``x`` as an int64 (a bit cast, no conversion)."""
    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], ir.IntType(64))
    return numba.types.int64(numba.types.float64), codegen


_LOG2_E = 1.4426950408889634  # 1 / ln 2
_LN2_HI = 6.93147180369123816490e-01  # ln 2 to 32 bits: k * _LN2_HI is exact for |k| < 2**20
_LN2_LO = 1.90821492927058770002e-10  # ln 2 - _LN2_HI
_ROUND = 6755399441055744.0  # 1.5 * 2**52: y + _ROUND rounds y to an integer held in the low bits
_EXP_FLOOR = -708.0  # exp(-708) ~ 3.3e-308, still a normal double


# Not inlined by numba and without reassociation, so that neither the rounding trick nor the
# split of ln 2 is folded away; LLVM inlines it into the calling loop and vectorises it there.
@numba.njit(cache=True, fastmath={"contract"}, error_model="numpy")
def exp_vector(x):
    """exp(x) for x <= 0, branch-free so that a loop of it vectorises (libm's exp is a call).

    Range reduction x = k ln 2 + r, k = round(x / ln 2), |r| <= ln 2 / 2 (Cody and Waite: ln 2
    in two parts), exp(r) by its Taylor polynomial of degree 13 (the remainder
    r^14 / 14! < 5e-18), times 2^k built in the exponent bits. x is clamped to -708 first
    (below it the result is 3.3e-308 instead of a smaller or subnormal value). Measured against
    np.exp over [-708, 0]: at most 1 ulp (bench/bench_vector_kernel.py).
    """
    x = max(x, _EXP_FLOOR)
    shifted = x * _LOG2_E + _ROUND
    k = shifted - _ROUND
    r = (x - k * _LN2_HI) - k * _LN2_LO
    p = 1.0 / 6227020800.0  # 1/13!, then Horner down to 1/0!
    p = p * r + 1.0 / 479001600.0
    p = p * r + 1.0 / 39916800.0
    p = p * r + 1.0 / 3628800.0
    p = p * r + 1.0 / 362880.0
    p = p * r + 1.0 / 40320.0
    p = p * r + 1.0 / 5040.0
    p = p * r + 1.0 / 720.0
    p = p * r + 1.0 / 120.0
    p = p * r + 1.0 / 24.0
    p = p * r + 1.0 / 6.0
    p = p * r + 0.5
    p = p * r + 1.0
    p = p * r + 1.0
    # 2^k: k + 1023 in the exponent field (k >= -1022 after the clamp)
    return p * _double_of_bits((_bits_of_double(shifted) - _bits_of_double(_ROUND) + 1023) << 52)


@numba.njit(inline="always", **_JIT)
def _logistic_vector(u):
    """:func:`_logistic` with :func:`exp_vector` in place of libm's exp (eq. (stein model))."""
    e = exp_vector(-abs(u))
    return (1.0 if u >= 0.0 else e) / (1.0 + e)


@numba.njit(inline="always", **_JIT)
def _finite(x):
    """Not inf, not NaN (a comparison: math.isfinite's x - x was folded away under fast-math)."""
    return abs(x) <= _LARGEST


@numba.njit(**_JIT)
def logistic_loop(u, out):
    """out[i] = logistic(u[i]) over a contiguous array: the bound the kernel is measured against."""
    for i in range(u.size):
        out[i] = _logistic(u[i])


@numba.njit(**_JIT)
def logistic_loop_vector(u, out):
    """:func:`logistic_loop` with the vector kernel's logistic (:func:`_logistic_vector`)."""
    for i in range(u.size):
        out[i] = _logistic_vector(u[i])


@numba.njit(**_JIT)
def exp_loop(x, out):
    """out[i] = exp_vector(x[i]): the exponential measured against np.exp."""
    for i in range(x.size):
        out[i] = exp_vector(x[i])


# Rows of the parameter arrays of kernel_args: per neuron (8, B) and per trial (B,) in a block.
RATE, DRIVE, GAIN, OMEGA, PEAK, END, MASK = range(7)  # paper: a, f, k_1, k_2; the pulse's R_P f, end f, neurons
ORIGIN, START, DURATION, RISE, FALL, CURVE = range(6)  # sinusoid's clock origin; pulse start, T_P, eta_R, eta_F, curve


@numba.njit(inline="always", **_JIT)
def _prepare(t, width, clock, sine, pulsed, neuron, trial, sine_row):
    """At time t: sin(k_2 (t - origin)) of the rows that hold one, and whether any trial is in a
    Power Pair pulse (Appendix C); if so ``pulsed`` holds every neuron's f, the pulse applied.
    ``clock`` = (time prepared, pulsing): nothing is recomputed for the time already prepared."""
    if clock[0] == t:
        return clock[1] != 0.0
    for i in range(8):
        if sine_row[i] == i:
            for n in range(width):
                sine[i, n] = math.sin(neuron[OMEGA, i, n] * (t - trial[ORIGIN, n]))
    any_pulse = False
    for n in range(width):
        tau = t - trial[START, n]
        if tau >= 0.0 and tau < trial[DURATION, n]:
            any_pulse = True
    if any_pulse:
        for n in range(width):
            tau = t - trial[START, n]
            on = tau >= 0.0 and tau < trial[DURATION, n]
            for i in range(8):
                pulsed[i, n] = neuron[DRIVE, i, n]
                if on and neuron[MASK, i, n] > 0.0:
                    pulsed[i, n] = pulse_drive(tau, trial[DURATION, n], trial[RISE, n], trial[FALL, n],
                                               neuron[DRIVE, i, n], neuron[PEAK, i, n], neuron[END, i, n],
                                               trial[CURVE, n])
    clock[0] = t
    clock[1] = 1.0 if any_pulse else 0.0
    return any_pulse


@numba.njit(inline="always", **_JIT)
def _input_row(i, width, x, pulsing, pulsed, sine, u, neuron, weights, links, sine_row, b):
    """u[i] = f_ci + b y_i - b z_i of neuron i for every trial of the block (eqs. driving
    signals, stein model): the argument of the logistic."""
    r = sine_row[i]
    if r >= 0:
        for n in range(width):
            u[i, n] = 1.0 + neuron[GAIN, i, n] * sine[r, n]
    else:
        for n in range(width):
            u[i, n] = 1.0
    for m in range(links.shape[1]):
        j = links[i, m]
        if j >= 0:
            for n in range(width):
                u[i, n] += weights[i, m, n] * x[0, j, n]
    for n in range(width):
        f = pulsed[i, n] if pulsing else neuron[DRIVE, i, n]
        u[i, n] = f * u[i, n] + b * x[1, i, n] - b * x[2, i, n]


@numba.njit(inline="always", **_JIT)
def _derivative(width, x, out, pulsing, pulsed, sine, u, neuron, weights, links, sine_row, b, p, q, vector):
    """out = d(state)/dt of eq. (stein model) at the block's state x (3, 8, B); ``vector``: the
    logistic through :func:`exp_vector`."""
    for i in range(8):
        _input_row(i, width, x, pulsing, pulsed, sine, u, neuron, weights, links, sine_row, b)
    if vector:
        for i in range(8):
            for n in range(width):
                u[i, n] = _logistic_vector(u[i, n])
    else:
        for i in range(8):
            for n in range(width):
                u[i, n] = _logistic(u[i, n])
    for i in range(8):
        for n in range(width):
            out[0, i, n] = neuron[RATE, i, n] * (u[i, n] - x[0, i, n])
            out[1, i, n] = x[0, i, n] - p * x[1, i, n]
            out[2, i, n] = x[0, i, n] - q * x[2, i, n]


@numba.njit(_nrt=False, **_JIT)  # allocates nothing: no reference counting in the loop
def _run_block(state, k, t0, dt, n_steps, record_every, records, bad, lo, hi, search, single, vector, work, rows,
               clock, neurons, trials, all_weights, links, sine_row, b, p, q):
    """RK4 steps of block k of ``state`` (n, 3, 8), written back at the end (``single``: the
    block is one trial, B = 1, a compile-time constant); ``work``
    (4, 24 B), ``rows`` (3, 8, B) and ``clock`` (2,) are its scratch (:func:`_scratch`);
    ``vector``: the logistic through :func:`exp_vector` (the vector kernel).

    With ``search`` (one trial): no write-back; stops before the first step at which
    F(x1) lies in [lo, hi] and returns its index (n_steps if none). A non-finite state
    marks bad[trial] = (step, neuron) of its trials and stops the block (no write-back).
    """
    neuron, trial, weights = neurons[k], trials[k], all_weights[k]
    width = 1 if single else neuron.shape[2]  # a literal: one trial compiles to scalar code
    size = 24 * width
    n0 = k * width
    n_real = min(width, state.shape[0] - n0)
    s_flat, d_flat, stage_flat, acc = work[0], work[1], work[2], work[3]
    s = s_flat.reshape((3, 8, width))
    d = d_flat.reshape((3, 8, width))
    stage = stage_flat.reshape((3, 8, width))
    u, sine, pulsed = rows[0], rows[1], rows[2]
    for n in range(width):  # padding lanes repeat the block's last trial (so do their parameters)
        src = n0 + min(n, n_real - 1)
        for r in range(3):
            for i in range(8):
                s[r, i, n] = state[src, r, i]
    sine[:, :] = 0.0
    clock[0] = math.nan
    half = 0.5 * dt
    sixth = dt / 6.0
    for step in range(n_steps):
        # the classical stages: k1 at t, k2 and k3 at t + dt/2, k4 at t + dt
        t = t0 + step * dt
        pulsing = _prepare(t, width, clock, sine, pulsed, neuron, trial, sine_row)
        _derivative(width, s, d, pulsing, pulsed, sine, u, neuron, weights, links, sine_row, b, p, q, vector)
        if search:  # F(x1) before this step (Appendix C, eq. Function_neuron1)
            x1 = s[0, 0, 0]
            f_x1 = x1 if d[0, 0, 0] >= 0.0 else 2.0 - x1
            if lo <= f_x1 <= hi:
                return step
        for e in range(size):
            acc[e] = d_flat[e]
            stage_flat[e] = s_flat[e] + half * d_flat[e]
        for c in range(1, 4):
            pulsing = _prepare(t + half if c < 3 else t + dt, width, clock, sine, pulsed, neuron, trial, sine_row)
            _derivative(width, stage, d, pulsing, pulsed, sine, u, neuron, weights, links, sine_row, b, p, q,
                        vector)
            weight = 1.0 if c == 3 else 2.0
            h = dt if c == 2 else half
            for e in range(size):
                acc[e] += weight * d_flat[e]
                stage_flat[e] = s_flat[e] + h * d_flat[e]  # unused after k4
        finite = True
        for e in range(size):
            s_flat[e] += sixth * acc[e]
            finite &= _finite(s_flat[e])
        if not finite:
            for n in range(n_real):
                for e in range(24):
                    if not _finite(s[e // 8, e % 8, n]):
                        bad[n0 + n, 0] = step + 1
                        bad[n0 + n, 1] = e % 8
                        break
            return step
        if record_every > 0 and (step + 1) % record_every == 0:
            row = (step + 1) // record_every - 1
            for n in range(n_real):
                for i in range(8):
                    records[row, n0 + n, i] = s[0, i, n]
            if records.shape[2] > 8:  # F(x1) too (Appendix C, eq. Function_neuron1), dx1/dt exact
                _input_row(0, width, s, pulsing, pulsed, sine, u, neuron, weights, links, sine_row, b)  # at t + dt
                for n in range(n_real):
                    x1 = s[0, 0, n]
                    g = _logistic_vector(u[0, n]) if vector else _logistic(u[0, n])
                    rising = neuron[RATE, 0, n] * (g - x1) >= 0.0
                    records[row, n0 + n, 8] = x1 if rising else 2.0 - x1
    if not search:
        for n in range(n_real):
            for r in range(3):
                for i in range(8):
                    state[n0 + n, r, i] = s[r, i, n]
    return n_steps


@numba.njit(inline="always", **_JIT)
def _scratch(width):
    """The scratch of one block: work (4, 24 B), rows (3, 8, B), clock (2,)."""
    return np.empty((4, 24 * width)), np.empty((3, 8, width)), np.empty(2)


@numba.njit(parallel=True, **_JIT)
def _advance_parallel(vector, state, t0, dt, n_steps, record_every, records, bad, *args):
    for k in numba.prange(args[0].shape[0]):
        work, rows, clock = _scratch(args[0].shape[3])
        _run_block(state, k, t0, dt, n_steps, record_every, records, bad, 0.0, 0.0, False, False, vector, work, rows,
                   clock, *args)


@numba.njit(**_JIT)
def _advance_serial(vector, state, t0, dt, n_steps, record_every, records, bad, *args):
    work, rows, clock = _scratch(args[0].shape[3])
    if args[0].shape[3] == 1 and args[0].shape[0] == 1:  # one trial (the live network): scalar code
        _run_block(state, 0, t0, dt, n_steps, record_every, records, bad, 0.0, 0.0, False, True, vector, work, rows,
                   clock, *args)
        return
    for k in range(args[0].shape[0]):
        _run_block(state, k, t0, dt, n_steps, record_every, records, bad, 0.0, 0.0, False, False, vector, work, rows,
                   clock, *args)


@numba.njit(**_JIT)
def _steps_until_window(vector, state, t0, dt, max_steps, lo, hi, bad, *args):
    work, rows, clock = _scratch(args[0].shape[3])
    return _run_block(state, 0, t0, dt, max_steps, 0, np.empty((0, 1, 8)), bad, lo, hi, True, True, vector, work, rows,
                      clock, *args)


@numba.njit(parallel=True, **_JIT)
def advance_parallel(state, t0, dt, n_steps, record_every, records, bad, *args):
    """n_steps RK4 steps of every trial of ``state`` (n, 3, 8), blocks in parallel threads."""
    _advance_parallel(False, state, t0, dt, n_steps, record_every, records, bad, *args)


@numba.njit(**_JIT)
def advance_serial(state, t0, dt, n_steps, record_every, records, bad, *args):
    """:func:`advance_parallel` in the calling thread."""
    _advance_serial(False, state, t0, dt, n_steps, record_every, records, bad, *args)


@numba.njit(**_JIT)
def steps_until_window(state, t0, dt, max_steps, lo, hi, bad, *args):
    """Steps of trial 0 (state (1, 3, 8), not changed) until F(x1) first lies in [lo, hi].

    F(x1) = x1 if dx1/dt >= 0 else 2 - x1 (Appendix C, eq. Function_neuron1) is checked
    before each step, from the given state on; returns max_steps if it never enters, and
    stops early (bad[0, 0] >= 0) if the state blows up.
    """
    return _steps_until_window(False, state, t0, dt, max_steps, lo, hi, bad, *args)


@numba.njit(parallel=True, **_JIT)
def advance_parallel_vector(state, t0, dt, n_steps, record_every, records, bad, *args):
    """:func:`advance_parallel` of the vector kernel (the logistic through :func:`exp_vector`)."""
    _advance_parallel(True, state, t0, dt, n_steps, record_every, records, bad, *args)


@numba.njit(**_JIT)
def advance_serial_vector(state, t0, dt, n_steps, record_every, records, bad, *args):
    """:func:`advance_serial` of the vector kernel."""
    _advance_serial(True, state, t0, dt, n_steps, record_every, records, bad, *args)


@numba.njit(**_JIT)
def steps_until_window_vector(state, t0, dt, max_steps, lo, hi, bad, *args):
    """:func:`steps_until_window` of the vector kernel."""
    return _steps_until_window(True, state, t0, dt, max_steps, lo, hi, bad, *args)


KERNELS = ("exact", "vector")
"""The kernels: "exact" (libm's exp, the default), "vector" (:func:`exp_vector`)."""


def check_kernel(kernel: str) -> str:
    """``kernel`` if it names one of :data:`KERNELS`, else a one-line ValueError."""
    if kernel not in KERNELS:
        raise ValueError(f"kernel = {kernel!r}: allowed are {', '.join(KERNELS)}")
    return kernel


def entries(kernel: str = "exact") -> tuple:
    """(advance_parallel, advance_serial, steps_until_window) of ``kernel`` (:data:`KERNELS`)."""
    if check_kernel(kernel) == "vector":
        return advance_parallel_vector, advance_serial_vector, steps_until_window_vector
    return advance_parallel, advance_serial, steps_until_window


def block_layout(n_trials: int) -> tuple[int, int]:
    """(blocks, trials per block) of a batch: at most _BLOCK a block, as even as lanes allow."""
    n_blocks = -(-n_trials // _BLOCK)
    width = -(-n_trials // n_blocks)
    if width > _LANES:
        width = -(-width // _LANES) * _LANES
    return n_blocks, width


def senders_of(weights: np.ndarray) -> np.ndarray:
    """For each receiver i, the senders j with a non-zero weight in any trial (-1 pads). Shape (8, m)."""
    used = np.any(weights != 0.0, axis=0)  # (8 senders, 8 receivers)
    width = max(1, int(used.sum(axis=0).max()))
    table = np.full((8, width), -1, dtype=np.int64)
    for i in range(8):
        senders = np.flatnonzero(used[:, i])
        table[i, : senders.size] = senders
    return table


def sine_rows(sine_gain: np.ndarray, sine_rad_per_s: np.ndarray) -> np.ndarray:
    """For each neuron, the neuron whose sin(k_2 (t - origin)) it uses: the first with the same
    k_2 in every trial (a layer shares one); -1 where k_1 = 0 in every trial. Shape (8,)."""
    rows = np.full(8, -1, dtype=np.int64)
    for i in range(8):
        if not np.any(sine_gain[:, i] != 0.0):
            continue
        same = [r for r in range(i) if rows[r] == r and np.array_equal(sine_rad_per_s[:, r], sine_rad_per_s[:, i])]
        rows[i] = same[0] if same else i
    return rows


def kernel_args(params) -> tuple:
    """The parameters in the order the kernels take them, cut into blocks with the trials last:
    per neuron (blocks, 7, 8, B) (rows RATE..MASK), per trial (blocks, 6, B) (rows ORIGIN..CURVE),
    the weights (blocks, 8, m, B) of the senders ``links`` (8, m), the sine rows, b, p, q. The
    last block is padded with the last trial."""
    n = params.n_trials
    n_blocks, width = block_layout(n)
    pad = np.minimum(np.arange(n_blocks * width), n - 1)

    def blocked(*columns) -> np.ndarray:  # each (n, ...) -> (blocks, len(columns), ..., B)
        v = np.stack([np.asarray(c, float) for c in columns], axis=1)[pad]
        v = v.reshape((n_blocks, width) + v.shape[1:])
        return np.ascontiguousarray(np.moveaxis(v, 1, -1))

    links = senders_of(params.weights)
    # W[j, i] of receiver i's m-th sender j = links[i, m], as (n, receiver, m); 0 where padded
    weights = np.where(links >= 0, params.weights[:, np.maximum(links, 0), np.arange(8)[:, None]], 0.0)
    st = params.stein
    return (
        blocked(params.rate_per_s, params.drive, params.sine_gain, params.sine_rad_per_s,
                params.pulse_peak_drive, params.pulse_end_drive, params.pulse_mask),
        blocked(params.clock_origin_s, params.pulse_start_s, params.pulse_duration_s,
                params.pulse_rise_fraction, params.pulse_fall_fraction, params.pulse_curve),
        blocked(weights)[:, 0], links, sine_rows(params.sine_gain, params.sine_rad_per_s),
        float(st.adaptation), float(st.y_rate_per_s), float(st.z_rate_per_s),
    )
