"""Publisher thread (built on the main thread): the slope reflex's live plot (issue 13, viser's uPlot like app.view.plots): the summed thigh
torques, their window mean against the two units' thresholds, and the detections (the rounded
uphill and downhill units and their exclusive-or, slope detected) on a 0-1 scale of their own.
Drawn from the reflex's signal ring (app.simulation.features.ReflexFeed, robots.features.reflex.SIGNAL_COLUMNS). While
the window fills (the first second, and 4 s after a switch) the mean is drawn on the raw signal
and the units at 0."""

from __future__ import annotations

import numpy as np
import viser

from robots.features import SIGNAL_COLUMNS

from .plots import PLOT_PADDING_PX, decimated, finite_or_fill, series_style

DETECTION_SERIES = {"uphill": ("uphill unit", "#d62728", 0.0), "downhill": ("downhill unit", "#1f77b4", 0.04),
                    "slope_detected": ("slope detected (walk)", "#2ca02c", 0.08)}
"""Column -> (label, colour, offset): 0/1 steps, offset a little so the three do not hide each other."""
_COLUMN = {name: k for k, name in enumerate(SIGNAL_COLUMNS)}


class ReflexPlot:
    """One uPlot, added to the current GUI container; empty while the reflex is off."""

    def __init__(self, server: viser.ViserServer):
        z, t = np.zeros(2), np.array([0.0, 1.0])
        self.handle = server.gui.add_uplot(
            (t,) + (z,) * (4 + len(DETECTION_SERIES)),
            ({"label": "t (s)"},
             series_style("thigh torque sum (N m)", "rgba(120,120,120,0.6)", 1.0),
             series_style("window mean (N m)", "#333333", 2.0),
             series_style("uphill threshold", "#d62728", 1.0, dash=[4, 4]),
             series_style("downhill threshold", "#1f77b4", 1.0, dash=[4, 4]),
             *(series_style(label, colour, 1.5, scale="unit") for label, colour, _ in DETECTION_SERIES.values())),
            scales={"x": {"time": False}, "unit": {"auto": False, "range": (-0.1, 1.3)}},
            axes=({}, {"label": "N m"}, {"scale": "unit", "side": 1, "grid": {"show": False}}),
            title="slope reflex: thigh torques and detections", aspect=3.0, padding=PLOT_PADDING_PX,
        )
        self._empty = False

    def show(self, feed, window_s: float) -> None:
        """The last window_s of the reflex's signals (``feed.reflex``: app.simulation.features.ReflexFeed or None)."""
        reflex = feed.reflex
        rows = reflex.signals.last(window_s) if reflex is not None else np.zeros((0, len(SIGNAL_COLUMNS)))
        if len(rows) < 2:
            if not self._empty:
                z, t = np.zeros(2, np.float32), np.array([0.0, 1.0], np.float32)
                self.handle.data = (t,) + (z,) * (4 + len(DETECTION_SERIES))
                self._empty = True
            return
        rows = decimated(rows)
        t = rows[:, 0].astype(np.float32)
        torque, mean = rows[:, _COLUMN["torque_sum_nm"]], rows[:, _COLUMN["mean_torque_nm"]]
        mean = np.where(np.isfinite(mean), mean, torque)  # no mean while the window fills: on the raw signal
        self.handle.data = (
            t, finite_or_fill(torque), finite_or_fill(mean),
            np.full_like(t, reflex.uphill_nm), np.full_like(t, reflex.downhill_nm),
            *(finite_or_fill(rows[:, _COLUMN[name]]) + offset for name, (_, _, offset) in DETECTION_SERIES.items()),
        )
        self._empty = False
