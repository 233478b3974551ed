"""Any thread: what the page shows as text: the loop's :class:`Readout` snapshot, the
:class:`Marks` of the last transition (command, execution, early and late outcome), and their
wording (the readout block, the symmetry line, the probe table).

Written by the simulation thread (app.simulation.reading fills the readout,
app.simulation.transition_log the marks), copied for the publisher thread, formatted by the view.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

from cpg.analysis import NeuronPhases, SymmetryReport
from cpg.paper import Couplings, LayerDrive
from cpg.paper import DEFAULT_PULSE_CURVE, EARLY_CHECK_S, LATE_CHECK_S, PowerPairPulse
from cpg.transitions import verdict

from .commands import MAPPING_LABELS
from .settings import Settings
from .features import FeatureReadout
from .text import literal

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
    transition_pending: bool = False
    """A transition waits for its window or runs its pulse (the network's status is not idle):
    "Cancel transition" has something to cancel (issue 26, defect 7)."""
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



RTF_WARNING = 0.98
"""The readout warns when the real-time factor is below this."""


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


SHOWN_ROWS = 5
"""Rows of the page's probe table."""


def probe_table(rows: tuple[dict, ...]) -> str:
    """The probe log's last rows (``Readout.probe_rows``: app.simulation.probes.ProbeLog.last) as a
    markdown table (values are numbers and the library's names)."""
    if not rows:
        return "No transition commanded from the page yet."
    def num(v, fmt):
        return "-" if v is None else format(v, fmt)

    def by_reflex(r):
        return " (reflex)" if r.get("origin") == "reflex" else ""

    rows = rows[-SHOWN_ROWS:]
    lines = ["| t (s) | pair | strategy | F cmd | F exec | at 4 s | at 10 s |", "|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {num(r['command_time_s'], '.2f')} | {r['source']} → {r['target']}{by_reflex(r)} | {r['strategy']} | "
                     f"{num(r['f_at_command'], '.2f')} | {num(r['f_at_execution'], '.2f')} | "
                     f"{r['early_outcome'] or '…'} | {(r['late_outcome'] or '…') + (' (fell)' if r['fell'] else '')} |")
    return "\n".join(lines)
