"""The four gait transition strategies: section "Gait transition strategy" (S.1-S.4), Appendix C.

Pure numerics: no I/O, no threads. Three layers:

* :func:`f_of_x1` / :func:`f_of_state` -- Appendix C, eq. (Function_neuron1).
* :func:`plan_for` -- the paper's plan of a transition, or another strategy by name.
* :func:`transition_phases` -- the schedule of one transition as parameter phases, and the
  runners :func:`run_transitions` (batched sweeps) and :func:`run_transition` (one trace).

The schedule follows the authors' released implementation by default:

* Switch (S.1): at execution every MLR parameter (a, f, k1, k2 of both layers) becomes the
  target gait's.
* Power Pair (S.2): the pulse starts at execution. During it the stimulated hip neurons'
  f^h follows the curve of Fig. "driving signals" from the source f^h up to R_P times it,
  holds, and falls to the *target* f^h; every other parameter keeps the source gait's
  value until the pulse ends, when everything switches to the target gait.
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
from dataclasses import dataclass, field, replace
from typing import Sequence

import numpy as np

from . import _kernel
from .classify import UNSTABLE, GaitReading, classify_batch
from .constants import (
    CHECK_SPAN_S,
    COMMAND_START_S,
    DEFAULT_DT_S,
    EARLY_CHECK_S,
    GAIT_SYMMETRIES,
    GAITS,
    HIP_NEURONS,
    PAPER_TRANSITIONS,
    PULSE_STRATEGIES,
    STRATEGY_NAMES,
    WAITING_STRATEGIES,
    Couplings,
    PowerPairPulse,
    TransitionPlan,
    check_gait,
    check_pulse_curve,
    initial_state,
)
from .integrate import check_dt, check_record_every, integrate
from .network import NetworkParams, batch_state, gait_params, vector_field, with_pulse

_DEFAULT_PULSE = PAPER_TRANSITIONS[("pronk", "walk")].pulse
DEFAULT_PULSE_SHAPE = (
    _DEFAULT_PULSE.gain_ratio,
    _DEFAULT_PULSE.duration_s,
    _DEFAULT_PULSE.rise_fraction,
    _DEFAULT_PULSE.fall_fraction,
)
"""[R_P, T_P, eta_R, eta_F] used when a pair has no pulse of its own: the pronk->walk pulse of
Appendix C, [2.0, 0.1, 0.1, 0.1]. (Our default, not the paper's rule.)"""

DEFAULT_MAX_WAIT_CYCLES = 2.0
"""A Wait strategy gives up after this many source cycles (paper period); the paper's delay
never exceeds one cycle."""

SETTLING = "settling"
"""Verdict of a trial that reads "unstable" at the early check and the target at the late one."""
VERDICTS = ("success", SETTLING, "failure")
"""How a trial is counted: the target at both checks (or at the only one), settling, or anything else."""

NEVER_REACHED = "window never reached"
"""Outcome of a Wait trial whose window F(x1) did not enter in time."""
UNFINISHED = "not in effect before the end"
"""Outcome of a single run whose trace ends before the target parameters take effect."""


# ---------------------------------------------------------------------------
# F(x1): Appendix C, eq. (Function_neuron1)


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


def verdict(early: str | None, late: str | None, target: str) -> str:
    """"success", "settling" or "failure" of one trial from its early and late labels.

    Success: the target at the early check and, if there is a late check, at the late
    one too. Settling: "unstable" early (the classifier's 5 % stability rule, unchanged)
    and the target late. Everything else fails.
    """
    if late is None:
        return "success" if early == target else "failure"
    if late != target:
        return "failure"
    if early == target:
        return "success"
    return SETTLING if early == UNSTABLE else "failure"


def verdict_counts(verdicts: Sequence[str]) -> dict[str, int]:
    """How many trials have each of :data:`VERDICTS` (all three keys, zeros kept)."""
    return {v: sum(1 for x in verdicts if x == v) for v in VERDICTS}


def label_at(
    t_s: np.ndarray, x: np.ndarray, switch_s: float, check_s: float, span_s: float = CHECK_SPAN_S
) -> str | None:
    """The classifier's label of a trace at ``check_s`` after the target took effect.

    ``t_s`` (m,) and ``x`` (m, 8) are a trace on any clock; the label reads the samples in
    the ``span_s`` before switch_s + check_s (none before switch_s). None when the trace
    does not reach that time or holds fewer than 4 samples there.
    """
    t = np.asarray(t_s, float)
    stop = switch_s + check_s
    if t.size == 0 or stop > t[-1] + 1e-9:
        return None
    sel = (t >= max(switch_s, stop - span_s) - 1e-9) & (t <= stop + 1e-9)
    if sel.sum() < 4:
        return None
    return classify_batch(t[sel] - switch_s, np.asarray(x, float)[sel][:, None, :])[0].label


# ---------------------------------------------------------------------------
# Plans


def in_phase_neurons(target: str) -> tuple[int, ...]:
    """Hip neurons in phase with neuron 1 in the target gait (Table "subgroup"), 1-based.

    Section "Gait transition strategy": stimulate neurons in the same phase in the target
    gait. Walk has none in phase with neuron 1; then the diagonal pair of the pronk->walk
    plan (1, 3) is used.
    """
    shifts = GAIT_SYMMETRIES[check_gait(target)].shifts
    neurons = (1,) + tuple(n for n, phi in zip(HIP_NEURONS[1:], shifts) if phi % 1.0 == 0.0)
    return neurons if len(neurons) > 1 else _DEFAULT_PULSE.neurons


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
    pair's paper window if it has one; otherwise a window must be given. ``pulse_curve``
    (one of :data:`cpg.constants.PULSE_CURVES`) sets the shape of the pulse's edges when
    the plan has a pulse, and is ignored when it has none.
    """
    if pulse_curve is not None:
        check_pulse_curve(pulse_curve)
    check_gait(source, "source gait")
    check_gait(target, "target gait")
    if source == target:
        raise ValueError(f"transition {source} -> {target}: source and target must differ")
    paper = PAPER_TRANSITIONS[(source, target)]
    if strategy is None:
        strategy = paper.strategy
    if strategy not in STRATEGY_NAMES:
        raise ValueError(f"strategy {strategy!r}: allowed are {', '.join(STRATEGY_NAMES)}")
    if strategy in PULSE_STRATEGIES:
        if pulse is None:
            pulse = paper.pulse if paper.pulse is not None else DEFAULT_PULSE_SHAPE
        pulse = _as_pulse(pulse, target)
        if pulse_curve is not None:
            pulse = replace(pulse, curve=pulse_curve)
    elif pulse is not None:
        raise ValueError(f"pulse given but strategy {strategy!r} has none: allowed with {', '.join(PULSE_STRATEGIES)}")
    if strategy in WAITING_STRATEGIES:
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
        raise ValueError(f"window given but strategy {strategy!r} does not wait: allowed with {', '.join(WAITING_STRATEGIES)}")
    return TransitionPlan(source, target, strategy, pulse, window)


def in_window(f_value, window: tuple[float, float] | None):
    """True where F(x1) lies in the closed window (always True without a window)."""
    if window is None:
        return np.ones_like(np.asarray(f_value, float), dtype=bool)
    lo, hi = window
    f = np.asarray(f_value, float)
    return (f >= lo) & (f <= hi)


# ---------------------------------------------------------------------------
# The schedule of a transition


@dataclass
class Phase:
    """One stretch of constant parameters in local time tau = t - t_exec: [start_s, end_s)."""

    start_s: float
    end_s: float | None  # None: open-ended (the target gait)
    params: NetworkParams
    kind: str  # "pulse" or "target"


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
) -> list[Phase]:
    """The parameter phases of a transition executed at execution_time_s (one value per trial).

    Phases are in local time tau = t - t_exec so that many trials executed at different
    times share one integration. The source sinusoid continues through a pulse (its clock
    origin becomes source_origin - t_exec locally); the target's restarts when it takes
    effect (origin = switch time) unless clock_restart is False (then it keeps the
    absolute clock of the source run).
    """
    t_exec = np.atleast_1d(np.asarray(execution_time_s, float))
    n = t_exec.size
    absolute_origin = np.asarray(source_clock_origin_s, float) - t_exec
    phases: list[Phase] = []
    switch_s = 0.0
    if plan.strategy in PULSE_STRATEGIES:
        pulse = plan.pulse
        switch_s = pulse_steps(pulse, dt_s) * dt_s
        src = gait_params(plan.source, n, couplings, clock_origin_s=absolute_origin)
        src = with_pulse(src, pulse, 0.0, switch_s, gait_params(plan.target, n, couplings).drive)
        phases.append(Phase(0.0, switch_s, src, "pulse"))
    origin = np.full(n, switch_s) if clock_restart else absolute_origin
    phases.append(Phase(switch_s, None, gait_params(plan.target, n, couplings, clock_origin_s=origin), "target"))
    return phases


# ---------------------------------------------------------------------------
# Results


@dataclass
class TransitionBatch:
    """Outcomes of one transition commanded at many times (arrays over trials)."""

    plan: TransitionPlan
    dt_s: float
    after_s: float
    late_after_s: float | None
    clock_restart: bool
    command_time_s: np.ndarray
    execution_time_s: np.ndarray  # NaN where the window was never reached
    f_at_command: np.ndarray
    f_at_execution: np.ndarray  # NaN where the window was never reached
    outcome: list[str]  # classifier label after_s after the target takes effect
    late_outcome: list[str] | None  # the same at late_after_s
    readings: list = field(default_factory=list)  # GaitReading of the early check (None if not run)
    late_readings: list | None = None

    @property
    def pulse(self) -> PowerPairPulse | None:
        return self.plan.pulse

    @property
    def success(self) -> np.ndarray:
        """Early outcome equals the target gait."""
        return np.array([o == self.plan.target for o in self.outcome], dtype=bool)

    @property
    def late_success(self) -> np.ndarray | None:
        if self.late_outcome is None:
            return None
        return np.array([o == self.plan.target for o in self.late_outcome], dtype=bool)

    @property
    def verdicts(self) -> list[str]:
        """:func:`verdict` of each trial from its early and late outcome."""
        late = self.late_outcome or [None] * len(self.outcome)
        return [verdict(e, l, self.plan.target) for e, l in zip(self.outcome, late)]

    @property
    def n_trials(self) -> int:
        return self.command_time_s.size

    def counts(self, late: bool = False) -> dict[str, int]:
        labels = self.late_outcome if late else self.outcome
        out: dict[str, int] = {}
        for label in labels or []:
            out[label] = out.get(label, 0) + 1
        return dict(sorted(out.items(), key=lambda kv: -kv[1]))


@dataclass
class TransitionResult:
    """One transition with its full trace (t from 0, the initial state, to the end)."""

    plan: TransitionPlan
    dt_s: float
    clock_restart: bool
    command_time_s: float
    execution_time_s: float  # NaN if the window was never reached
    switch_time_s: float  # when the target parameters took effect (NaN if never)
    f_at_command: float
    f_at_execution: float
    outcome: str
    """The classifier's label over the last record_span_s of the trace."""
    reading: GaitReading | None
    t_s: np.ndarray  # (m,)
    x: np.ndarray  # (m, 8)
    early_outcome: str | None = None
    """Label after_s after the target took effect (None if the trace ends before)."""
    late_outcome: str | None = None
    """Label late_after_s after it (None if not asked or the trace ends before)."""

    @property
    def verdict(self) -> str:
        """:func:`verdict` of the early and late outcomes ("failure" if there is no early one)."""
        return verdict(self.early_outcome, self.late_outcome, self.plan.target)

    @property
    def pulse(self) -> PowerPairPulse | None:
        return self.plan.pulse

    @property
    def success(self) -> bool:
        return self.outcome == self.plan.target

    @property
    def strategy(self) -> str:
        return self.plan.strategy


# ---------------------------------------------------------------------------
# Runners


def _check_times(values, what: str) -> np.ndarray:
    arr = np.atleast_1d(np.asarray(values, dtype=float))
    if arr.ndim != 1 or arr.size == 0:
        raise ValueError(f"{what}: give a non-empty list of times in s")
    bad = ~np.isfinite(arr) | (arr < 0)
    if bad.any():
        raise ValueError(f"{what} = {arr[bad][0]!r} s: allowed are finite times >= 0")
    return arr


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


def _resolve_plan(source: str, target: str, plan: TransitionPlan | None) -> TransitionPlan:
    if plan is None:
        return plan_for(source, target)
    if (plan.source, plan.target) != (source, target):
        raise ValueError(f"plan is for {plan.source} -> {plan.target}, not {source} -> {target}")
    return plan


def _command_steps(command_times_s: np.ndarray, dt_s: float) -> np.ndarray:
    """The first step at or after each command time (a time on the grid is its own step)."""
    return np.ceil(command_times_s / dt_s - 1e-9).astype(np.int64)


def max_wait_s(source: str, max_wait_cycles: float) -> float:
    """How long a Wait strategy holds a command from source: max_wait_cycles paper periods."""
    if not (math.isfinite(max_wait_cycles) and max_wait_cycles >= 0):
        raise ValueError(f"max_wait_cycles = {max_wait_cycles!r}: must be a finite number >= 0")
    return max_wait_cycles * GAITS[check_gait(source, "source gait")].paper_period_s


def _max_wait_steps(source: str, max_wait_cycles: float, dt_s: float) -> int:
    return int(round(max_wait_s(source, max_wait_cycles) / dt_s))


def _source_states(
    plan: TransitionPlan,
    command_steps: np.ndarray,
    dt_s: float,
    couplings: Couplings,
    max_wait_steps: int,
):
    """Run the source gait once from Table "initial state"; return per trial the execution step,
    the state there, F at command and F at execution (-1 / NaN where never reached)."""
    params = gait_params(plan.source, 1, couplings)
    args = _kernel.kernel_args(params)
    waits = plan.strategy in WAITING_STRATEGIES
    if waits:
        # every step of every command's wait [c, c + max_wait], overlapping waits merged
        starts = np.unique(command_steps)
        pieces, lo, hi = [], int(starts[0]), int(starts[0]) + max_wait_steps
        for c in starts[1:]:
            if c <= hi + 1:
                hi = int(c) + max_wait_steps
            else:
                pieces.append(np.arange(lo, hi + 1))
                lo, hi = int(c), int(c) + max_wait_steps
        pieces.append(np.arange(lo, hi + 1))
        needed = np.concatenate(pieces)
    else:
        needed = np.unique(command_steps)
    # One trajectory, full state at every needed step.
    states = np.empty((needed.size, 3, 8))
    s = batch_state(initial_state(), 1)
    step = 0
    for k, target_step in enumerate(needed):
        if target_step > step:
            s, _ = integrate(s, params, step * dt_s, dt_s, int(target_step - step), 0, parallel=False, kernel_args=args)
            step = int(target_step)
        states[k] = s[0]
    # F at each stored state, exactly: one vector-field call, time carried by per-row clock origins.
    rows = params.take(np.zeros(needed.size, dtype=int)).with_(clock_origin_s=-needed * dt_s)
    f_all = f_of_state(states, rows, 0.0)
    cmd_rows = np.searchsorted(needed, command_steps)  # needed holds every command step
    f_cmd = f_all[cmd_rows]
    if not waits:
        return command_steps.copy(), states[cmd_rows], f_cmd, f_cmd.copy()
    ok = in_window(f_all, plan.window)
    # next_ok[i] = first row >= i inside the window (or -1)
    rows = np.where(ok, np.arange(needed.size), needed.size)
    next_ok = np.minimum.accumulate(rows[::-1])[::-1]
    next_ok = np.where(next_ok >= needed.size, -1, next_ok)
    exec_rows = next_ok[cmd_rows]
    too_late = (exec_rows < 0) | (needed[np.maximum(exec_rows, 0)] - command_steps > max_wait_steps)
    exec_rows = np.where(too_late, -1, exec_rows)
    exec_steps = np.where(too_late, -1, needed[np.maximum(exec_rows, 0)])
    f_exec = np.where(too_late, np.nan, f_all[np.maximum(exec_rows, 0)])
    return exec_steps, states[np.maximum(exec_rows, 0)], f_cmd, f_exec


def run_transitions(
    source: str,
    target: str,
    command_times_s: Sequence[float] | np.ndarray | int,
    plan: TransitionPlan | None = None,
    dt_s: float = DEFAULT_DT_S,
    settle_s: float = COMMAND_START_S,
    after_s: float = EARLY_CHECK_S,
    late_after_s: float | None = None,
    clock_restart: bool = True,
    record_every: int = 10,
    couplings: Couplings = Couplings(),
    record_span_s: float = CHECK_SPAN_S,
    max_wait_cycles: float = DEFAULT_MAX_WAIT_CYCLES,
) -> TransitionBatch:
    """One transition commanded at many times, all trials integrated together.

    ``command_times_s`` are absolute times on the source run's clock (t = 0 at Table
    "initial state"); an int n instead asks for :func:`command_grid` (n times over
    :func:`command_span_s` after ``settle_s``). The source gait is simulated once; each trial starts
    from its state at the execution step (for Wait strategies the first step at or after
    the command with F(x1) in the window, at most ``max_wait_cycles`` paper periods later,
    else outcome :data:`NEVER_REACHED`). Outcomes are the classifier's labels over the last
    ``record_span_s`` before ``after_s`` (and ``late_after_s``) after the target parameters
    take effect, from x recorded every ``record_every`` steps.
    """
    dt = check_dt(dt_s)
    plan = _resolve_plan(source, target, plan)
    if isinstance(command_times_s, (int, np.integer)) and not isinstance(command_times_s, bool):
        command_times_s = command_grid(int(command_times_s), settle_s, command_span_s(source))
    cmd_t = _check_times(command_times_s, "command time")
    for name, value in (("after_s", after_s), ("record_span_s", record_span_s)):
        if not (math.isfinite(value) and value > 0):
            raise ValueError(f"{name} = {value!r} s: must be a finite number > 0")
    if late_after_s is not None and not (math.isfinite(late_after_s) and late_after_s > after_s):
        raise ValueError(f"late_after_s = {late_after_s!r} s: must be finite and > after_s = {after_s}")
    record_every = check_record_every(record_every)
    command_steps = _command_steps(cmd_t, dt)
    max_wait_steps = _max_wait_steps(source, max_wait_cycles, dt)
    exec_steps, states, f_cmd, f_exec = _source_states(plan, command_steps, dt, couplings, max_wait_steps)
    n = cmd_t.size
    reached = exec_steps >= 0
    exec_t = np.where(reached, exec_steps * dt, np.nan)
    outcome = [NEVER_REACHED] * n
    late = [NEVER_REACHED] * n if late_after_s is not None else None
    readings: list = [None] * n
    late_readings: list | None = [None] * n if late_after_s is not None else None
    idx = np.flatnonzero(reached)
    if idx.size:
        phases = transition_phases(plan, exec_t[idx], dt, couplings, clock_restart)
        s = states[idx].copy()
        step = 0
        for phase in phases[:-1]:
            n_steps = int(round((phase.end_s - phase.start_s) / dt))
            s, _ = integrate(s, phase.params, step * dt, dt, n_steps, 0)
            step += n_steps
        target = phases[-1].params
        args = _kernel.kernel_args(target)
        switch_step = step
        checks = [(after_s, outcome, readings)]
        if late_after_s is not None:
            checks.append((late_after_s, late, late_readings))
        for check_s, labels, store in checks:
            end = switch_step + int(round(check_s / dt))
            rec_steps = (min(int(round(record_span_s / dt)), end - switch_step) // record_every) * record_every
            start_rec = end - rec_steps
            if start_rec > step:
                s, _ = integrate(s, target, step * dt, dt, start_rec - step, 0, kernel_args=args)
                step = start_rec
            s, rec = integrate(s, target, step * dt, dt, end - step, record_every, kernel_args=args)
            t_rec = (step + record_every * np.arange(1, rec.shape[0] + 1)) * dt
            step = end
            found = classify_batch(t_rec - switch_step * dt, rec)
            for j, reading in zip(idx, found):
                labels[j] = reading.label
                store[j] = reading
    return TransitionBatch(
        plan=plan, dt_s=dt, after_s=float(after_s), late_after_s=late_after_s, clock_restart=clock_restart,
        command_time_s=cmd_t, execution_time_s=exec_t, f_at_command=f_cmd, f_at_execution=f_exec,
        outcome=outcome, late_outcome=late, readings=readings, late_readings=late_readings,
    )


def run_transition(
    source: str,
    target: str,
    command_time_s: float,
    plan: TransitionPlan | None = None,
    dt_s: float = DEFAULT_DT_S,
    duration_s: float | None = None,
    after_s: float = EARLY_CHECK_S,
    clock_restart: bool = True,
    record_every: int = 1,
    couplings: Couplings = Couplings(),
    record_span_s: float = CHECK_SPAN_S,
    max_wait_cycles: float = DEFAULT_MAX_WAIT_CYCLES,
    late_after_s: float | None = None,
) -> TransitionResult:
    """One transition with its full trace, sampled every record_every steps from t = 0.

    The trace runs to ``duration_s`` (absolute; default: the switch time + late_after_s,
    or + after_s without a late check). ``outcome`` is the classifier's label over the
    last ``record_span_s`` of the trace (or all of it after the switch, if shorter);
    ``early_outcome`` / ``late_outcome`` are the labels over the ``record_span_s`` before
    after_s / late_after_s past the switch, where the trace reaches them.
    """
    dt = check_dt(dt_s)
    plan = _resolve_plan(source, target, plan)
    t_cmd = float(_check_times([command_time_s], "command time")[0])
    record_every = check_record_every(record_every)
    cmd_step = int(_command_steps(np.array([t_cmd]), dt)[0])
    max_wait_steps = _max_wait_steps(source, max_wait_cycles, dt)
    exec_steps, states, f_cmd, f_exec = _source_states(plan, np.array([cmd_step]), dt, couplings, max_wait_steps)
    exec_step = int(exec_steps[0])
    reached = exec_step >= 0
    n_pulse = pulse_steps(plan.pulse, dt)
    switch_step = exec_step + n_pulse if reached else -1
    if late_after_s is not None and not (math.isfinite(late_after_s) and late_after_s > after_s):
        raise ValueError(f"late_after_s = {late_after_s!r} s: must be finite and > after_s = {after_s}")
    if duration_s is None:
        last_check_s = after_s if late_after_s is None else late_after_s
        end_step = (switch_step if reached else cmd_step + max_wait_steps) + int(round(last_check_s / dt))
    else:
        if not (math.isfinite(duration_s) and duration_s > t_cmd):
            raise ValueError(f"duration = {duration_s!r} s: must be finite and > the command time {t_cmd} s")
        end_step = int(round(duration_s / dt))
    # Pieces of constant parameters on the absolute step grid: (start_step, end_step, params).
    source_params = gait_params(source, 1, couplings)
    pieces = []
    if reached and exec_step < end_step:
        pieces.append((0, exec_step, source_params))
        phases = transition_phases(plan, exec_step * dt, dt, couplings, clock_restart)
        for phase in phases:
            # local tau -> absolute: shift the clock origin and the pulse start by t_exec
            p = phase.params.with_(
                clock_origin_s=phase.params.clock_origin_s + exec_step * dt,
                pulse_start_s=phase.params.pulse_start_s + exec_step * dt,
            )
            a = exec_step + int(round(phase.start_s / dt))
            b = end_step if phase.end_s is None else min(end_step, exec_step + int(round(phase.end_s / dt)))
            if b > a:
                pieces.append((a, b, p))
    else:
        pieces.append((0, end_step, source_params))
    s = batch_state(initial_state(), 1)
    xs = [s[0, 0, :].copy()[None]]
    for a, b, p in pieces:
        # keep the sampling grid global: samples at multiples of record_every
        head = min((-a) % record_every, b - a)
        if head:
            s, rec = integrate(s, p, a * dt, dt, head, 1, parallel=False)
            if (a + head) % record_every == 0:
                xs.append(rec[-1])
        a2 = a + head
        body = ((b - a2) // record_every) * record_every
        if body:
            s, rec = integrate(s, p, a2 * dt, dt, body, record_every, parallel=False)
            xs.append(rec[:, 0, :])
        tail = b - a2 - body
        if tail:
            s, _ = integrate(s, p, (a2 + body) * dt, dt, tail, 0, parallel=False)
    x = np.concatenate(xs, axis=0)
    t = record_every * dt * np.arange(x.shape[0])
    outcome, reading = NEVER_REACHED, None
    if reached and end_step <= switch_step:
        outcome = UNFINISHED
    if reached and end_step > switch_step:
        lo = max(switch_step * dt, end_step * dt - record_span_s) - 1e-12
        sel = t >= lo
        if sel.sum() >= 4:
            reading = classify_batch(t[sel] - switch_step * dt, x[sel][:, None, :])[0]
            outcome = reading.label

    def check(after: float | None) -> str | None:
        if after is None:
            return None
        return label_at(t, x, switch_step * dt, after, record_span_s) if reached else NEVER_REACHED

    return TransitionResult(
        plan=plan, dt_s=dt, clock_restart=clock_restart, command_time_s=t_cmd,
        execution_time_s=exec_step * dt if reached else math.nan,
        switch_time_s=switch_step * dt if reached else math.nan,
        f_at_command=float(f_cmd[0]), f_at_execution=float(f_exec[0]),
        outcome=outcome, reading=reading, t_s=t, x=x,
        early_outcome=check(after_s), late_outcome=check(late_after_s),
    )
