"""Fixed-step fourth-order Runge-Kutta for the network (section "Numerical simulations").

Two paths compute the same thing:

* :func:`rk4_step` -- pure numpy, the reference: ``step(state, params, t, dt) -> state``.
* :func:`integrate` -- many steps at once in a compiled kernel (:mod:`cpg.model._kernel`),
  parallel over trials, optionally recording x every few steps. ``kernel="exact"`` (default)
  takes libm's exp; ``kernel="vector"`` a polynomial exp that vectorises across trials
  (:func:`cpg.model._kernel.exp_vector`, within 1 ulp of np.exp).

Neither returns a non-finite state: :class:`NonFiniteStateError` names the time and neuron.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np

from . import _kernel
from ._kernel import KERNELS, check_kernel
from ..paper.constants import DEFAULT_DT_S, MAX_DT_S, initial_state
from .network import NetworkParams, batch_state, vector_field


Progress = Callable[[int, int], None]
"""progress(done, total): called after each finished piece of work of a long run (no printing here)."""


class NonFiniteStateError(FloatingPointError):
    """The network state stopped being finite."""

    def __init__(self, t_s: float, neuron: int, trial: int):
        self.t_s, self.neuron, self.trial = t_s, neuron, trial
        super().__init__(
            f"network state became non-finite at t = {t_s:.6g} s in neuron {neuron} (trial {trial})"
        )


def check_dt(dt_s: float) -> float:
    """Validate an integration step: 0 < dt <= 1e-3 s."""
    dt = float(dt_s)
    if not (math.isfinite(dt) and 0.0 < dt <= MAX_DT_S):
        raise ValueError(f"dt = {dt_s!r} s: allowed range is (0, {MAX_DT_S:g}] s")
    return dt


def check_record_every(record_every: int, minimum: int = 1) -> int:
    """Validate a recording interval in steps: an integer >= minimum."""
    try:
        ok = int(record_every) == record_every and record_every >= minimum
    except (TypeError, ValueError, OverflowError):
        ok = False
    if not ok:
        raise ValueError(f"record_every = {record_every!r}: must be an integer >= {minimum}")
    return int(record_every)


def _raise_if_nonfinite(state: np.ndarray, t_s: float) -> None:
    bad = ~np.isfinite(state)
    if bad.any():
        trial, _, neuron = np.argwhere(bad)[0]
        raise NonFiniteStateError(t_s, int(neuron) + 1, int(trial))


def rk4_step(state: np.ndarray, params: NetworkParams, t_s: float, dt_s: float) -> np.ndarray:
    """One classical RK4 step of eq. (stein model) for a batch (n, 3, 8). Pure numpy."""
    h = dt_s
    # An overflow is reported once, as NonFiniteStateError naming time, neuron and trial,
    # not also as numpy RuntimeWarnings.
    with np.errstate(over="ignore", invalid="ignore"):
        k1 = vector_field(state, params, t_s)
        k2 = vector_field(state + 0.5 * h * k1, params, t_s + 0.5 * h)
        k3 = vector_field(state + 0.5 * h * k2, params, t_s + 0.5 * h)
        k4 = vector_field(state + h * k3, params, t_s + h)
        new = state + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
    _raise_if_nonfinite(new, t_s + h)
    return new


def integrate_reference(
    state: np.ndarray, params: NetworkParams, t0_s: float, dt_s: float, n_steps: int, record_every: int = 1
) -> tuple[np.ndarray, np.ndarray]:
    """Many numpy RK4 steps. Returns (final state, x recorded every record_every steps)."""
    s = batch_state(state, params.n_trials)
    rows = []
    for k in range(n_steps):
        s = rk4_step(s, params, t0_s + k * dt_s, dt_s)
        if record_every and (k + 1) % record_every == 0:
            rows.append(s[:, 0, :].copy())
    records = np.array(rows) if rows else np.empty((0, s.shape[0], 8))
    return s, records


def pack_params(params: NetworkParams) -> tuple:
    """``params`` packed for the compiled kernel: give it as ``kernel_args`` to the
    :func:`integrate` calls that share these parameters (saves re-packing them each call)."""
    return _kernel.kernel_args(params)


def integrate(
    state: np.ndarray,
    params: NetworkParams,
    t0_s: float,
    dt_s: float,
    n_steps: int,
    record_every: int = 0,
    parallel: bool | None = None,
    kernel_args: tuple | None = None,
    record_f_x1: bool = False,
    kernel: str = "exact",
) -> tuple[np.ndarray, np.ndarray]:
    """Advance every trial by n_steps RK4 steps of dt_s from time t0_s (compiled).

    Returns ``(state, records)``: the final state (n, 3, 8) and, if record_every > 0,
    x after every record_every-th step, shape (n_steps // record_every, n, 8); with
    ``record_f_x1`` a ninth column holds F(x1) there, dx1/dt from the vector field.
    Raises :class:`NonFiniteStateError` if any trial blows up. ``kernel_args``
    (from :func:`pack_params`) saves re-packing unchanged parameters. ``kernel``: "exact" or
    "vector" (:data:`KERNELS`).
    """
    advance_parallel, advance_serial, _ = _kernel.entries(kernel)
    dt = check_dt(dt_s)
    if n_steps < 0:
        raise ValueError(f"n_steps = {n_steps}: must be >= 0")
    record_every = check_record_every(record_every, 0)
    s = batch_state(state, params.n_trials)
    n_rec = n_steps // record_every if record_every > 0 else 0
    try:
        records = np.empty((n_rec, s.shape[0], record_width(record_f_x1)))
    except (MemoryError, ValueError):
        raise ValueError(
            f"n_steps = {n_steps:.4g} with record_every = {record_every}: {n_rec:.4g} samples of "
            f"{s.shape[0]} trial(s) do not fit in memory; record less often or run fewer steps"
        ) from None
    bad = np.full((s.shape[0], 2), -1, dtype=np.int64)
    if parallel is None:
        parallel = s.shape[0] > 1
    entry = advance_parallel if parallel else advance_serial
    if kernel_args is None:
        kernel_args = _kernel.kernel_args(params)
    entry(s, float(t0_s), dt, int(n_steps), int(record_every), records, bad, *kernel_args)
    failed = np.flatnonzero(bad[:, 0] >= 0)
    if failed.size:
        trial = int(failed[np.argmin(bad[failed, 0])])
        raise NonFiniteStateError(t0_s + bad[trial, 0] * dt, int(bad[trial, 1]) + 1, trial)
    return s, records


def integrate_steps(
    state: np.ndarray,
    params: NetworkParams,
    dt_s: float,
    first_step: int,
    n_steps: int,
    record_every: int = 0,
    grid_origin_step: int = 0,
    t_origin_s: float = 0.0,
    parallel: bool | None = None,
    kernel_args: tuple | None = None,
    record_f_x1: bool = False,
    kernel: str = "exact",
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Advance from step ``first_step`` by ``n_steps``, recording on a grid that outlives the call.

    Step j is at time ``t_origin_s + j * dt_s``. With record_every > 0, x is recorded after
    every step j with (j - grid_origin_step) % record_every == 0, so runs cut into pieces
    (a parameter change, a kick, a span of a live run) sample as one run would. Returns
    ``(state, steps, records)``: the final state, the recorded step indices (m,) and x
    there, shape (m, n, 8) (with ``record_f_x1``, F(x1) as a ninth column); ``kernel`` as
    :func:`integrate`'s. This is the one place where a run is cut to keep its grid.
    """
    record_every = check_record_every(record_every, 0)
    if n_steps < 0:
        raise ValueError(f"n_steps = {n_steps}: must be >= 0")
    s = batch_state(state, params.n_trials)
    if kernel_args is None:
        kernel_args = _kernel.kernel_args(params)
    if record_every == 0:
        s, _ = integrate(s, params, t_origin_s + first_step * dt_s, dt_s, n_steps, 0, parallel, kernel_args,
                         kernel=kernel)
        return s, np.empty(0, dtype=np.int64), np.empty((0, s.shape[0], record_width(record_f_x1)))
    a, b = first_step, first_step + n_steps
    head = min((grid_origin_step - a) % record_every, n_steps)
    body = ((b - a - head) // record_every) * record_every
    steps, records = [], []
    for start, length, every in ((a, head, head), (a + head, body, record_every), (a + head + body, b - a - head - body, 0)):
        if length == 0:
            continue
        on_grid = every > 0 and (start + length - grid_origin_step) % record_every == 0
        s, rec = integrate(s, params, t_origin_s + start * dt_s, dt_s, length, every if on_grid else 0,
                           parallel, kernel_args, record_f_x1, kernel)
        if rec.shape[0]:
            steps.append(start + every * np.arange(1, rec.shape[0] + 1))
            records.append(rec)
    if not records:
        return s, np.empty(0, dtype=np.int64), np.empty((0, s.shape[0], record_width(record_f_x1)))
    return s, np.concatenate(steps), np.concatenate(records, axis=0)


def record_width(record_f_x1: bool) -> int:
    """Columns of a record: x1..x8, and F(x1) when asked for."""
    return 9 if record_f_x1 else 8


def steps_in(span_s: float, dt_s: float) -> int:
    """Number of whole steps of dt_s in span_s (rounded to the nearest step)."""
    try:
        span = float(span_s)
    except (TypeError, ValueError):
        span = math.nan
    if not math.isfinite(span) or span < 0:
        raise ValueError(f"span = {span_s!r} s: must be a finite number >= 0")
    return int(round(span / dt_s))


@dataclass
class Trajectory:
    """Samples of x from a run: times (m,) and x (m, n_trials, 8), plus the final state."""

    t_s: np.ndarray
    x: np.ndarray
    final_state: np.ndarray
    final_t_s: float


def simulate(
    params: NetworkParams,
    duration_s: float,
    dt_s: float = DEFAULT_DT_S,
    state: np.ndarray | None = None,
    t0_s: float = 0.0,
    record_every: int = 1,
) -> Trajectory:
    """Run the network for duration_s from state (default: Table "initial state").

    The first sample is the starting state at t0_s; then one every record_every steps.
    """
    dt = check_dt(dt_s)
    if not math.isfinite(duration_s) or duration_s <= 0:
        raise ValueError(f"duration = {duration_s!r} s: must be a finite number > 0")
    s0 = batch_state(initial_state() if state is None else state, params.n_trials)
    n_steps = steps_in(duration_s, dt)
    if n_steps < 1:
        raise ValueError(f"duration = {duration_s!r} s: must be at least one step, dt = {dt:g} s")
    final, rec = integrate(s0, params, t0_s, dt, n_steps, record_every)
    x = np.concatenate([s0[None, :, 0, :], rec], axis=0)
    t = t0_s + dt * record_every * np.arange(x.shape[0])
    return Trajectory(t, x, final, t0_s + n_steps * dt)
