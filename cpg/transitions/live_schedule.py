"""The schedule of a transition executed live: commands, the Wait, the Power Pair pulse, events.

:class:`LiveSchedule` is the transition half of a :class:`cpg.transitions.live.LiveNetwork`: it runs the
schedule of :func:`cpg.transitions.plans.transition_phases` on that network's clock as time passes. A
command is held while a Wait strategy waits for F(x1) to enter its window (checked at every
RK4 step), a Power Pair pulse runs, and the target gait's parameters take effect (the MLR
clock restarting then, unless the network's ``clock_restart`` is False). The network streams
and records; between its spans it asks :meth:`LiveSchedule.steps_to_run` how far it may go
before the schedule has to look again. Pure numerics: no threads, no I/O.
"""

from __future__ import annotations

import math
from collections import deque
from typing import NamedTuple, Protocol

import numpy as np

from ..paper.constants import Couplings, check_gait
from ..model.network import NetworkParams, coupling_weights
from ..model.stream import Stepper
from .plans import (
    DEFAULT_MAX_WAIT_CYCLES,
    Phase,
    in_window,
    max_wait_s,
    plan_for,
    pulse_steps,
    transition_phases,
)
from ..paper.strategies import TransitionPlan



class ScheduledNetwork(Protocol):
    """What a :class:`LiveSchedule` reads and sets of its network (a
    :class:`cpg.transitions.live.LiveNetwork`): its clock, F(x1), the gait in effect and the
    drive's parameters, its couplings, and its stepper."""

    stepper: Stepper
    couplings: Couplings
    clock_restart: bool
    gait: str
    pulse_curve: str

    @property
    def t_s(self) -> float: ...

    @property
    def dt_s(self) -> float: ...

    @property
    def f_x1(self) -> float: ...

    def drive_params(self) -> NetworkParams: ...

    def take_gait(self, gait: str) -> None: ...

EVENT_KINDS = ("command", "execute", "pulse_end", "cancel")
MAX_EVENTS = 100


class TransitionEvent(NamedTuple):
    """Something that happened to a transition: kind in EVENT_KINDS, at t_s, with a detail line."""

    kind: str
    t_s: float
    detail: str


class LiveSchedule:
    """The transitions of one :class:`cpg.transitions.live.LiveNetwork` by the paper's strategies.

    Attributes: ``status`` ("idle", "waiting", "pulse"), ``plan`` (the transition in progress
    or the last one), ``events`` (the last 100 :class:`TransitionEvent`), ``max_wait_cycles``.

    A Wait strategy gives up (event "cancel") if F(x1) has not entered its window within
    ``max_wait_cycles`` paper periods of the source gait. A command given during a pulse
    is held until the pulse ends, then planned from the gait reached.
    """

    def __init__(self, network: ScheduledNetwork):
        self._net = network
        self.max_wait_cycles = DEFAULT_MAX_WAIT_CYCLES
        self.events: deque[TransitionEvent] = deque(maxlen=MAX_EVENTS)
        self.plan: TransitionPlan | None = None
        self.idle()

    def idle(self) -> None:
        """No transition pending (the plan and the events stay)."""
        self.status = "idle"
        self._queued: TransitionPlan | str | None = None  # command given during a pulse
        self._wait_deadline_s = math.inf
        self._not_ready_step = -1  # step at which a wait last found F(x1) outside its window
        self._pulse_end_step = -1
        self._target_phase: Phase | None = None  # the schedule's last phase, while a pulse runs
        self._executed_t_s: float | None = None
        self.switched_t_s: float | None = None
        """When the last commanded transition's target parameters took effect (None before)."""

    def reset(self) -> None:
        """Idle, no plan, no events (the network back at its initial state)."""
        self.idle()
        self.plan = None
        self.events.clear()

    def recheck(self) -> None:
        """The state or the vector field changed at this step: a wait checks F(x1) again."""
        self._not_ready_step = -1

    @property
    def window(self) -> tuple[float, float] | None:
        """The F(x1) window being waited for, or None when not waiting."""
        return self.plan.window if self.status == "waiting" and self.plan is not None else None

    def status_text(self) -> str:
        if self.status == "waiting":
            lo, hi = self.plan.window
            return f"waiting for F(x1) in [{lo:.2f}, {hi:.2f}]"
        if self.status == "pulse":
            return "Power Pair pulse"
        if self._executed_t_s is not None:
            return f"executed at t = {self._executed_t_s:.3f} s"
        return "idle"

    def _event(self, kind: str, detail: str) -> None:
        self.events.append(TransitionEvent(kind, self._net.t_s, detail))

    # -- commands -----------------------------------------------------------------------

    def command(self, target: str, plan: TransitionPlan | None = None) -> None:
        """Ask for a transition to target (None: the paper's plan for (gait, target)).

        target == gait is a no-op (and cancels a pending wait); a new command replaces a
        pending one; during a pulse it is held until the pulse ends.
        """
        net = self._net
        check_gait(target)
        if plan is not None:
            if not isinstance(plan, TransitionPlan):
                raise ValueError(f"plan {plan!r}: give a cpg.paper.strategies.TransitionPlan or None")
            if plan.target != target:
                raise ValueError(f"plan is for target {plan.target!r}, not {target!r}")
        if self.status == "pulse":
            self._queued = plan if plan is not None else target
            self._event("command", f"{target}: held until the pulse ends")
            return
        if self.status == "waiting":
            old = self.plan
            self.status = "idle"
            self._event("cancel", f"{old.source} -> {old.target} replaced by a command to {target}")
        if target == net.gait:
            return
        if plan is None:
            plan = plan_for(net.gait, target, pulse_curve=net.pulse_curve)
        elif plan.source != net.gait:
            raise ValueError(f"plan is from {plan.source!r}, but the gait in effect is {net.gait!r}")
        self.plan = plan
        self._executed_t_s = None
        self.switched_t_s = None
        self._event("command", f"{plan.source} -> {plan.target} by {plan.strategy}")
        if plan.kind.waits:
            self.status = "waiting"
            self._not_ready_step = -1
            self._wait_deadline_s = net.t_s + max_wait_s(plan.source, self.max_wait_cycles)
            self._try_execute()
        else:
            self._execute()

    def cancel(self, reason: str = "cancelled by a command") -> bool:
        """Abort a pending wait or a pulse in progress (event "cancel", with ``reason``): the
        gait in effect keeps its parameters, a pulse's stimulated f^h return to them now.
        A command held during the pulse is dropped. False (and no event) when idle."""
        if self.status == "idle":
            return False
        net = self._net
        self.status = "idle"
        self._queued = None
        net.stepper.set_params(net.drive_params())
        self._event("cancel", f"{reason}; staying in {net.gait}")
        return True

    # -- the schedule in time -------------------------------------------------------------

    def steps_to_run(self, end_step: int) -> int:
        """Steps the network may run now, up to ``end_step``, before the schedule has to look
        again; 0 when it acted at this step (executed, gave up, ended a pulse): ask again.

        While waiting, the network skips ahead (compiled) to the first step that may be inside
        the window, never past the deadline's check; the exact criterion is applied here."""
        net = self._net
        step = net.stepper.step_index
        if self.status == "waiting":
            if self._try_execute():
                return 0
            before_deadline = max(1, int((self._wait_deadline_s - net.t_s) / net.dt_s))
            limit = min(end_step - step, before_deadline)
            return max(net.stepper.steps_until_window(self.plan.window, limit), 1)
        if self.status == "pulse":
            if step >= self._pulse_end_step:
                self._finish_pulse()
                return 0
            return min(end_step, self._pulse_end_step) - step
        return end_step - step

    def at_span_end(self) -> None:
        """At the end of a span: a pulse ends exactly at its last step; a wait checks this step."""
        if self.status == "pulse" and self._net.stepper.step_index >= self._pulse_end_step:
            self._finish_pulse()
        if self.status == "waiting":
            self._try_execute()

    def _try_execute(self) -> bool:
        """While waiting: execute if F(x1) is in the window now; cancel past the deadline."""
        net = self._net
        step = net.stepper.step_index
        if self._not_ready_step == step:  # this step was checked already (end of the last advance)
            return False
        if bool(in_window(net.f_x1, self.plan.window)):
            self._execute()
            return True
        if net.t_s > self._wait_deadline_s + 0.5 * net.dt_s:
            self.status = "idle"
            self._event("cancel", f"F(x1) never entered {list(self.plan.window)}; staying in {net.gait}")
            return True
        self._not_ready_step = step
        return False

    def _execute(self) -> None:
        """Run the plan's schedule (cpg.transitions.plans.transition_phases) from now, on the network's clock:
        phases are in local time, so the pulse starts now and the clock origins are set here."""
        net, plan = self._net, self.plan
        stepper = net.stepper
        f_now = net.f_x1
        self._executed_t_s = net.t_s
        origin = stepper.params.clock_origin_s
        phases = transition_phases(plan, net.t_s, net.dt_s, net.couplings, net.clock_restart,
                                   source_params=net.drive_params())
        self._target_phase = phases[-1]
        if phases[0].kind == "pulse":
            n_pulse = pulse_steps(plan.pulse, net.dt_s)
            stepper.set_params(phases[0].params.with_(clock_origin_s=origin, pulse_start_s=np.array([net.t_s])))
            self.status = "pulse"
            self._pulse_end_step = stepper.step_index + n_pulse
            self._event("execute", f"{plan.source} -> {plan.target}: pulse at F(x1) = {f_now:.3f}")
            if n_pulse == 0:
                self._finish_pulse()
        else:
            self._event("execute", f"{plan.source} -> {plan.target}: switch at F(x1) = {f_now:.3f}")
            self._take_target()
            self.status = "idle"

    def _take_target(self) -> None:
        """The target phase of the schedule: its parameters now, with the couplings in force now
        (they may have been edited during a pulse); the clock restarts here if the phase says so."""
        net, target = self._net, self._target_phase
        self.switched_t_s = net.t_s
        net.take_gait(self.plan.target)
        params = target.params.with_(clock_origin_s=net.stepper.params.clock_origin_s,
                                     weights=coupling_weights(net.couplings)[None].copy())
        net.stepper.set_params(params, restart_clock=target.restarts_clock)

    def _finish_pulse(self) -> None:
        self._take_target()
        self.status = "idle"
        self._event("pulse_end", f"{self.plan.target} parameters in effect")
        queued, self._queued = self._queued, None
        if queued is not None:
            if isinstance(queued, TransitionPlan):
                if queued.source == self._net.gait:
                    self.command(queued.target, queued)
                else:
                    self.command(queued.target)
            else:
                self.command(queued)
