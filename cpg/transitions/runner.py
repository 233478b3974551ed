"""Many command times of one gait transition in one batch (:func:`run_transitions`).

:class:`TransitionRun` says how a transition is run and judged. The source gait runs once
from Table "initial state" for all command times (:func:`source_states`, shared with the
single-trace runner :mod:`cpg.transitions.trace`); every trial then executes the schedule of
:mod:`cpg.transitions.plans` from its execution step and is judged as :mod:`cpg.transitions.outcomes` judges it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

from ..analysis.classify import classify_batch
from ..paper.constants import DEFAULT_DT_S, GAITS, Couplings, GaitParams, initial_state
from ..model.integrate import check_dt, check_kernel, check_record_every, integrate, pack_params
from ..model.network import NetworkParams, batch_state, gait_params
from .outcomes import NEVER_REACHED, verdict
from .plans import (
    DEFAULT_MAX_WAIT_CYCLES,
    command_grid,
    command_span_s,
    f_of_state,
    in_window,
    max_wait_s,
    plan_for,
    transition_phases,
)
from ..paper.strategies import (
    CHECK_SPAN_S,
    COMMAND_START_S,
    EARLY_CHECK_S,
    PowerPairPulse,
    TransitionPlan,
)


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


def check_times(values, what: str) -> np.ndarray:
    """``values`` as a non-empty 1-d array of finite times >= 0 s, else a one-line ValueError naming ``what``."""
    arr = np.atleast_1d(np.asarray(values, dtype=float))
    if arr.ndim != 1 or arr.size == 0:
        raise ValueError(f"{what}: give a non-empty list of times in s")
    bad = ~np.isfinite(arr) | (arr < 0)
    if bad.any():
        raise ValueError(f"{what} = {arr[bad][0]!r} s: allowed are finite times >= 0")
    return arr


def resolve_plan(source: str, target: str, plan: TransitionPlan | None) -> TransitionPlan:
    """``plan``, checked to be source -> target; None: the paper's plan (:func:`plan_for`)."""
    if plan is None:
        return plan_for(source, target)
    if (plan.source, plan.target) != (source, target):
        raise ValueError(f"plan is for {plan.source} -> {plan.target}, not {source} -> {target}")
    return plan


def steps_at(command_times_s: np.ndarray, dt_s: float) -> np.ndarray:
    """The first step at or after each command time (a time on the grid is its own step)."""
    return np.ceil(command_times_s / dt_s - 1e-9).astype(np.int64)


def wait_limit_steps(source: str, max_wait_cycles: float, dt_s: float) -> int:
    """The longest wait of a Wait strategy from ``source`` (:func:`max_wait_s`), in steps of ``dt_s``."""
    return int(round(max_wait_s(source, max_wait_cycles) / dt_s))


@dataclass(frozen=True)
class SourceStart:
    """Where the source run begins when not at Table "initial state" at t = 0: a live network's
    ``state`` (3, 8) at step ``step`` (t = step * dt), with the ``params`` in effect there (one
    trial: its edited MLR values, couplings and clock origin; no pulse running)."""

    state: np.ndarray
    params: NetworkParams
    step: int

    def __post_init__(self) -> None:
        if np.shape(self.state) != (3, 8) or not np.all(np.isfinite(self.state)):
            raise ValueError(f"start state of shape {np.shape(self.state)}: give a finite (3, 8) state")
        if self.params.n_trials != 1:
            raise ValueError(f"start params have {self.params.n_trials} trials: give one")
        if int(self.step) != self.step or self.step < 0:
            raise ValueError(f"start step = {self.step!r}: must be an integer >= 0")

    def on_grid(self, dt_s: float, grid_dt_s: float) -> "SourceStart":
        """This start (taken at step ``step`` of ``dt_s``) for a run with the step ``grid_dt_s``:
        the same state at the grid step nearest t = step * dt_s, the MLR clock origin moved by
        the rounding (at most grid_dt_s / 2) so that the drive there is the drive at t."""
        check_dt(dt_s), check_dt(grid_dt_s)
        t_s = self.step * dt_s
        step = int(round(t_s / grid_dt_s))
        shift_s = step * grid_dt_s - t_s
        return SourceStart(self.state, self.params.with_(clock_origin_s=self.params.clock_origin_s + shift_s), step)


def source_states(
    plan: TransitionPlan,
    command_steps: np.ndarray,
    dt_s: float,
    couplings: Couplings,
    max_wait_steps: int,
    start: SourceStart | None = None,
    source_gait: GaitParams | None = None,
    kernel: str = "exact",
):
    """Run the source gait once from Table "initial state" (or from ``start``); return per
    trial the execution step, the state there, F at command and F at execution (-1 / NaN
    where never reached). ``kernel``: :func:`cpg.model.integrate.integrate`'s."""
    params = gait_params(source_gait or plan.source, 1, couplings) if start is None else start.params
    first_step = 0 if start is None else int(start.step)
    if command_steps.min() < first_step:
        raise ValueError(f"command time {command_steps.min() * dt_s:.4f} s: before the start at {first_step * dt_s:.4f} s")
    args = pack_params(params)
    waits = plan.kind.waits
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
    s = batch_state(initial_state() if start is None else start.state, 1)
    step = first_step
    for k, target_step in enumerate(needed):
        if target_step > step:
            s, _ = integrate(s, params, step * dt_s, dt_s, int(target_step - step), 0, parallel=False, kernel_args=args,
                             kernel=kernel)
            step = int(target_step)
        states[k] = s[0]
    # F at each stored state, exactly: one vector-field call, time carried by per-row clock origins.
    rows = params.take(np.zeros(needed.size, dtype=int)).with_(clock_origin_s=params.clock_origin_s[0] - needed * dt_s)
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

DECIDED_STATE_TOL = 1e-5
"""x (every neuron) at successive returns to the section x1 = mid-level, upwards, may differ by this
much on a trial taken as on a periodic orbit. Linear interpolation between RK4 steps of dt = 1e-4 s
places a return within dt^2 |x''| / 8 < 1e-6 (|x''| < 1e3 s^-2 on the gaits), so two returns of a
trial on its cycle agree to ~1e-6; one still converging, or drifting away, differs by more."""
DECIDED_RETURNS = 3
"""Returns compared (the last DECIDED_RETURNS - 1 differences all within DECIDED_STATE_TOL)."""


def on_periodic_orbit(t_s: np.ndarray, x: np.ndarray, state_tol: float = DECIDED_STATE_TOL,
                      period_tol_s: float = 1e-4) -> np.ndarray:
    """Per trial of x (m, n, 8) sampled at every step t_s (m,): whether its last DECIDED_RETURNS
    returns to the section x1 = (min + max) / 2 of x1, crossed upwards (a Poincare section of
    the eight-neuron flow), agree within ``state_tol`` in every x and their return times within
    ``period_tol_s`` (a fixed point of the return map: the trial is on a periodic orbit)."""
    out = np.zeros(x.shape[1], dtype=bool)
    for j in range(x.shape[1]):
        x1 = x[:, j, 0]
        level = 0.5 * (x1.min() + x1.max())
        k = np.flatnonzero((x1[:-1] < level) & (x1[1:] >= level))
        if k.size < DECIDED_RETURNS or x1.max() - x1.min() < 10 * state_tol:
            continue
        k = k[-DECIDED_RETURNS:]
        w = ((level - x1[k]) / (x1[k + 1] - x1[k]))[:, None]
        at = x[k, j, :] * (1.0 - w) + x[k + 1, j, :] * w
        times = t_s[k] + w[:, 0] * (t_s[k + 1] - t_s[k])
        periods = np.diff(times)
        out[j] = bool(np.max(np.abs(np.diff(at, axis=0))) < state_tol
                      and np.max(np.abs(np.diff(periods)), initial=0.0) < period_tol_s)
    return out


@dataclass(frozen=True)
class TransitionRun:
    """How a transition is run and judged, validated: the RK4 step, the early and late checks,
    the MLR clock, the couplings, the span each check reads and how long a Wait may wait."""

    dt_s: float = DEFAULT_DT_S
    after_s: float = EARLY_CHECK_S
    """The early check, after the target parameters take effect."""
    late_after_s: float | None = None
    """The late check (None: none)."""
    clock_restart: bool = True
    """The MLR sinusoid restarts when the target takes effect (False: the literal clock)."""
    couplings: Couplings = Couplings()
    record_span_s: float = CHECK_SPAN_S
    """Each check classifies the x of this span before it."""
    max_wait_cycles: float = DEFAULT_MAX_WAIT_CYCLES
    """A Wait strategy gives up after this many paper periods of the source gait."""
    source_gait: GaitParams | None = None
    """The source's MLR setting (None: its column of Table "gait parameter")."""
    target_gait: GaitParams | None = None
    """The target's MLR setting (None: its column of Table "gait parameter")."""
    kernel: str = "exact"
    """The compiled kernel (:func:`cpg.model.integrate.integrate`): "exact" (libm's exp) or
    "vector" (the polynomial exp that vectorises across trials)."""
    stop_when_decided: bool = False
    """After the early check, a trial back on a periodic orbit (:func:`on_periodic_orbit`) keeps
    its early label and reading to the late check and stops being integrated (issue 23, item 2)."""

    def __post_init__(self) -> None:
        check_dt(self.dt_s)
        check_kernel(self.kernel)
        for name in ("after_s", "record_span_s"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"{name} = {value!r} s: must be a finite number > 0")
        late = self.late_after_s
        if late is not None and not (math.isfinite(late) and late > self.after_s):
            raise ValueError(f"late_after_s = {late!r} s: must be finite and > after_s = {self.after_s}")
        if not (math.isfinite(self.max_wait_cycles) and self.max_wait_cycles >= 0):
            raise ValueError(f"max_wait_cycles = {self.max_wait_cycles!r}: must be a finite number >= 0")
        if not isinstance(self.couplings, Couplings):
            raise ValueError(f"couplings {self.couplings!r}: give a cpg.paper.constants.Couplings")
        for name in ("source_gait", "target_gait"):
            if getattr(self, name) is not None and not isinstance(getattr(self, name), GaitParams):
                raise ValueError(f"{name} {getattr(self, name)!r}: give a cpg.paper.constants.GaitParams or None")


def _stop_decided(s, step, switch_step, target, args, idx, run, plan, record_every, outcome, readings, late,
                  late_readings):
    """After the early check: up to three target periods more at every step, then the trials on a
    periodic orbit (:func:`on_periodic_orbit`) get their early label and reading as the late ones
    and drop out; returns the state, step, target, packed args and trial indices of the rest."""
    dt = run.dt_s
    late_rec = (switch_step + int(round(run.late_after_s / dt))
                - (min(int(round(run.record_span_s / dt)), int(round(run.late_after_s / dt))) // record_every)
                * record_every)
    period_s = GAITS[plan.target].paper_period_s if run.target_gait is None else run.target_gait.paper_period_s
    n_extra = min(int(round((DECIDED_RETURNS + 0.5) * period_s / dt)), late_rec - step)
    if n_extra <= 0:
        return s, step, target, args, idx
    s, rec = integrate(s, target, step * dt, dt, n_extra, 1, kernel_args=args, kernel=run.kernel)
    decided = on_periodic_orbit((step + np.arange(1, n_extra + 1)) * dt, rec)
    step += n_extra
    for j in np.flatnonzero(decided):
        late[idx[j]] = outcome[idx[j]]
        late_readings[idx[j]] = readings[idx[j]]
    keep = np.flatnonzero(~decided)
    if keep.size == idx.size or keep.size == 0:  # none decided, or all (nothing left to run)
        return s[keep], step, target, args, idx[keep]
    target = target.take(keep)
    return s[keep], step, target, pack_params(target), idx[keep]


def run_transitions(
    source: str,
    target: str,
    command_times_s: Sequence[float] | np.ndarray | int,
    plan: TransitionPlan | None = None,
    run: TransitionRun = TransitionRun(),
    settle_s: float = COMMAND_START_S,
    record_every: int = 10,
    start: SourceStart | None = None,
) -> TransitionBatch:
    """One transition commanded at many times, all trials integrated together.

    ``command_times_s`` are absolute times on the source run's clock (t = 0 at Table
    "initial state"); an int n instead asks for :func:`command_grid` (n times over
    :func:`command_span_s` after ``settle_s``). The source gait is simulated once; each trial starts
    from its state at the execution step (for Wait strategies the first step at or after
    the command with F(x1) in the window, at most ``max_wait_cycles`` paper periods later,
    else outcome :data:`NEVER_REACHED`). Outcomes are the classifier's labels over the last
    ``record_span_s`` before ``after_s`` (and ``late_after_s``) after the target parameters
    take effect, from x recorded every ``record_every`` steps (``run``: :class:`TransitionRun`).
    With ``start`` (:class:`SourceStart`) the source runs on from a live network's state and
    parameters instead, and command times are on its clock.
    """
    dt, after_s, late_after_s = run.dt_s, run.after_s, run.late_after_s
    clock_restart, couplings, record_span_s, max_wait_cycles = (
        run.clock_restart, run.couplings, run.record_span_s, run.max_wait_cycles)
    plan = resolve_plan(source, target, plan)
    if isinstance(command_times_s, (int, np.integer)) and not isinstance(command_times_s, bool):
        command_times_s = command_grid(int(command_times_s), settle_s, command_span_s(source))
    cmd_t = check_times(command_times_s, "command time")
    record_every = check_record_every(record_every)
    command_steps = steps_at(cmd_t, dt)
    max_wait_steps = wait_limit_steps(source, max_wait_cycles, dt)
    exec_steps, states, f_cmd, f_exec = source_states(plan, command_steps, dt, couplings, max_wait_steps, start,
                                                       run.source_gait, run.kernel)
    n = cmd_t.size
    reached = exec_steps >= 0
    exec_t = np.where(reached, exec_steps * dt, np.nan)
    outcome = [NEVER_REACHED] * n
    late = [NEVER_REACHED] * n if late_after_s is not None else None
    readings: list = [None] * n
    late_readings: list | None = [None] * n if late_after_s is not None else None
    idx = np.flatnonzero(reached)
    if idx.size:
        if start is None:
            phases = transition_phases(plan, exec_t[idx], dt, couplings, clock_restart,
                                       source_gait=run.source_gait, target_gait=run.target_gait)
        else:  # the pulse starts from the live f^h and the source's clock carries on through it
            phases = transition_phases(plan, exec_t[idx], dt, couplings, clock_restart,
                                       source_clock_origin_s=start.params.clock_origin_s[0],
                                       source_params=start.params.take(np.zeros(idx.size, dtype=int)),
                                       target_gait=run.target_gait)
        s = states[idx].copy()
        step = 0
        for phase in phases[:-1]:
            n_steps = int(round((phase.end_s - phase.start_s) / dt))
            s, _ = integrate(s, phase.params, step * dt, dt, n_steps, 0, kernel=run.kernel)
            step += n_steps
        target = phases[-1].params
        args = pack_params(target)
        switch_step = step
        checks = [(after_s, outcome, readings)]
        if late_after_s is not None:
            checks.append((late_after_s, late, late_readings))
        for check_s, labels, store in checks:
            if run.stop_when_decided and store is late_readings:
                s, step, target, args, idx = _stop_decided(s, step, switch_step, target, args, idx, run, plan,
                                                           record_every, outcome, readings, late, late_readings)
                if not idx.size:
                    break
            end = switch_step + int(round(check_s / dt))
            rec_steps = (min(int(round(record_span_s / dt)), end - switch_step) // record_every) * record_every
            start_rec = end - rec_steps
            if start_rec > step:
                s, _ = integrate(s, target, step * dt, dt, start_rec - step, 0, kernel_args=args, kernel=run.kernel)
                step = start_rec
            s, rec = integrate(s, target, step * dt, dt, end - step, record_every, kernel_args=args,
                               kernel=run.kernel)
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
