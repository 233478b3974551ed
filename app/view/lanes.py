"""Publisher thread (built on the main thread): stacked lanes (issue 11, part 3): each neuron in its own lane, as in the paper's Fig.
"5gaits and perturbations"; its upward mid-level crossings marked (cpg.analysis.classify.neuron_phases,
the classifier's own crossings) and its lag to neuron 1 printed below. With a symmetry
element (sigma, theta) chosen, each lane i also shows x_sigma(i)(t) dashed, drawn at the time
t + theta T, over x_i(t + theta T) (cpg.analysis.symmetry.element_overlay, on both layers): the two
lie on each other exactly where Appendix B's relation holds.

Each lane is scaled to its own swing over the window; the overlay in lane i uses lane i's
scale, so a difference of amplitude shows too. Points not there sit off the plot (``OFF``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import viser

from cpg.analysis import NeuronPhases
from cpg.analysis import Permutation
from cpg.analysis import WAVEFORM_TOLERANCE, ElementOverlay, element_overlay

from .layout import LEG_COLOURS
from ..protocol.readout import lag_text

N_LANES = 8
LANE_FILL = 0.8
"""Share of a lane's height its trace spans."""
OFF = -10.0
LANES_WINDOW_S = 1.5
"""The plot window the lanes switch to (four to seven cycles of the five gaits, Table 4)."""
OVERLAY_COLOUR = "#000000"


@dataclass(frozen=True)
class Overlay:
    """The element chosen on the page: its name, its action on all eight neurons, its shift."""

    label: str
    sigma: Permutation
    """Degree 8 (cpg.analysis.d4.on_both_layers)."""
    shift_cycles: float


def _baseline(lane: int) -> float:
    return float(N_LANES - 1 - lane)


def series_style() -> tuple[dict, ...]:
    lanes = tuple({"label": f"x{i + 1}", "stroke": LEG_COLOURS[i % 4], "width": 1.5 if i < 4 else 1.0,
                   "points": {"show": False}} for i in range(N_LANES))
    crossings = {"label": "upward mid-level crossings", "stroke": "rgba(0,0,0,0)", "width": 1,
                 "points": {"show": True, "size": 6, "fill": "#000000", "stroke": "#000000"}}
    overlay = tuple({"label": f"x_σ({i + 1})", "stroke": OVERLAY_COLOUR, "width": 1.2, "dash": [4, 3],
                     "points": {"show": False}} for i in range(N_LANES))
    return ({"label": "t (s)"}, *lanes, crossings, *overlay)


def lane_values(t: np.ndarray, x: np.ndarray, phases: NeuronPhases | None, overlay: ElementOverlay | None,
                shift_s: float) -> tuple[np.ndarray, ...]:
    """The plot's y arrays on the samples t (m,) of x (m, 8): lanes, crossing marks, overlay."""
    lo, hi = x.min(axis=0), x.max(axis=0)
    scale = LANE_FILL / np.maximum(hi - lo, 1e-9)

    def in_lane(values: np.ndarray, lane: int) -> np.ndarray:
        return _baseline(lane) + (values - lo[lane]) * scale[lane]

    lanes = [in_lane(x[:, i], i) for i in range(N_LANES)]
    marks = np.full(t.size, OFF)
    if phases is not None:
        for i, crossings in enumerate(phases.crossings_s[:N_LANES]):
            inside = crossings[(crossings >= t[0]) & (crossings <= t[-1])]
            k = np.clip(np.searchsorted(t, inside), 0, t.size - 1)
            marks[k] = in_lane(np.full(k.size, phases.levels[i]), i)
    dashed = [np.full(t.size, OFF) for _ in range(N_LANES)]
    if overlay is not None and overlay.t_s.size >= 2:
        at = overlay.t_s + shift_s  # x_sigma(i)(t) drawn at t + theta T, where x_i(t + theta T) is
        inside = (t >= at[0]) & (t <= at[-1])
        for i in range(N_LANES):
            dashed[i][inside] = in_lane(np.interp(t[inside], at, overlay.permuted[:, i]), i)
    return (*lanes, marks, *dashed)


def lags_markdown(phases: NeuronPhases | None, overlay: Overlay | None, result: ElementOverlay | None) -> str:
    """The lags to neuron 1 under the lanes, and how well the chosen element's relation holds."""
    if phases is None or not np.isfinite(phases.lags).any():
        text = "lag to neuron 1: no rhythm in the window"
    else:
        text = "lag to neuron 1 (cycles): " + " · ".join(
            f"x{i + 1} {lag_text(v) if np.isfinite(v) else '-'}" for i, v in enumerate(phases.lags))
    if overlay is not None and result is not None and result.rms_error.size:
        text += (f"<br>dashed: x_σ(i)(t) of {overlay.label} over x_i(t + θT); largest RMS difference "
                 f"{result.worst_rms:.2f} of a swing ({'holds' if result.holds() else 'breaks'} at "
                 f"{WAVEFORM_TOLERANCE:g})")
    return f"<small>{text}</small>"


class LanesPlot:
    """The lanes' uPlot handle (hidden until the option is ticked) and its text line."""

    def __init__(self, gui: viser.GuiApi):
        t = np.array([0.0, 1.0])
        self.plot = gui.add_uplot(
            (t,) + tuple(np.full(2, OFF) for _ in range(2 * N_LANES + 1)), series_style(),
            scales={"x": {"time": False}, "y": {"auto": False, "range": (-0.15, N_LANES)}},
            axes=({}, {"splits": [_baseline(i) + LANE_FILL / 2 for i in range(N_LANES)],
                       "values": [f"x{i + 1}" for i in range(N_LANES)], "size": 34}),
            legend={"show": False}, title="neurons in lanes (• upward mid-level crossing)", aspect=1.1,
            padding=(12, 24, 0, 0), visible=False,
        )
        self.text = gui.add_markdown("", visible=False)
        self.result: ElementOverlay | None = None
        """The chosen element's overlay last drawn (both sides, RMS per lane)."""

    @property
    def visible(self) -> bool:
        return bool(self.plot.visible)

    def set_visible(self, visible: bool) -> None:
        self.plot.visible = self.text.visible = bool(visible)

    def show(self, rows: np.ndarray, shown: np.ndarray, phases: NeuronPhases | None, overlay: Overlay | None) -> None:
        """``rows`` (t, x1..x8, ...) of the window, ``shown`` the decimated ones the plot gets."""
        t = shown[:, 0].astype(float)
        result = None
        shift_s = 0.0
        if overlay is not None and phases is not None and np.isfinite(phases.period_s) and len(rows) > 2:
            result = element_overlay(rows[:, 0], rows[:, 1:9], overlay.sigma, overlay.shift_cycles, phases.period_s)
            shift_s = result.shift_s
        if result is not None and result.t_s.size >= 2:  # only where both sides exist: no dangling ends
            inside = (t >= result.t_s[0] + shift_s) & (t <= result.t_s[-1] + shift_s)
            shown, t = shown[inside], t[inside]
        if t.size < 2:
            return
        values = lane_values(t, shown[:, 1:9].astype(float), phases, result, shift_s)
        self.plot.data = (t.astype(np.float32),) + tuple(np.nan_to_num(v, nan=OFF).astype(np.float32) for v in values)
        self.result = result
        text = lags_markdown(phases, overlay, result)
        if text != self.text.content:
            self.text.content = text
