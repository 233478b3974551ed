"""What the page shows as text: the loop's :class:`Readout` snapshot, the :class:`Marks` of
the last transition (command, execution, early and late outcome), and their wording.

Written by the physics thread, copied for the publisher thread, formatted by the view.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

from cpg.analysis import classify
from cpg.analysis import NeuronPhases, neuron_phases
from cpg.paper import Couplings, LayerDrive
from cpg.analysis import SymmetryReport, spatiotemporal_symmetries
from cpg.paper import CHECK_SPAN_S, DEFAULT_PULSE_CURVE, EARLY_CHECK_S, LATE_CHECK_S, PowerPairPulse
from cpg.transitions import label_at, verdict

from .commands import MAPPING_LABELS
from .settings import Settings
from .features import FeatureReadout
from .text import literal

if TYPE_CHECKING:  # types only
    from robots.ring import RingBuffer
    from robots.sim import Go1Simulation

    from ..simulation.clock import RealTimeClock

MESSAGE_HOLD_S = 10.0
"""How long the page shows a message (an error, a rejected input, a perturbation, a fall)
unless a newer one replaces it."""


@dataclass
class Readout:
    """What the page shows as text; written by the loop, read by the view."""

    t_s: float = 0.0
    playing: bool = True
    speed: float = 1.0
    rtf: float = float("nan")
    lag_s: float = float("nan")
    gait_command: str = "walk"
    gait: str = "walk"
    """The gait whose parameters are in effect in the network."""
    reading: str = "-"
    lags: tuple = ()
    period_s: float = float("nan")
    symmetry: str = "-"
    phases: NeuronPhases | None = None
    """Every neuron's phase behind neuron 1 (the phase wheel, the lanes), read with the gait."""
    measured: SymmetryReport | None = None
    """H, K, H/K of the hip neurons from lags and waveforms (None: no stable rhythm)."""
    transition: str = "idle"
    forward_speed_m_per_s: float = float("nan")
    height_m: float = float("nan")
    roll_rad: float = float("nan")
    pitch_rad: float = float("nan")
    message: str = ""
    message_s: float = -math.inf
    """perf_counter time the message was set (the page shows it for MESSAGE_HOLD_S)."""
    mapping: str = "linear"
    fallen: bool = False
    hip: LayerDrive | None = None
    knee: LayerDrive | None = None
    couplings: Couplings | None = None
    pulse_curve: str = DEFAULT_PULSE_CURVE
    auto_reset: bool = True
    intervals: str = ""
    """Where the live successful intervals stand (app.simulation.intervals.MapProgress.text)."""
    prediction: str = ""
    """What the live map predicts for the next command."""
    probe_rows: tuple = ()
    """The probe log's last rows (app.simulation.probes.ProbeLog.last)."""
    features: FeatureReadout = FeatureReadout()
    """Steering, terrain, reflex, track (app.simulation.features, issue 13)."""
    taken_s: float = -math.inf
    """perf_counter time the loop took this snapshot (the view ignores snapshots older than
    its last command when it moves its sliders)."""

    def copy(self) -> "Readout":
        """A copy for the publisher thread (the fields are immutable values)."""
        return replace(self)


@dataclass
class Marks:
    """Times of the last transition command and its execution (F(x1) plot markers), and its
    early and late outcome once their check times have passed."""

    command_s: float | None = None
    execute_s: float | None = None
    window: tuple[float, float] | None = None
    target: str | None = None
    switch_s: float | None = None
    """When the target's parameters took effect."""
    early: str | None = None
    """The classifier's label EARLY_CHECK_S after the switch (None until then)."""
    late: str | None = None
    """The same at LATE_CHECK_S."""
    pulse: PowerPairPulse | None = None
    """The Power Pair pulse the transition runs (None: a Switch)."""
    probe_key: str | None = None
    """Its row in the probe log (app.simulation.probes)."""

    def settling(self) -> bool:
        """The target's parameters are in effect and the late check has not come yet."""
        return self.switch_s is not None and self.late is None

    def checks_text(self) -> str:
        """The early and late outcome of the last transition, as the readout shows it."""
        if self.switch_s is None or self.target is None:
            return ""
        early = self.early or "pending"
        late = self.late or "pending"
        text = f"at {EARLY_CHECK_S:g} s: {early}, at {LATE_CHECK_S:g} s: {late}"
        if self.late is not None:
            text += f" ({verdict(self.early, self.late, self.target)})"
        return text

    def note_execution(self, events) -> bool:
        """Take the execution time from the network's events (cpg.transitions.live.TransitionEvent);
        True when it is found now."""
        if self.command_s is None or self.execute_s is not None:
            return False
        for event in reversed(list(events)):
            if event.t_s < self.command_s - 1e-9:
                break
            if event.kind == "execute":  # cpg.transitions.live.EVENT_KINDS
                self.execute_s = float(event.t_s)
                return True
        return False

    def read_checks(self, switch_time_s: float | None, network_rows, rate_hz: float) -> None:
        """The early and late labels (cpg.transitions.outcomes.label_at) once the recorded rows pass their
        check times; ``network_rows`` is the recording (t, x1..x8, F) on a 1/rate_hz grid."""
        if self.command_s is None or self.late is not None:
            return
        if self.switch_s is None:
            if switch_time_s is None or switch_time_s < self.command_s - 1e-9:
                return
            self.switch_s = float(switch_time_s)
        recorded_s = network_rows.newest_t()  # the rows lag the simulation by up to one batch
        if recorded_s is None:
            return
        for name, after in (("early", EARLY_CHECK_S), ("late", LATE_CHECK_S)):
            check_s = after - 0.5 / rate_hz  # half a sample early: the rows sit on the grid
            if getattr(self, name) is None and recorded_s >= self.switch_s + check_s:
                # copy only the rows the check reads (a batch or a stall may have passed it)
                rows = network_rows.last(recorded_s - (self.switch_s + check_s) + CHECK_SPAN_S + 0.01)
                label = label_at(rows[:, 0], rows[:, 1:9], self.switch_s, check_s) if len(rows) else None
                setattr(self, name, label or "no data")


RTF_WARNING = 0.98
"""The readout warns when the real-time factor is below this."""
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
    r.hip, r.knee, r.couplings, r.pulse_curve = net.hip, net.knee, net.couplings, net.pulse_curve
    r.mapping, r.auto_reset = sim.mapping, auto_reset
    if len(robot_rows):
        last = robot_rows.last(0.0)[-1]  # app.simulation.record.ROBOT_COLUMNS
        r.forward_speed_m_per_s = float(last[7])
        r.height_m, r.roll_rad, r.pitch_rad = float(last[3]), float(last[4]), float(last[5])
    return r


def settings_in_force(base: Settings, r: Readout) -> Settings:
    """``base`` (the page's view settings) with what the readout says the network uses."""
    if r.hip is None:  # no readout from the loop yet: the settings it started from
        return base.validate()
    f = r.features
    return replace(base, gait=r.gait, mapping=r.mapping, speed=r.speed, hip=r.hip, knee=r.knee,
                   couplings=r.couplings, auto_reset=r.auto_reset, pulse_curve=r.pulse_curve,
                   terrain=f.terrain, turn=f.turn, heading_hold=f.hold_heading, reflex=f.reflex,
                   track=f.track, follow=f.follow).validate()


def symmetry_text(report: SymmetryReport | None) -> str:
    """H, K and H/K of the measured rhythm (measured_symmetry: lags and waveforms, as the
    Symmetry tab's card and ``python -m cpg symmetry``); '-' without a stable rhythm."""
    if report is None:
        return "-"
    return greek(f"H = {report.H_name}, K = {report.K_name}, H/K = {report.H_over_K_short}")


GREEK = (("omega", "ω"), ("kappa", "κ"), ("lambda", "λ"), ("^2", "²"), ("^3", "³"), ("Z2", "Z₂"), ("Z4", "Z₄"),
         ("D2", "D₂"), ("D4", "D₄"))
"""cpg.analysis.symmetry's ASCII names as the paper writes them (the page only; the CLI keeps ASCII)."""


def greek(text: str) -> str:
    for ascii_name, symbol in GREEK:
        text = text.replace(ascii_name, symbol)
    return text


def _num(value: float, fmt: str) -> str:
    return format(value, fmt) if math.isfinite(value) else "-"


def _degrees(value_rad: float) -> float:
    return math.degrees(value_rad) if math.isfinite(value_rad) else math.nan


def lag_text(lag_cycles: float) -> str:
    """A phase lag in cycles, in [0, 1) to two decimals: 0.998 is "0.00", never "1.00"."""
    shown = round(lag_cycles % 1.0, 2)
    return f"{0.0 if shown >= 1.0 else shown:.2f}"


def readout_markdown(r: Readout) -> str:
    """The readout block of the page (markdown; the texts from the loop shown literally)."""
    lags = ", ".join(lag_text(v) for v in r.lags) if r.lags and all(math.isfinite(v) for v in r.lags) else "-"
    period = f"{r.period_s:.3f} s" if math.isfinite(r.period_s) else "-"
    lag = f" (lag {r.lag_s * 1000.0:.0f} ms)" if math.isfinite(r.lag_s) else ""
    state = "playing" if r.playing else "paused"
    behind = f" ⚠ below {RTF_WARNING:g}" if math.isfinite(r.rtf) and r.rtf < RTF_WARNING else ""
    return (
        f"**Gait seen:** {literal(r.reading)} &nbsp; (lags {lags}; period {period})  \n"
        f"**Symmetry:** {literal(r.symmetry)}  \n"
        f"**Command:** {literal(r.gait_command)} &nbsp; **Transition:** {literal(r.transition)}  \n"
        f"**Speed** {_num(r.forward_speed_m_per_s, '.2f')} m/s &nbsp; **height** {_num(r.height_m, '.3f')} m"
        f" &nbsp; **roll** {_num(_degrees(r.roll_rad), '.1f')}°"
        f" &nbsp; **pitch** {_num(_degrees(r.pitch_rad), '.1f')}°  \n"
        f"**t** = {r.t_s:.2f} s &nbsp; {state} at {r.speed:g}x &nbsp; **RTF** {_num(r.rtf, '.2f')}{lag}{behind}"
        f" &nbsp; mapping {literal(MAPPING_LABELS.get(r.mapping, r.mapping))}"
        + (f"  \n**Intervals:** {literal(r.intervals)}" if r.intervals else "")
        + (f"  \n**Next command:** {literal(r.prediction)}" if r.prediction else "")
    )

