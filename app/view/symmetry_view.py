"""Publisher thread (the wheel, the card) and viser's threads (the element chosen): teaching gait symmetry (issue 11, part 3): the phase wheel, the symmetry card and the choice
of an element (sigma, theta) to show on the cube and in the lanes (app.view.lanes).

The wheel: the eight neurons as hands at their measured phase behind neuron 1
(cpg.analysis.classify.neuron_phases; 0 at the top, clockwise), hip neurons on the outer ring, knee
neurons on the inner, the gait's template lags of Table "subgroup" as ghost marks on the hip
ring. The card: the measured H, K and H/K (cpg.analysis.symmetry from the trace: lags and waveforms, as
``python -m cpg symmetry``) beside Table "subgroup"'s row, each element of D4 as a permutation with the phase
shift it carries in each. Everything shown is numbers and the library's names (no user text).
"""

from __future__ import annotations

import math

import viser

from cpg.analysis import NeuronPhases
from cpg.paper import GAIT_SYMMETRIES
from cpg.analysis import D4, D4_NAMES, on_both_layers
from cpg.analysis import SymmetryReport, element_shift, shift_name, symmetries_from_lags

from .lanes import Overlay
from .layout import LEG_COLOURS
from ..protocol.readout import Readout, greek, lag_text

WHEEL_PX = 320
HIP_RADIUS, KNEE_RADIUS = 0.74, 0.46
"""Ring radii as fractions of the wheel's half width."""
NO_ELEMENT = "none"
ELEMENT_CHOICES = {NO_ELEMENT: None, **{greek(n): n for n in D4_NAMES}}
"""The dropdown's text -> cpg.analysis.d4 name."""


def _point(lag: float, radius: float) -> tuple[float, float]:
    """Phase ``lag`` (cycles) on a ring: 0 at the top, clockwise; unit half width 1."""
    angle = 2.0 * math.pi * lag
    return radius * math.sin(angle), -radius * math.cos(angle)


def phase_wheel_svg(lags, template_lags=None, gait: str = "") -> str:
    """The wheel as inline SVG: ``lags`` of neurons 1-8 behind neuron 1 (cycles, nan: no hand),
    ``template_lags`` of neurons 2-4 (Table "subgroup") as ghost marks on the hip ring."""
    h = WHEEL_PX / 2.0

    def xy(lag: float, radius: float) -> str:
        x, y = _point(lag, radius)
        return f'x="{h + h * x:.1f}" y="{h + h * y:.1f}"'

    def end(lag: float, radius: float) -> str:
        x, y = _point(lag, radius)
        return f'x2="{h + h * x:.1f}" y2="{h + h * y:.1f}"'

    parts = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{WHEEL_PX}" height="{WHEEL_PX}" '
             f'viewBox="0 0 {WHEEL_PX} {WHEEL_PX}" font-family="sans-serif" font-size="12">']
    for radius in (HIP_RADIUS, KNEE_RADIUS):
        parts.append(f'<circle cx="{h}" cy="{h}" r="{h * radius:.1f}" fill="none" stroke="#bbb"/>')
    for quarter in range(4):  # 0, 1/4, 1/2, 3/4 of a cycle
        parts.append(f'<text {xy(quarter / 4, 0.95)} text-anchor="middle" dominant-baseline="middle" '
                     f'fill="#888">{("0", "¼", "½", "¾")[quarter]}</text>')
    if template_lags is not None:
        for neuron, lag in zip((1, 2, 3, 4), (0.0, *template_lags)):
            parts.append(f'<circle class="ghost" data-neuron="{neuron}" data-lag="{lag:.4f}" '
                         f'cx="{h + h * _point(lag, HIP_RADIUS)[0]:.1f}" cy="{h + h * _point(lag, HIP_RADIUS)[1]:.1f}" '
                         f'r="9" fill="none" stroke="#999" stroke-dasharray="3 2"/>')
    for i, lag in enumerate(lags):
        if not math.isfinite(lag):
            continue
        radius = HIP_RADIUS if i < 4 else KNEE_RADIUS
        parts.append(f'<line class="hand" data-neuron="{i + 1}" data-lag="{lag:.4f}" x1="{h}" y1="{h}" '
                     f'{end(lag, radius)} stroke="{LEG_COLOURS[i % 4]}" stroke-width="{3 if i < 4 else 2}"'
                     + (' stroke-dasharray="5 3"' if i >= 4 else "") + "/>")
        parts.append(f'<text {xy(lag, radius + 0.1)} text-anchor="middle" dominant-baseline="middle" '
                     f'fill="{LEG_COLOURS[i % 4]}" font-weight="bold">{i + 1}</text>')
    caption = f"ghost marks: Table “subgroup”, {gait}" if template_lags is not None else ""
    parts.append(f'<text x="4" y="{WHEEL_PX - 4}" fill="#888" font-size="10">hip: outer, knee: inner (dashed); '
                 f"{caption}</text></svg>")
    return "".join(parts)


def _shift_cell(report: SymmetryReport | None, name: str) -> str:
    if report is None:
        return "-"
    for e in report.elements:
        if e.name == name:
            return shift_name(e.shift)
    return "not in H"


def symmetry_card(gait: str, measured: SymmetryReport | None) -> str:
    """The card's markdown: ``measured`` (None without a stable rhythm) beside Table "subgroup"'s
    row for ``gait``, and each element of D4 with the shift it carries in each."""
    row = GAIT_SYMMETRIES[gait]
    paper = symmetries_from_lags(row.lags)
    lags = ", ".join(lag_text(v) for v in measured.lags) if measured is not None else "-"
    names = "-" if measured is None else greek(
        f"H = {measured.H_name}, K = {measured.K_name}, H/K = {measured.H_over_K_short}")
    lines = [f"**Measured** (lags of x2, x3, x4: {lags}; lags and waveforms): {names}  ",
             f"**Paper**, Table \"subgroup\" for {gait}: {greek(f'H = {row.H}, K = {row.K}, H/K = {row.H_over_K}')}",
             "", "| element | permutation | θ measured | θ paper |", "|---|---|---|---|"]
    for name in D4_NAMES:
        lines.append(f"| {greek(name)} | {D4[name].cycles()} | {_shift_cell(measured, name)} | "
                     f"{_shift_cell(paper, name)} |")
    return "\n".join(lines)


class SymmetryView:
    """The Symmetry tab's handles; what it last showed is kept as published values."""

    def __init__(self, gui: viser.GuiApi):
        self.wheel = gui.add_html(phase_wheel_svg([math.nan] * 8))
        self.element = gui.add_dropdown("Show element", tuple(ELEMENT_CHOICES), initial_value=NO_ELEMENT,
                                        hint="on the cube: each neuron's arrow to its image; in the stacked lanes "
                                             "(Live plots): x_σ(i)(t) over x_i(t + θT)")
        self.card = gui.add_markdown("waiting for the first reading")
        self.hands: tuple[float, ...] = (math.nan,) * 8
        """The lags the wheel's hands last showed (neurons 1-8 behind neuron 1, cycles)."""
        self.measured: SymmetryReport | None = None
        """The measured report the card last showed."""
        self.phases: NeuronPhases | None = None

    def show(self, readout: Readout) -> NeuronPhases | None:
        """Wheel and card from the loop's last reading (app.protocol.readout.classify_into: the phases and
        the measured symmetry are computed there, with the gait); the phases for the lanes."""
        if readout.phases is self.phases and readout.measured is self.measured:
            return self.phases
        self.phases, self.measured = readout.phases, readout.measured
        if self.phases is not None:
            self.hands = tuple(self.phases.lags)
        svg = phase_wheel_svg(self.hands, GAIT_SYMMETRIES[readout.gait].lags, readout.gait)
        if svg != self.wheel.content:
            self.wheel.content = svg
        text = symmetry_card(readout.gait, self.measured)
        if text != self.card.content:
            self.card.content = text
        return self.phases

    def chosen(self) -> Overlay | None:
        """The element chosen, on both layers, with the shift the measured hip lags give it (the
        measured H's own shift when it is in H; the best fit otherwise: where it breaks)."""
        name = ELEMENT_CHOICES.get(self.element.value)
        lags = self.phases.lags[1:4] if self.phases is not None else ()
        if name is None or not lags or not all(math.isfinite(v) for v in lags):
            return None
        theta, _ = element_shift(lags, D4[name])
        return Overlay(f"{greek(name)}({shift_name(theta)})", on_both_layers(D4[name]), theta)

    def images(self) -> tuple[int, ...] | None:
        """sigma(i) of neurons 1-8 for the cube's arrows (None: no element chosen)."""
        name = ELEMENT_CHOICES.get(self.element.value)
        return None if name is None else on_both_layers(D4[name]).images

