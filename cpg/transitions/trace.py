"""One gait transition with its whole trace from t = 0 (:func:`run_transition`, ``python -m cpg transition``).

The source gait runs from Table "initial state"; the transition executes the schedule of
:mod:`cpg.transitions.plans` on the same step grid as the batched runner (:mod:`cpg.transitions.runner`, whose
source run and settings it shares) and is judged as :mod:`cpg.transitions.outcomes` judges it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..analysis.classify import GaitReading, classify_batch
from ..paper.constants import initial_state
from ..model.integrate import check_record_every, integrate_steps
from ..model.network import batch_state, gait_params
from .outcomes import NEVER_REACHED, UNFINISHED, label_at, verdict
from .plans import pulse_steps, transition_phases
from ..paper.strategies import PowerPairPulse, TransitionPlan
from .runner import (
    TransitionRun,
    check_times,
    steps_at,
    wait_limit_steps,
    resolve_plan,
    source_states,
)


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

def run_transition(
    source: str,
    target: str,
    command_time_s: float,
    plan: TransitionPlan | None = None,
    run: TransitionRun = TransitionRun(),
    duration_s: float | None = None,
    record_every: int = 1,
) -> TransitionResult:
    """One transition with its full trace, sampled every record_every steps from t = 0.

    The trace runs to ``duration_s`` (absolute; default: the switch time + late_after_s,
    or + after_s without a late check). ``outcome`` is the classifier's label over the
    last ``record_span_s`` of the trace (or all of it after the switch, if shorter);
    ``early_outcome`` / ``late_outcome`` are the labels over the ``record_span_s`` before
    after_s / late_after_s past the switch, where the trace reaches them.
    """
    dt, after_s, late_after_s = run.dt_s, run.after_s, run.late_after_s
    clock_restart, couplings, record_span_s, max_wait_cycles = (
        run.clock_restart, run.couplings, run.record_span_s, run.max_wait_cycles)
    plan = resolve_plan(source, target, plan)
    t_cmd = float(check_times([command_time_s], "command time")[0])
    record_every = check_record_every(record_every)
    cmd_step = int(steps_at(np.array([t_cmd]), dt)[0])
    max_wait_steps = wait_limit_steps(source, max_wait_cycles, dt)
    exec_steps, states, f_cmd, f_exec = source_states(plan, np.array([cmd_step]), dt, couplings, max_wait_steps)
    exec_step = int(exec_steps[0])
    reached = exec_step >= 0
    n_pulse = pulse_steps(plan.pulse, dt)
    switch_step = exec_step + n_pulse if reached else -1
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
    for a, b, p in pieces:  # one sampling grid for the whole trace: steps at multiples of record_every
        s, _, rec = integrate_steps(s, p, dt, a, b - a, record_every, parallel=False)
        xs.append(rec[:, 0, :])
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
