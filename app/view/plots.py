"""Publisher thread (built on the main thread): the live plots of the dashboard's left panel: neurons, F(x1) with the successful interval,
the hip-knee phase portrait and the footfalls (viser's uPlot). Built once; ``show`` pushes
the rolling window from the loop's recordings."""

from __future__ import annotations

import contextlib

import numpy as np
import viser

from cpg.paper import LEG_OF_PAIR
from cpg.model import pulse_envelope

from .layout import FOOTFALL_ROWS, LEG_COLOURS
from .lanes import LanesPlot
from .strip_plot import StripPlot

PLOT_POINTS = 240
"""Points per plotted series: the rolling window is decimated to about one point per
1.5 px of the 380 px plot panel (float32 on the wire)."""
PHASE_POINTS = 240
PLOT_PADDING_PX = (12, 24, 0, 0)
"""uPlot padding (top, right, bottom, left) in px: room above the top y tick label."""
LEGS_ASPECT = 4.0
"""Width over height of the footfall plot and the phase portrait: both fit the lower panel of
the plot column at 1280x720 (app.view.plot_panel)."""
COLOURS = LEG_COLOURS
_FOOTFALL_HEIGHT = tuple(len(FOOTFALL_ROWS) - 1 - FOOTFALL_ROWS.index(leg) for leg in LEG_OF_PAIR)
"""Baseline of each leg's trace (pair order) in the footfall plot: LF at 3, RH at 0."""
_ROW_PAIRS = tuple(LEG_OF_PAIR.index(leg) for leg in FOOTFALL_ROWS)
"""Pair index (0-based) of each footfall row, top to bottom."""


def decimated(rows: np.ndarray, n: int = PLOT_POINTS) -> np.ndarray:
    """About ``n`` of ``rows``, evenly spaced, the last one kept (a plot's rolling window)."""
    if len(rows) <= n:
        return rows
    index = np.linspace(0, len(rows) - 1, n).round().astype(int)
    return rows[index]


def finite_or_fill(a: np.ndarray, fill: float = 0.0) -> np.ndarray:
    """uPlot reads NaN as a number (and a band with NaN fills everything): no NaN is sent.
    float32 halves the payload; the plots cannot show more digits."""
    return np.where(np.isfinite(a), a, fill).astype(np.float32)


MARK_COLOURS = {"command": "#9467bd", "execution": "#ff7f0e", "perturbation": "#17becf", "reflex": "#e377c2"}
"""One series per app.simulation.record.EVENT_KINDS on the F(x1) plot."""
F_TOP = 2.0
"""F(x1) lies in [0, 2]: marks and the pulse's peak reach the top of the plot."""


def mark_series(t: np.ndarray, events) -> list[np.ndarray]:
    """Per kind of MARK_COLOURS: F_TOP at the sample nearest each event inside t, else 0."""
    out = [np.zeros_like(t) for _ in MARK_COLOURS]
    kinds = tuple(MARK_COLOURS)
    for kind, when in events:
        if t[0] <= when <= t[-1]:
            out[kinds.index(kind)][int(np.argmin(np.abs(t - when)))] = F_TOP
    return out


def pulse_series(t: np.ndarray, marks) -> np.ndarray:
    """The shape of the running or last Power Pair pulse (cpg.model.pulse.pulse_envelope), 0 to F_TOP."""
    if marks.pulse is None or marks.execute_s is None:
        return np.zeros_like(t)
    p = marks.pulse
    shape = pulse_envelope(t.astype(float) - marks.execute_s, p.duration_s, p.rise_fraction, p.fall_fraction, p.curve)
    return (F_TOP * shape).astype(np.float32)


def f_key_markdown() -> str:
    """The F(x1) plot's key, in the series' colours (two lines in place of its legend)."""
    def swatch(colour: str, text: str) -> str:
        return f'<span style="color:{colour}">■</span> {text}'

    parts = [swatch("#333333", "F(x1)"), swatch("rgba(44,160,44,0.8)", "waiting for the window"),
             swatch("rgba(31,119,180,0.8)", "interval found live"), swatch("#2ca02c", "next window (dashed)"),
             *(swatch(colour, kind) for kind, colour in MARK_COLOURS.items()), swatch("#d62728", "pulse")]
    return '<div style="font-size:11px;line-height:1.4">' + " &nbsp;".join(parts) + "</div>"


def series_style(label: str, colour: str, width: float = 1.5, **extra) -> dict:
    """A uPlot series: its label, line colour and width (``extra``: dash, scale, ...)."""
    return {"label": label, "stroke": colour, "width": width, **extra}


class LivePlots:
    """The uPlot handles, added to the current GUI container of ``server``; the phase portrait
    and the footfalls to the container ``legs`` (a context manager: a tab of another panel)."""

    def __init__(self, server: viser.ViserServer, legs=contextlib.nullcontext()):
        self.server = server
        self._build_plots(legs)

    def _build_plots(self, legs) -> None:
        gui = self.server.gui
        z = np.zeros(2)
        t = np.array([0.0, 1.0])
        self.lanes = LanesPlot(gui)
        self.plot_hip = gui.add_uplot(
            (t,) + (z,) * 4,
            ({"label": "t (s)"},) + tuple(series_style(f"x{i + 1}", COLOURS[i]) for i in range(4)),
            scales={"x": {"time": False}}, title="hip neurons x1-x4", aspect=3.0, padding=PLOT_PADDING_PX,
        )
        self.plot_knee = gui.add_uplot(
            (t,) + (z,) * 4,
            ({"label": "t (s)"},) + tuple(series_style(f"x{i + 5}", COLOURS[i]) for i in range(4)),
            scales={"x": {"time": False}}, title="knee neurons x5-x8", aspect=3.0, padding=PLOT_PADDING_PX,
        )
        self.plot_f = gui.add_uplot(
            (t,) + (z,) * (7 + len(MARK_COLOURS) + 1),
            (
                {"label": "t (s)"},
                series_style("F(x1)", "#333333"),
                series_style("waiting: window high", "rgba(44,160,44,0.6)", 1.0),
                series_style("waiting: window low", "rgba(44,160,44,0.6)", 1.0),
                series_style("found interval high", "rgba(31,119,180,0.5)", 1.0),
                series_style("found interval low", "rgba(31,119,180,0.5)", 1.0),
                series_style("next command's window high", "#2ca02c", 1.0, dash=[4, 4]),
                series_style("next command's window low", "#2ca02c", 1.0, dash=[4, 4]),
                *(series_style(kind, colour, 1.5) for kind, colour in MARK_COLOURS.items()),
                series_style("pulse (top: R_P f)", "#d62728", 1.5),
            ),
            bands=({"series": (2, 3), "fill": "rgba(44,160,44,0.25)"},
                   {"series": (4, 5), "fill": "rgba(31,119,180,0.18)"}),
            scales={"x": {"time": False}, "y": {"auto": False, "range": (0.0, 2.0)}},
            title="F(x1) and the successful interval", aspect=3.0, padding=PLOT_PADDING_PX,
            legend={"show": False},  # eleven series: a legend twice the plot's height; the key below names them
        )
        self.f_key = gui.add_markdown(f_key_markdown())
        self.strip = StripPlot(gui)
        with legs:
            self._build_legs()

    def _build_legs(self) -> None:
        gui = self.server.gui
        z = np.zeros(2)
        t = np.array([0.0, 1.0])
        # Legs in the order of their rows, top to bottom (FOOTFALL_ROWS, as in the gait icons);
        # the rows' heights mean nothing, so no y axis.
        self.plot_feet = gui.add_uplot(
            (t,) + (z,) * 4,
            ({"label": "t (s)"},) + tuple(series_style(leg, COLOURS[LEG_OF_PAIR.index(leg)], 2.0) for leg in FOOTFALL_ROWS),
            scales={"x": {"time": False}, "y": {"auto": False, "range": (-0.2, 4.0)}},
            axes=({}, {"show": False}), legend={"show": False},  # the rows are named in the title
            title="footfalls, rows LF RF LH RH (raised: stance)", aspect=LEGS_ASPECT, padding=PLOT_PADDING_PX,
        )
        self.plot_phase = gui.add_uplot(
            (np.array([0.0, 1.0]), z),
            ({"label": "x1"}, series_style("x5 vs x1", "#8c564b", points={"show": False})),
            scales={"x": {"time": False, "auto": False, "range": (0.0, 1.0)},
                    "y": {"auto": False, "range": (0.0, 1.0)}},
            title="hip-knee phase portrait x5 vs x1", aspect=LEGS_ASPECT, padding=PLOT_PADDING_PX,
            legend={"show": False},  # one series, named in the title
        )

    def set_lanes(self, on: bool) -> None:
        """Stacked lanes (app.view.lanes) in place of the hip and knee plots."""
        self.lanes.set_visible(on)
        self.plot_hip.visible = self.plot_knee.visible = not on

    def show(self, feed, window_s: float, probe_rows=(), phases=None, overlay=None) -> None:
        """The last ``window_s`` of the recordings (``feed``: app.view.publisher.PlotFeed). The F(x1)
        plot: the band while a transition waits for its window, the best successful interval
        found live (blue band; a loaded study's point's, ``feed.study``, in its place) and the window the next command would wait for (dashed), a
        full-height mark at each command, execution and perturbation, and the pulse's shape. The
        strip plot: the live map (or the study's point) and the ``probe_rows`` (app.simulation.probes) of its pair at F(x1) now. The
        lanes, when shown, instead of the hip and knee plots: ``phases``
        (cpg.analysis.classify.NeuronPhases) and the chosen element's ``overlay`` (app.view.lanes.Overlay)."""
        network_rows, robot_rows, marks, events = feed.network_rows, feed.robot_rows, feed.marks, feed.events
        rows = decimated(network_rows.last(window_s))
        if len(rows) < 2:
            return
        t = rows[:, 0].astype(np.float32)
        if self.lanes.visible:
            self.lanes.show(network_rows.last(window_s), rows, phases, overlay)
        else:
            self.plot_hip.data = (t,) + tuple(finite_or_fill(rows[:, 1 + i]) for i in range(4))
            self.plot_knee.data = (t,) + tuple(finite_or_fill(rows[:, 5 + i]) for i in range(4))
        waiting = marks.window is not None and marks.execute_s is None
        lo, hi = marks.window if waiting else (0.0, 0.0)
        study = feed.study  # a loaded study's point: its best interval is the band (app.page.study_view)
        found = study.point.best if study is not None else feed.intervals.best if feed.intervals is not None else None
        f_lo, f_hi = found.as_window() if found is not None else (0.0, 0.0)
        window = feed.intervals.request.window if feed.intervals is not None else None
        w_lo, w_hi = window if window is not None else (0.0, 0.0)
        self.plot_f.data = (t, finite_or_fill(rows[:, 9]), np.full_like(t, hi), np.full_like(t, lo),
                            np.full_like(t, f_hi), np.full_like(t, f_lo), np.full_like(t, w_hi), np.full_like(t, w_lo),
                            *mark_series(t, events), pulse_series(t, marks))
        self.strip.show(feed.intervals, probe_rows, float(rows[-1, 9]), study)
        # x1 against x5: uPlot needs no sorting when the x scale has a fixed range.
        phase = network_rows.last(min(window_s, 1.5))
        phase = decimated(phase, PHASE_POINTS)
        self.plot_phase.data = (finite_or_fill(phase[:, 1]), finite_or_fill(phase[:, 5]))
        feet = decimated(robot_rows.last(window_s))
        if len(feet) >= 2:
            # Leg k (pair order LEG_OF_PAIR) on its row of FOOTFALL_ROWS, LF on top as in the icons.
            self.plot_feet.data = (feet[:, 0].astype(np.float32),) + tuple(
                _FOOTFALL_HEIGHT[k] + 0.6 * finite_or_fill(feet[:, 20 + k]) for k in _ROW_PAIRS)
