"""The bookkeeping of every transition the network is commanded, from the page or from the
slope reflex (issue 13): its probe-log row (app.simulation.probes), the marks of the last one (F(x1)
plot, readout: app.protocol.readout.Marks, handed over whole) and its event in the recording.
Run by the simulation thread only."""

from __future__ import annotations

from cpg.transitions import LiveNetwork
from cpg.paper import TransitionPlan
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
        if m.note_execution(sim.network.events):
            self.recording.note_event("execution", m.execute_s)
            self.probes.update(m.probe_key, execution_time_s=m.execute_s, f_at_execution=f_at(sim, m.execute_s))

    def batch_done(self, net: LiveNetwork, rate_hz: float) -> None:
        """After a batch of chunks is recorded: the early and late checks once the rows pass them."""
        m = self.handover.marks
        m.read_checks(net.switch_time_s, self.recording.network_rows, rate_hz)
        if m.probe_key is not None:
            self.probes.update(m.probe_key, early_outcome=m.early, late_outcome=m.late)

    def fell(self) -> None:
        self.probes.update(self.handover.marks.probe_key, fell=True)


def f_at(sim: Go1Simulation, t_s: float) -> float | None:
    """F(x1) at the physics step nearest t_s in the simulation's neuron trace (None: no trace)."""
    return sim.neuron_trace().f_at(t_s)
