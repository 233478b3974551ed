"""Simulation thread: the bookkeeping of every transition the network is commanded, from the page or from the
slope reflex (issue 13): its probe-log row (app.simulation.probes), the marks of the last one (F(x1)
plot, readout: app.protocol.readout.Marks, handed over whole) and its event in the recording.
Run by the simulation thread only."""

from __future__ import annotations

from cpg.transitions import LiveNetwork
from cpg.paper import CHECK_SPAN_S, EARLY_CHECK_S, LATE_CHECK_S, TransitionPlan
from cpg.transitions import label_at
from robots.sim import Go1Simulation

from .probes import ProbeLog
from ..view.publisher import Handover
from .record import RunRecording
from ..protocol.readout import Marks

ORIGIN_EVENTS = {"page": "command", "reflex": "reflex"}
"""The recording's event (app.simulation.record.EVENT_KINDS) of a command by its origin (app.simulation.probes.ORIGINS)."""


class TransitionLog:
    """Opens a probe row and the marks at each command; fills in the execution and the checks."""

    def __init__(self, probes: ProbeLog, handover: Handover, recording: RunRecording):
        self.probes = probes
        self.handover = handover
        self.recording = recording

    def commanded(self, net: LiveNetwork, plan: TransitionPlan, command_s: float, f_at_command: float,
                  origin: str = "page") -> None:
        """``net`` was commanded ``plan`` at ``command_s`` (F(x1) then ``f_at_command``) by ``origin``."""
        key = self.probes.command(net, plan, f_at_command, origin=origin, command_time_s=command_s)
        pulse = plan.pulse if plan.kind.pulses else None
        self.handover.marks = Marks(command_s=command_s, window=plan.window, target=plan.target, pulse=pulse,
                                    probe_key=key)
        self.recording.note_event(ORIGIN_EVENTS[origin], command_s)

    def chunk_done(self, sim: Go1Simulation) -> None:
        """After a chunk: the execution time of the last command, and F(x1) at it, once they are seen."""
        m = self.handover.marks
        if note_execution(m, sim.network.events):
            self.recording.note_event("execution", m.execute_s)
            self.probes.update(m.probe_key, execution_time_s=m.execute_s, f_at_execution=f_at(sim, m.execute_s))

    def batch_done(self, net: LiveNetwork, rate_hz: float) -> None:
        """After a batch of chunks is recorded: the early and late checks once the rows pass them."""
        m = self.handover.marks
        read_checks(m, net.switch_time_s, self.recording.network_rows, rate_hz)
        if m.probe_key is not None:
            self.probes.update(m.probe_key, early_outcome=m.early, late_outcome=m.late)

    def fell(self) -> None:
        self.probes.update(self.handover.marks.probe_key, fell=True)


def f_at(sim: Go1Simulation, t_s: float) -> float | None:
    """F(x1) at the physics step nearest t_s in the simulation's neuron trace (None: no trace)."""
    return sim.neuron_trace().f_at(t_s)


def note_execution(marks: Marks, events) -> bool:
    """``marks`` take the execution time from the network's events (cpg.transitions.live.TransitionEvent);
    True when it is found now."""
    if marks.command_s is None or marks.execute_s is not None:
        return False
    for event in reversed(list(events)):
        if event.t_s < marks.command_s - 1e-9:
            break
        if event.kind == "execute":  # cpg.transitions.live.EVENT_KINDS
            marks.execute_s = float(event.t_s)
            return True
    return False

def read_checks(marks: Marks, switch_time_s: float | None, network_rows, rate_hz: float) -> None:
    """``marks`` take the early and late labels (cpg.transitions.outcomes.label_at) once the recorded rows pass their
    check times; ``network_rows`` is the recording (t, x1..x8, F) on a 1/rate_hz grid."""
    if marks.command_s is None or marks.late is not None:
        return
    if marks.switch_s is None:
        if switch_time_s is None or switch_time_s < marks.command_s - 1e-9:
            return
        marks.switch_s = float(switch_time_s)
    recorded_s = network_rows.newest_t()  # the rows lag the simulation by up to one batch
    if recorded_s is None:
        return
    for name, after in (("early", EARLY_CHECK_S), ("late", LATE_CHECK_S)):
        check_s = after - 0.5 / rate_hz  # half a sample early: the rows sit on the grid
        if getattr(marks, name) is None and recorded_s >= marks.switch_s + check_s:
            # copy only the rows the check reads (a batch or a stall may have passed it)
            rows = network_rows.last(recorded_s - (marks.switch_s + check_s) + CHECK_SPAN_S + 0.01)
            label = label_at(rows[:, 0], rows[:, 1:9], marks.switch_s, check_s) if len(rows) else None
            setattr(marks, name, label or "no data")
