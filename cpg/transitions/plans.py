"""Plans and schedules of the four transition strategies: section "Gait transition strategy"
(S.1-S.4) and Appendix C. Pure numerics: no I/O, no threads.

* :func:`f_of_x1` / :func:`f_of_state` -- Appendix C, eq. (Function_neuron1).
* :func:`plan_for` -- the paper's plan of a transition, or another strategy by name.
* :func:`transition_phases` -- the schedule of one transition as parameter phases, executed by
  the runners (:mod:`cpg.transitions.runner`, :mod:`cpg.transitions.trace`) and by :class:`cpg.transitions.live.LiveNetwork`.
* :func:`command_grid` -- the command times of every sweep.

The schedule follows the authors' released implementation by default:

* Switch (S.1): at execution every MLR parameter (a, f, k1, k2 of both layers) becomes the
  target gait's.
* Power Pair (S.2): the pulse starts at execution. During it the stimulated hip neurons'
  f^h follows the curve of Fig. "driving signals" (:mod:`cpg.model.pulse`) from the source f^h up
  to R_P times it, holds, and falls to the *target* f^h; every other parameter keeps the
  source's value until the pulse ends, when everything switches to the target gait.
* Wait & Switch / Wait & Power Pair (S.3, S.4): the command is held until F(x1) lies in
  the window [lo, hi] (inclusive), then executed as Switch / Power Pair.
* The MLR sinusoid sin(k2 (t - origin)) restarts (origin = now) when the target parameters
  take effect: at execution for Switch, at the end of the pulse for Power Pair. With
  ``clock_restart=False`` t stays absolute (the literal reading of eq. (driving signals)).

Times: a source run starts at t = 0 from Table "initial state"; command and execution
times are on that clock. Neuron numbers are 1-based at interfaces.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Sequence

import numpy as np

from ..paper.constants import (
    DEFAULT_DT_S,
    GAIT_SYMMETRIES,
    GAITS,
    HIP_NEURONS,
    Couplings,
    GaitParams,
    check_gait,
)
from ..paper.strategies import (
    COMMAND_START_S,
    PAPER_TRANSITIONS,
    STRATEGIES,
    PowerPairPulse,
    TransitionPlan,
    check_pulse_curve,
    check_strategy,
    paper_plan,
)
from ..model.network import NetworkParams, batch_state, gait_params, vector_field, with_pulse

DEFAULT_PULSE = PAPER_TRANSITIONS[("pronk", "walk")].pulse
"""The pulse used when a pair has none of its own: Appendix C's pronk->walk (our default)."""
DEFAULT_PULSE_SHAPE = (
    DEFAULT_PULSE.gain_ratio,
    DEFAULT_PULSE.duration_s,
    DEFAULT_PULSE.rise_fraction,
    DEFAULT_PULSE.fall_fraction,
)
"""[R_P, T_P, eta_R, eta_F] used when a pair has no pulse of its own: the pronk->walk pulse of
Appendix C, [2.0, 0.1, 0.1, 0.1]. (Our default, not the paper's rule.)"""
DEFAULT_MAX_WAIT_CYCLES = 2.0
"""A Wait strategy gives up after this many source cycles (paper period); the paper's delay
never exceeds one cycle."""


def f_of_x1(x1, dx1_dt):
    """F(x1) = x1 if dx1/dt >= 0 else 2 - x1 (Appendix C, eq. Function_neuron1). Vectorised."""
    x1 = np.asarray(x1, float)
    result = np.where(np.asarray(dx1_dt, float) >= 0.0, x1, 2.0 - x1)
    return float(result) if result.ndim == 0 else result


def f_of_state(state: np.ndarray, params: NetworkParams, t_s: float = 0.0) -> np.ndarray:
    """F(x1) of a batch of states (n, 3, 8) at time t_s; dx1/dt from the exact vector field. Shape (n,)."""
    s = batch_state(state, params.n_trials)
    dx1 = vector_field(s, params, t_s)[:, 0, 0]
    return np.asarray(f_of_x1(s[:, 0, 0], dx1), float).reshape(-1)


def in_phase_neurons(target: str) -> tuple[int, ...]:
    """Hip neurons in phase with neuron 1 in the target gait (Table "subgroup"), 1-based.

    Section "Gait transition strategy": stimulate neurons in the same phase in the target
    gait. Walk has none in phase with neuron 1; then the diagonal pair of the pronk->walk
    plan (1, 3) is used.
    """
    shifts = GAIT_SYMMETRIES[check_gait(target)].shifts
    neurons = (1,) + tuple(n for n, phi in zip(HIP_NEURONS[1:], shifts) if phi % 1.0 == 0.0)
    return neurons if len(neurons) > 1 else DEFAULT_PULSE.neurons


def _as_pulse(pulse, target: str) -> PowerPairPulse:
    if isinstance(pulse, PowerPairPulse):
        return pulse
    try:
        values = list(pulse)
    except TypeError:
        raise ValueError(f"pulse {pulse!r}: give [R_P, T_P, eta_R, eta_F] or a PowerPairPulse") from None
    if len(values) == 4:
        return PowerPairPulse(*map(float, values), neurons=in_phase_neurons(target))
    if len(values) == 5:
        return PowerPairPulse(*map(float, values[:4]), neurons=tuple(int(n) for n in values[4]))
    raise ValueError(f"pulse {pulse!r}: give [R_P, T_P, eta_R, eta_F] (optionally + neurons)")


def plan_for(
    source: str,
    target: str,
    strategy: str | None = None,
    pulse: PowerPairPulse | Sequence | None = None,
    window: tuple[float, float] | None = None,
    pulse_curve: str | None = None,
) -> TransitionPlan:
    """The plan of a transition: the paper's (S.1-S.4, Appendix C) unless told otherwise.

    ``strategy`` names another strategy. Power Pair strategies without ``pulse`` use the
    pair's paper pulse if it has one, else :data:`DEFAULT_PULSE_SHAPE` on
    :func:`in_phase_neurons` of the target. Wait strategies without ``window`` use the
    pair's paper window if it has one; otherwise a window must be given. A pair without a
    paper plan takes :func:`cpg.paper.strategies.paper_plan`'s default (S.1 Switch). ``pulse_curve``
    (one of :data:`cpg.paper.strategies.PULSE_CURVES`) sets the shape of the pulse's edges when
    the plan has a pulse, and is ignored when it has none.
    """
    if pulse_curve is not None:
        check_pulse_curve(pulse_curve)
    check_gait(source, "source gait")
    check_gait(target, "target gait")
    if source == target:
        raise ValueError(f"transition {source} -> {target}: source and target must differ")
    paper = paper_plan(source, target)
    if strategy is None:
        strategy = paper.strategy
    kind = check_strategy(strategy)
    if kind.pulses:
        if pulse is None:
            pulse = paper.pulse if paper.pulse is not None else DEFAULT_PULSE_SHAPE
        pulse = _as_pulse(pulse, target)
        if pulse_curve is not None:
            pulse = replace(pulse, curve=pulse_curve)
    elif pulse is not None:
        raise ValueError(f"pulse given but strategy {strategy!r} has none: allowed with {', '.join(n for n, s in STRATEGIES.items() if s.pulses)}")
    if kind.waits:
        if window is None:
            window = paper.window
        if window is None:
            raise ValueError(
                f"strategy {strategy!r} for {source} -> {target} needs a window [lo, hi] of F(x1) "
                "(the paper gives none for this pair); allowed 0 <= lo <= hi <= 2"
            )
        try:
            lo, hi = (float(v) for v in window)
        except (TypeError, ValueError):
            raise ValueError(f"window {window!r}: give two numbers lo, hi with 0 <= lo <= hi <= 2") from None
        window = (lo, hi)
    elif window is not None:
        raise ValueError(f"window given but strategy {strategy!r} does not wait: allowed with {', '.join(n for n, s in STRATEGIES.items() if s.waits)}")
    return TransitionPlan(source, target, strategy, pulse, window)


def in_window(f_value, window: tuple[float, float] | None):
    """True where F(x1) lies in the closed window (always True without a window)."""
    if window is None:
        return np.ones_like(np.asarray(f_value, float), dtype=bool)
    lo, hi = window
    f = np.asarray(f_value, float)
    return (f >= lo) & (f <= hi)


@dataclass
class Phase:
    """One stretch of constant parameters in local time tau = t - t_exec: [start_s, end_s)."""

    start_s: float
    end_s: float | None  # None: open-ended (the target gait)
    params: NetworkParams
    kind: str  # "pulse" or "target"
    restarts_clock: bool = False
    """The MLR sinusoid's clock restarts when this phase begins (the target, with clock_restart)."""


def pulse_steps(pulse: PowerPairPulse | None, dt_s: float) -> int:
    """Number of RK4 steps of a pulse (T_P rounded to whole steps); 0 without a pulse."""
    return 0 if pulse is None else int(round(pulse.duration_s / dt_s))


def transition_phases(
    plan: TransitionPlan,
    execution_time_s: float | np.ndarray,
    dt_s: float = DEFAULT_DT_S,
    couplings: Couplings = Couplings(),
    clock_restart: bool = True,
    source_clock_origin_s: float | np.ndarray = 0.0,
    source_params: NetworkParams | None = None,
    source_gait: GaitParams | None = None,
    target_gait: GaitParams | None = None,
) -> list[Phase]:
    """The parameter phases of a transition executed at execution_time_s (one value per trial).

    Phases are in local time tau = t - t_exec so that many trials executed at different
    times share one integration. The source sinusoid continues through a pulse (its clock
    origin becomes source_origin - t_exec locally); the target's restarts when it takes
    effect (origin = switch time) unless clock_restart is False (then it keeps the
    absolute clock of the source run). ``source_params`` are the parameters in effect
    before the execution (default: the source gait's of Table "gait parameter"; a live
    network passes its own, edited ones). ``source_gait`` and ``target_gait`` replace the two
    gaits' MLR settings of Table "gait parameter" (None: the table's). This is the one schedule: the batched runners
    and :class:`cpg.transitions.live.LiveNetwork` both execute it.
    """
    t_exec = np.atleast_1d(np.asarray(execution_time_s, float))
    n = t_exec.size
    absolute_origin = np.asarray(source_clock_origin_s, float) - t_exec
    phases: list[Phase] = []
    switch_s = 0.0
    if plan.kind.pulses:
        pulse = plan.pulse
        switch_s = pulse_steps(pulse, dt_s) * dt_s
        if source_params is None:
            src = gait_params(source_gait or plan.source, n, couplings, clock_origin_s=absolute_origin)
        else:
            if source_params.n_trials != n:
                raise ValueError(f"source_params have {source_params.n_trials} trials, execution times {n}")
            src = source_params.with_(clock_origin_s=absolute_origin)
        src = with_pulse(src, pulse, 0.0, switch_s, gait_params(target_gait or plan.target, n, couplings).drive)
        phases.append(Phase(0.0, switch_s, src, "pulse"))
    origin = np.full(n, switch_s) if clock_restart else absolute_origin
    target = gait_params(target_gait or plan.target, n, couplings, clock_origin_s=origin)
    phases.append(Phase(switch_s, None, target, "target", restarts_clock=bool(clock_restart)))
    return phases


def max_wait_s(source: str, max_wait_cycles: float) -> float:
    """How long a Wait strategy holds a command from source: max_wait_cycles paper periods."""
    if not (math.isfinite(max_wait_cycles) and max_wait_cycles >= 0):
        raise ValueError(f"max_wait_cycles = {max_wait_cycles!r}: must be a finite number >= 0")
    return max_wait_cycles * GAITS[check_gait(source, "source gait")].paper_period_s


def command_span_s(source: str, cycles: float = 4.0) -> float:
    """Span of command times covering at least ``cycles`` cycles of the source gait (>= 1 s)."""
    return max(1.0, cycles * GAITS[check_gait(source, "source gait")].paper_period_s)


def command_grid(n_times: int, settle_s: float = COMMAND_START_S, span_s: float = 1.0) -> np.ndarray:
    """``n_times`` command times evenly over [settle_s, settle_s + span_s): the one grid of every
    sweep (the success table, outcome maps, Table 6: 500 commands over 10-11 s)."""
    if int(n_times) != n_times or int(n_times) < 1:
        raise ValueError(f"number of command times = {n_times}: must be an integer >= 1")
    if not (math.isfinite(settle_s) and settle_s >= 0):
        raise ValueError(f"settle time = {settle_s!r} s: must be a finite number >= 0")
    if not (math.isfinite(span_s) and span_s > 0):
        raise ValueError(f"span = {span_s!r} s: must be a finite number > 0")
    return settle_s + span_s * np.arange(int(n_times)) / int(n_times)
