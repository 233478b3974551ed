"""Streaming integration of one network, for live use (the robot simulation and the dashboard).

:class:`Stepper` keeps a state and a clock and advances them by a span of
simulated time at a time. It is a thin holder around :func:`cpg.model.integrate.integrate`;
the physics of the network stays in :mod:`cpg.model.network`.
"""

from __future__ import annotations

import numpy as np

from ..paper.constants import DEFAULT_DT_S, initial_state
from . import _kernel
from .integrate import check_dt, integrate, integrate_steps, steps_in
from .network import NetworkParams, batch_state, gait_params


class Stepper:
    """One trial of the network advanced span by span.

    ``params`` may be replaced at any time (:meth:`set_params`); with
    ``restart_clock`` the MLR sinusoid's clock restarts at the current time, as
    the authors' implementation does when new gait parameters take effect.
    """

    def __init__(
        self,
        params: NetworkParams | str = "walk",
        dt_s: float = DEFAULT_DT_S,
        state: np.ndarray | None = None,
        t0_s: float = 0.0,
    ):
        self.dt_s = check_dt(dt_s)
        self._t0_s = float(t0_s)
        self._step_index = 0
        self.set_params(gait_params(params) if isinstance(params, str) else params)
        self.state = batch_state(initial_state() if state is None else state, 1)

    @property
    def step_index(self) -> int:
        """Number of RK4 steps taken since t0_s."""
        return self._step_index

    @property
    def t_s(self) -> float:
        """Simulated time now, s: t0_s plus the whole steps taken (no summed rounding)."""
        return self._t0_s + self._step_index * self.dt_s

    def set_params(self, params: NetworkParams, restart_clock: bool = False) -> None:
        if params.n_trials != 1:
            raise ValueError(f"Stepper runs one trial; params have {params.n_trials}")
        if restart_clock:
            params = params.with_(clock_origin_s=np.array([self.t_s]))
        self.params = params
        self._kernel_args = _kernel.kernel_args(params)

    def advance(
        self, span_s: float, record_every: int = 1, grid_origin_step: int | None = None,
        record_f_x1: bool = False,
    ) -> tuple[np.ndarray, np.ndarray]:
        """Advance by span_s (rounded to whole steps). Returns (t (m,), x (m, 8)) of the recorded
        steps: every record_every-th step from now, or, with ``grid_origin_step``, the steps j
        with (j - grid_origin_step) % record_every == 0 (:func:`cpg.model.integrate.integrate_steps`).
        With ``record_f_x1``, x has a ninth column: F(x1) at each recorded step."""
        n_steps = steps_in(span_s, self.dt_s)
        start_index = self._step_index
        if grid_origin_step is None:
            self.state, rec = integrate(
                self.state, self.params, self.t_s, self.dt_s, n_steps, record_every, parallel=False,
                kernel_args=self._kernel_args, record_f_x1=record_f_x1,
            )
            steps = start_index + record_every * np.arange(1, rec.shape[0] + 1)
        else:
            self.state, steps, rec = integrate_steps(
                self.state, self.params, self.dt_s, start_index, n_steps, record_every, grid_origin_step,
                self._t0_s, parallel=False, kernel_args=self._kernel_args, record_f_x1=record_f_x1,
            )
        self._step_index += n_steps
        return self._t0_s + steps * self.dt_s, rec[:, 0, :]

    def steps_until_window(self, window: tuple[float, float], max_steps: int) -> int:
        """Whole steps from now until F(x1) first lies in the closed window (checked before each
        step, now included), at most max_steps. Compiled; the state does not change.

        F(x1) here comes from the compiled vector field, which may differ from
        :func:`cpg.transitions.plans.f_of_state` in the last bits: callers that need the exact
        criterion check it again where this stops.
        """
        lo, hi = window
        bad = np.full((1, 2), -1, dtype=np.int64)
        return int(
            _kernel.steps_until_window(
                self.state, self.t_s, self.dt_s, int(max_steps), float(lo), float(hi), bad, *self._kernel_args
            )
        )

    @property
    def x(self) -> np.ndarray:
        """Membrane potentials x_1..x_8 now (0-based array of 8)."""
        return self.state[0, 0, :].copy()
