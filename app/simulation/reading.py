"""Simulation thread: the readout brought up to date from the simulation, the clock and the
recordings (:func:`fill_readout`), the gait read from the latest neuron rows
(:func:`classify_into`: the classifier, the lags, the phases, the measured symmetry) and the
transition's status line. What it writes is the :class:`app.protocol.readout.Readout` the loop
hands, copied, to the publisher thread."""

from __future__ import annotations

from typing import TYPE_CHECKING

from cpg.analysis import SymmetryReport, classify, neuron_phases, spatiotemporal_symmetries

from ..protocol.readout import Marks, Readout, symmetry_text
from .clock import RealTimeClock

if TYPE_CHECKING:  # types only
    from robots.ring import RingBuffer
    from robots.sim import Go1Simulation

CLASSIFY_SPAN_S = 2.5
"""The readout's gait is classified over this much of the latest neuron rows."""
MIN_CLASSIFY_ROWS = 50


def classify_into(r: Readout, rows, settling: bool = False) -> None:
    """The gait seen in ``rows`` (t, x1..x8, ...), its lags, period and symmetry, into ``r``.
    ``settling`` (after a switch, before its late check): an unstable rhythm reads "settling"."""
    if len(rows) < MIN_CLASSIFY_ROWS:
        r.reading = "-"
        return
    reading = classify(rows[:, 0], rows[:, 1:5])
    r.reading = "settling" if settling and not reading.stable else reading.label
    r.lags = tuple(float(v) for v in reading.lags)
    r.period_s = float(reading.period_s)
    r.phases = neuron_phases(rows[:, 0], rows[:, 1:9])
    r.measured = measured_symmetry(rows) if reading.stable else None
    r.symmetry = symmetry_text(r.measured)


def measured_symmetry(rows) -> SymmetryReport | None:
    """H, K, H/K of the hip neurons in ``rows`` (t, x1..x8, ...) as ``python -m cpg symmetry``
    measures them (lags and waveforms, cpg.analysis.symmetry.spatiotemporal_symmetries); None when the
    rhythm is not stable."""
    try:
        return spatiotemporal_symmetries(rows[:, 0], rows[:, 1:5])
    except ValueError:
        return None


def transition_text(network, marks: Marks, reading: str) -> str:
    """The transition's status line: the network's, a cancel's reason, or the outcomes."""
    status = network.status_text()
    events = list(network.events)
    if events and events[-1].kind == "cancel":
        return f"cancelled at t = {events[-1].t_s:.2f} s: {events[-1].detail}"
    if marks.command_s is not None:
        status += f" (commanded at t = {marks.command_s:.2f} s)"
    if status.startswith("executed") and marks.execute_s is not None:
        checks = marks.checks_text()
        status += f"; {checks}" if checks else f"; gait seen since: {reading}"
    return status


def fill_readout(r: Readout, sim: Go1Simulation, clock: RealTimeClock, marks: Marks,
                 robot_rows: RingBuffer, auto_reset: bool) -> Readout:
    """``r`` brought up to date from the simulation, the clock and the last robot row."""
    net = sim.network
    r.t_s = sim.t_s
    r.gait = net.gait
    r.playing, r.speed = clock.playing, clock.speed
    r.rtf, r.lag_s = clock.rtf(sim.t_s), clock.lag_s()
    r.transition = transition_text(net, marks, r.reading)
    r.transition_pending = net.status != "idle"
    r.hip, r.knee, r.couplings, r.pulse_curve = net.hip, net.knee, net.couplings, net.pulse_curve
    r.mapping, r.auto_reset = sim.mapping, auto_reset
    if len(robot_rows):
        last = robot_rows.last(0.0)[-1]  # app.simulation.record.ROBOT_COLUMNS
        r.forward_speed_m_per_s = float(last[7])
        r.height_m, r.roll_rad, r.pitch_rad = float(last[3]), float(last[4]), float(last[5])
    return r
