"""A streaming network with gait transitions, for the robot simulation and the dashboard.

:class:`LiveNetwork` owns a :class:`cpg.model.stream.Stepper`, streams it span by span (recording
on a grid of whole steps) and executes the schedule of :func:`cpg.transitions.plans.transition_phases`
as time passes through its :class:`cpg.transitions.live_schedule.LiveSchedule` (commands, the Wait, the
Power Pair pulse, events). Pure numerics: no threads, no I/O; the caller drives it by
:meth:`LiveNetwork.advance`.
"""

from __future__ import annotations

import numpy as np

from ..paper.constants import (
    DEFAULT_DT_S,
    GAITS,
    Couplings,
    LayerDrive,
    check_gait,
)
from ..paper.strategies import DEFAULT_PULSE_CURVE, TransitionPlan, check_pulse_curve
from ..model.network import coupling_weights, gait_params, kick_hip, layer_params
from ..model.integrate import check_record_every, record_width, steps_in
from ..model.stream import Stepper
from .plans import f_of_state
from .live_schedule import EVENT_KINDS, MAX_EVENTS, LiveSchedule, TransitionEvent  # noqa: F401 (their home is live_schedule)


class LiveNetwork:
    """One network advanced span by span, with gait transitions by the paper's strategies.

    Attributes: ``stepper`` (state and clock), ``gait`` (the preset whose parameters are
    in effect; ``hip``/``knee`` may have been edited since by :meth:`set_layers`),
    ``hip``, ``knee``, ``couplings`` (current settings), ``schedule`` (the transitions,
    :class:`cpg.transitions.live_schedule.LiveSchedule`), and from it ``status`` ("idle", "waiting",
    "pulse"), ``plan`` (the transition in progress or the last one), ``events`` (the last
    100 :class:`TransitionEvent`).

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
            raise ValueError(f"couplings {couplings!r}: give a cpg.paper.constants.Couplings")
        self.clock_restart = bool(clock_restart)
        self.stepper = Stepper(gait_params(gait, 1, couplings), dt_s)
        self.couplings = couplings
        self.take_gait(gait)
        self.schedule = LiveSchedule(self)

    # -- state ------------------------------------------------------------------------

    def take_gait(self, gait: str) -> None:
        """The preset gait whose layers are in effect from now (its parameters set by the caller)."""
        self.gait = gait
        self.hip: LayerDrive = GAITS[gait].hip
        self.knee: LayerDrive = GAITS[gait].knee

    def drive_params(self):
        """The parameters of the drive in effect (``hip``, ``knee``, ``couplings``; no pulse) on this clock."""
        return layer_params(self.hip, self.knee, 1, self.couplings, clock_origin_s=self.stepper.params.clock_origin_s)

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
    def pulse_curve(self) -> str:
        """Edges of the Power Pair pulses of the plans this network makes itself (commands
        without a plan), one of :data:`cpg.paper.strategies.PULSE_CURVES`; a plan given to
        :meth:`command` keeps its own."""
        return self._pulse_curve

    @pulse_curve.setter
    def pulse_curve(self, name: str) -> None:
        self._pulse_curve = check_pulse_curve(name)

    # -- the transitions (cpg.transitions.live_schedule) ---------------------------------------------

    @property
    def status(self) -> str:
        """"idle", "waiting" (for F(x1) to enter a window) or "pulse"."""
        return self.schedule.status

    @property
    def plan(self) -> TransitionPlan | None:
        return self.schedule.plan

    @property
    def events(self):
        """The last MAX_EVENTS :class:`TransitionEvent` (a deque)."""
        return self.schedule.events

    @property
    def window(self) -> tuple[float, float] | None:
        """The F(x1) window being waited for, or None when not waiting."""
        return self.schedule.window

    @property
    def switch_time_s(self) -> float | None:
        """When the last commanded transition's target parameters took effect (None before)."""
        return self.schedule.switched_t_s

    @property
    def max_wait_cycles(self) -> float:
        return self.schedule.max_wait_cycles

    @max_wait_cycles.setter
    def max_wait_cycles(self, cycles: float) -> None:
        self.schedule.max_wait_cycles = cycles

    def status_text(self) -> str:
        return self.schedule.status_text()

    def command(self, target: str, plan: TransitionPlan | None = None) -> None:
        """Ask for a transition to target (None: the paper's plan for (gait, target)); see
        :meth:`cpg.transitions.live_schedule.LiveSchedule.command`."""
        self.schedule.command(target, plan)

    def cancel(self, reason: str = "cancelled by a command") -> bool:
        """Abort a pending wait or a pulse in progress (event "cancel"); False when idle."""
        return self.schedule.cancel(reason)

    # -- settings ------------------------------------------------------------------------

    def set_layers(self, hip: LayerDrive | None = None, knee: LayerDrive | None = None) -> None:
        """New MLR settings of one or both layers, in effect now (the clock does not restart).

        A pending wait or a pulse in progress is cancelled (event "cancel").
        """
        for name, value in (("hip", hip), ("knee", knee)):
            if value is not None and not isinstance(value, LayerDrive):
                raise ValueError(f"{name} {value!r}: give a cpg.paper.constants.LayerDrive")
        self.cancel("MLR parameters edited")
        self.hip = hip if hip is not None else self.hip
        self.knee = knee if knee is not None else self.knee
        self.stepper.set_params(self.drive_params())

    def kick_hip(self, dx) -> None:
        """Add dx (scalar or (4,)) to x of the hip neurons 1-4 now (cpg.model.network.kick_hip); a
        waiting transition checks F(x1) again at this step."""
        self.stepper.state = kick_hip(self.stepper.state, dx)
        self.schedule.recheck()

    def set_couplings(self, couplings: Couplings) -> None:
        """New coupling strengths alpha..delta, in effect now (a pulse keeps running)."""
        if not isinstance(couplings, Couplings):
            raise ValueError(f"couplings {couplings!r}: give a cpg.paper.constants.Couplings")
        self.couplings = couplings
        self.schedule.recheck()  # F(x1) changes with the couplings: check this step again
        self.stepper.set_params(self.stepper.params.with_(weights=coupling_weights(couplings)[None].copy()))

    def restart(self, gait: str | None = None, settled_s: float = 0.0) -> None:
        """The paper's run of gait (default: the current one) from Table "initial state", as it
        stands ``settled_s`` after its start, continued from now (the time runs on): that state,
        the layers of Table "gait parameter" with the couplings in force, the MLR clock's origin
        ``settled_s`` before now. A pending wait or a pulse is cancelled. (Parameters alone leave
        the network in the rhythm it runs: it holds more than one, e.g. a bound-like one with
        walk's parameters.)"""
        gait = self.gait if gait is None else check_gait(gait)
        if not (np.isfinite(settled_s) and settled_s >= 0.0):
            raise ValueError(f"settled_s = {settled_s!r}: allowed is a finite time >= 0 s")
        self.cancel("network restarted")
        start = Stepper(gait_params(gait, 1, self.couplings), self.dt_s)
        start.advance(settled_s)
        self.take_gait(gait)
        origin = self.t_s - start.t_s
        self.stepper.set_params(gait_params(gait, 1, self.couplings, clock_origin_s=origin))
        self.stepper.state = start.state.copy()
        self.schedule.recheck()

    def reset(self, gait: str | None = None) -> None:
        """Table "initial state" at t = 0 with the parameters of gait (default: the current one)."""
        gait = self.gait if gait is None else check_gait(gait)
        self.stepper = Stepper(gait_params(gait, 1, self.couplings), self.dt_s)
        self.take_gait(gait)
        self.schedule.reset()

    # -- time -------------------------------------------------------------------------

    def advance(self, span_s: float, record_every: int = 1, record_f_x1: bool = False) -> tuple[np.ndarray, np.ndarray]:
        """Advance by span_s (whole steps). Returns (t (m,), x (m, 8)) every record_every steps;
        with ``record_f_x1``, x has a ninth column, F(x1) at each sample (dx1/dt exact).

        While waiting, F(x1) is checked before every step and the transition executes at
        the first step inside the window; a pulse ends exactly at its last step.
        """
        every = check_record_every(record_every)
        start = self.stepper.step_index
        end = start + steps_in(span_s, self.dt_s)
        ts: list[np.ndarray] = []
        xs: list[np.ndarray] = []
        while self.stepper.step_index < end:
            n_steps = self.schedule.steps_to_run(end)
            if n_steps:
                self._run(n_steps, start, every, ts, xs, record_f_x1)
        self.schedule.at_span_end()
        if not ts:
            return np.empty(0), np.empty((0, record_width(record_f_x1)))
        return np.concatenate(ts), np.concatenate(xs, axis=0)

    def _run(self, n_steps: int, origin: int, every: int, ts: list, xs: list, record_f_x1: bool) -> None:
        """n_steps steps, keeping samples on the grid (step - origin) % every == 0."""
        t, x = self.stepper.advance(n_steps * self.dt_s, every, grid_origin_step=origin, record_f_x1=record_f_x1)
        if t.size:
            ts.append(t)
            xs.append(x)
