"""A streaming network with gait transitions, for the robot simulation and the dashboard.

:class:`LiveNetwork` owns a :class:`cpg.stream.Stepper` and executes the schedule of
:func:`cpg.plans.transition_phases` as time passes: a command is held while a Wait strategy waits for
F(x1) to enter its window (checked at every RK4 step), a Power Pair pulse runs, and the
target gait's parameters take effect (the MLR clock restarting then, unless
``clock_restart=False``). Pure numerics: no threads, no I/O; the caller drives it by
:meth:`LiveNetwork.advance`.
"""

from __future__ import annotations

import math
from collections import deque
from typing import NamedTuple

import numpy as np

from .constants import (
    DEFAULT_DT_S,
    GAITS,
    Couplings,
    LayerDrive,
    check_gait,
)
from .strategies import (
    WAITING_STRATEGIES,
    DEFAULT_PULSE_CURVE,
    TransitionPlan,
    check_pulse_curve,
)
from .network import coupling_weights, gait_params, kick_hip, layer_params
from .integrate import check_record_every, record_width, steps_in
from .stream import Stepper
from .plans import (
    DEFAULT_MAX_WAIT_CYCLES,
    Phase,
    f_of_state,
    in_window,
    max_wait_s,
    plan_for,
    pulse_steps,
    transition_phases,
)

EVENT_KINDS = ("command", "execute", "pulse_end", "cancel")
MAX_EVENTS = 100


class TransitionEvent(NamedTuple):
    """Something that happened to a transition: kind in EVENT_KINDS, at t_s, with a detail line."""

    kind: str
    t_s: float
    detail: str


class LiveNetwork:
    """One network advanced span by span, with gait transitions by the paper's strategies.

    Attributes: ``stepper`` (state and clock), ``gait`` (the preset whose parameters are
    in effect; ``hip``/``knee`` may have been edited since by :meth:`set_layers`),
    ``hip``, ``knee``, ``couplings`` (current settings), ``status`` ("idle", "waiting",
    "pulse"), ``plan`` (the transition in progress or the last one), ``events``
    (the last 100 :class:`TransitionEvent`).

    A Wait strategy gives up (event "cancel") if F(x1) has not entered its window within
    ``max_wait_cycles`` paper periods of the source gait. A command given during a pulse
    is held until the pulse ends, then planned from the gait reached.
    """

    def __init__(
        self,
        gait: str = "walk",
        dt_s: float = DEFAULT_DT_S,
        couplings: Couplings = Couplings(),
        clock_restart: bool = True,
        pulse_curve: str = DEFAULT_PULSE_CURVE,
    ):
        check_gait(gait)
        self.pulse_curve = pulse_curve
        if not isinstance(couplings, Couplings):
            raise ValueError(f"couplings {couplings!r}: give a cpg.constants.Couplings")
        self.clock_restart = bool(clock_restart)
        self.max_wait_cycles = DEFAULT_MAX_WAIT_CYCLES
        self.stepper = Stepper(gait_params(gait, 1, couplings), dt_s)
        self.couplings = couplings
        self.events: deque[TransitionEvent] = deque(maxlen=MAX_EVENTS)
        self._set_gait_fields(gait)
        self._idle()
        self.plan: TransitionPlan | None = None

    # -- state ------------------------------------------------------------------------

    def _set_gait_fields(self, gait: str) -> None:
        self.gait = gait
        self.hip: LayerDrive = GAITS[gait].hip
        self.knee: LayerDrive = GAITS[gait].knee

    def _idle(self) -> None:
        self.status = "idle"
        self._queued: TransitionPlan | None = None  # command given during a pulse
        self._wait_deadline_s = math.inf
        self._not_ready_step = -1  # step at which a wait last found F(x1) outside its window
        self._pulse_end_step = -1
        self._target_phase: Phase | None = None  # the schedule's last phase, while a pulse runs
        self._executed_t_s: float | None = None
        self._switched_t_s: float | None = None

    def _params(self, hip: LayerDrive, knee: LayerDrive):
        return layer_params(hip, knee, 1, self.couplings, clock_origin_s=self.stepper.params.clock_origin_s)

    @property
    def dt_s(self) -> float:
        return self.stepper.dt_s

    @property
    def t_s(self) -> float:
        return self.stepper.t_s

    @property
    def x(self) -> np.ndarray:
        return self.stepper.x

    @property
    def f_x1(self) -> float:
        """F(x1) now (Appendix C, eq. Function_neuron1), dx1/dt from the exact vector field."""
        return float(f_of_state(self.stepper.state, self.stepper.params, self.stepper.t_s)[0])

    @property
    def window(self) -> tuple[float, float] | None:
        """The F(x1) window being waited for, or None when not waiting."""
        return self.plan.window if self.status == "waiting" and self.plan is not None else None

    @property
    def pulse_curve(self) -> str:
        """Edges of the Power Pair pulses of the plans this network makes itself (commands
        without a plan), one of :data:`cpg.strategies.PULSE_CURVES`; a plan given to
        :meth:`command` keeps its own."""
        return self._pulse_curve

    @pulse_curve.setter
    def pulse_curve(self, name: str) -> None:
        self._pulse_curve = check_pulse_curve(name)

    @property
    def switch_time_s(self) -> float | None:
        """When the last commanded transition's target parameters took effect (None before)."""
        return self._switched_t_s

    @property
    def _step(self) -> int:
        return self.stepper.step_index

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
        self.events.append(TransitionEvent(kind, self.t_s, detail))

    # -- commands -----------------------------------------------------------------------

    def command(self, target: str, plan: TransitionPlan | None = None) -> None:
        """Ask for a transition to target (None: the paper's plan for (gait, target)).

        target == gait is a no-op (and cancels a pending wait); a new command replaces a
        pending one; during a pulse it is held until the pulse ends.
        """
        check_gait(target)
        if plan is not None:
            if not isinstance(plan, TransitionPlan):
                raise ValueError(f"plan {plan!r}: give a cpg.strategies.TransitionPlan or None")
            if plan.target != target:
                raise ValueError(f"plan is for target {plan.target!r}, not {target!r}")
        if self.status == "pulse":
            self._queued = plan if plan is not None else target  # type: ignore[assignment]
            self._event("command", f"{target}: held until the pulse ends")
            return
        if self.status == "waiting":
            old = self.plan
            self.status = "idle"
            self._event("cancel", f"{old.source} -> {old.target} replaced by a command to {target}")
        if target == self.gait:
            return
        if plan is None:
            plan = plan_for(self.gait, target, pulse_curve=self.pulse_curve)
        elif plan.source != self.gait:
            raise ValueError(f"plan is from {plan.source!r}, but the gait in effect is {self.gait!r}")
        self.plan = plan
        self._executed_t_s = None
        self._switched_t_s = None
        self._event("command", f"{plan.source} -> {plan.target} by {plan.strategy}")
        if plan.strategy in WAITING_STRATEGIES:
            self.status = "waiting"
            self._not_ready_step = -1
            self._wait_deadline_s = self.t_s + max_wait_s(plan.source, self.max_wait_cycles)
            self._try_execute()
        else:
            self._execute()

    def _try_execute(self) -> bool:
        """While waiting: execute if F(x1) is in the window now; cancel past the deadline."""
        if self._not_ready_step == self._step:  # this step was checked already (end of the last advance)
            return False
        if bool(in_window(self.f_x1, self.plan.window)):
            self._execute()
            return True
        if self.t_s > self._wait_deadline_s + 0.5 * self.dt_s:
            self.status = "idle"
            self._event("cancel", f"F(x1) never entered {list(self.plan.window)}; staying in {self.gait}")
            return True
        self._not_ready_step = self._step
        return False

    def _execute(self) -> None:
        """Run the plan's schedule (cpg.plans.transition_phases) from now, on this network's clock:
        phases are in local time, so the pulse starts now and the clock origins are set here."""
        plan = self.plan
        f_now = self.f_x1
        self._executed_t_s = self.t_s
        origin = self.stepper.params.clock_origin_s
        phases = transition_phases(plan, self.t_s, self.dt_s, self.couplings, self.clock_restart,
                                   source_params=self._params(self.hip, self.knee))
        self._target_phase = phases[-1]
        if phases[0].kind == "pulse":
            n_pulse = pulse_steps(plan.pulse, self.dt_s)
            self.stepper.set_params(phases[0].params.with_(clock_origin_s=origin, pulse_start_s=np.array([self.t_s])))
            self.status = "pulse"
            self._pulse_end_step = self._step + n_pulse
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
        target = self._target_phase
        self._switched_t_s = self.t_s
        self._set_gait_fields(self.plan.target)
        params = target.params.with_(clock_origin_s=self.stepper.params.clock_origin_s,
                                     weights=coupling_weights(self.couplings)[None].copy())
        self.stepper.set_params(params, restart_clock=target.restarts_clock)

    def _finish_pulse(self) -> None:
        self._take_target()
        self.status = "idle"
        self._event("pulse_end", f"{self.plan.target} parameters in effect")
        queued, self._queued = self._queued, None
        if queued is not None:
            if isinstance(queued, TransitionPlan):
                if queued.source == self.gait:
                    self.command(queued.target, queued)
                else:
                    self.command(queued.target)
            else:
                self.command(queued)

    def set_layers(self, hip: LayerDrive | None = None, knee: LayerDrive | None = None) -> None:
        """New MLR settings of one or both layers, in effect now (the clock does not restart).

        A pending wait or a pulse in progress is cancelled (event "cancel").
        """
        for name, value in (("hip", hip), ("knee", knee)):
            if value is not None and not isinstance(value, LayerDrive):
                raise ValueError(f"{name} {value!r}: give a cpg.constants.LayerDrive")
        self.cancel("MLR parameters edited")
        self.hip = hip if hip is not None else self.hip
        self.knee = knee if knee is not None else self.knee
        self.stepper.set_params(self._params(self.hip, self.knee))

    def cancel(self, reason: str = "cancelled by a command") -> bool:
        """Abort a pending wait or a pulse in progress (event "cancel", with ``reason``): the
        gait in effect keeps its parameters, a pulse's stimulated f^h return to them now.
        A command held during the pulse is dropped. False (and no event) when idle."""
        if self.status == "idle":
            return False
        self.status = "idle"
        self._queued = None
        self.stepper.set_params(self._params(self.hip, self.knee))
        self._event("cancel", f"{reason}; staying in {self.gait}")
        return True

    def kick_hip(self, dx) -> None:
        """Add dx (scalar or (4,)) to x of the hip neurons 1-4 now (cpg.network.kick_hip); a
        waiting transition checks F(x1) again at this step."""
        self.stepper.state = kick_hip(self.stepper.state, dx)
        self._not_ready_step = -1

    def set_couplings(self, couplings: Couplings) -> None:
        """New coupling strengths alpha..delta, in effect now (a pulse keeps running)."""
        if not isinstance(couplings, Couplings):
            raise ValueError(f"couplings {couplings!r}: give a cpg.constants.Couplings")
        self.couplings = couplings
        self._not_ready_step = -1  # F(x1) changes with the couplings: check this step again
        self.stepper.set_params(self.stepper.params.with_(weights=coupling_weights(couplings)[None].copy()))

    def reset(self, gait: str | None = None) -> None:
        """Table "initial state" at t = 0 with the parameters of gait (default: the current one)."""
        gait = self.gait if gait is None else check_gait(gait)
        self.stepper = Stepper(gait_params(gait, 1, self.couplings), self.dt_s)
        self._set_gait_fields(gait)
        self._idle()
        self.plan = None
        self.events.clear()

    # -- time -------------------------------------------------------------------------

    def advance(self, span_s: float, record_every: int = 1, record_f_x1: bool = False) -> tuple[np.ndarray, np.ndarray]:
        """Advance by span_s (whole steps). Returns (t (m,), x (m, 8)) every record_every steps;
        with ``record_f_x1``, x has a ninth column, F(x1) at each sample (dx1/dt exact).

        While waiting, F(x1) is checked before every step and the transition executes at
        the first step inside the window; a pulse ends exactly at its last step.
        """
        every = check_record_every(record_every)
        start = self._step
        end = start + steps_in(span_s, self.dt_s)
        ts: list[np.ndarray] = []
        xs: list[np.ndarray] = []
        while self._step < end:
            if self.status == "waiting":
                if self._try_execute():
                    continue
                # Skip ahead (compiled) to the first step that may be inside the window, never
                # past the deadline's check; _try_execute then applies the exact criterion.
                before_deadline = max(1, int((self._wait_deadline_s - self.t_s) / self.dt_s))
                limit = min(end - self._step, before_deadline)
                n = self.stepper.steps_until_window(self.plan.window, limit)
                self._run(max(n, 1), start, every, ts, xs, record_f_x1)
            elif self.status == "pulse":
                if self._step >= self._pulse_end_step:
                    self._finish_pulse()
                    continue
                self._run(min(end, self._pulse_end_step) - self._step, start, every, ts, xs, record_f_x1)
            else:
                self._run(end - self._step, start, every, ts, xs, record_f_x1)
        if self.status == "pulse" and self._step >= self._pulse_end_step:
            self._finish_pulse()
        if self.status == "waiting":
            self._try_execute()
        if not ts:
            return np.empty(0), np.empty((0, record_width(record_f_x1)))
        return np.concatenate(ts), np.concatenate(xs, axis=0)

    def _run(self, n_steps: int, origin: int, every: int, ts: list, xs: list, record_f_x1: bool) -> None:
        """n_steps steps, keeping samples on the grid (step - origin) % every == 0."""
        t, x = self.stepper.advance(n_steps * self.dt_s, every, grid_origin_step=origin, record_f_x1=record_f_x1)
        if t.size:
            ts.append(t)
            xs.append(x)
