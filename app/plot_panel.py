"""The panel docked left of the scene: the live plots (app.plots, with the strip plot and the
stacked lanes as an option) and the Symmetry tab (app.symmetry_view: phase wheel, card, the
element shown on the cube and in the lanes). Wiring only: it draws what the publisher hands
over and the loop's last readout."""

from __future__ import annotations

import viser

from .assets import help_text
from .lanes import LANES_WINDOW_S
from .plots import LivePlots
from .publisher import PlotFeed
from .readout import Readout
from .reflex_plot import ReflexPlot
from .scene import NetworkView
from .symmetry_view import SymmetryView

PLOT_PANEL_WIDTH_PX = 380


class PlotPanel:
    """``plot_window`` is the Run tab's slider (the lanes switch it to LANES_WINDOW_S and back)."""

    def __init__(self, server: viser.ViserServer, cube: NetworkView, plot_window: viser.GuiSliderHandle):
        gui = server.gui
        self.cube = cube
        self.plot_window = plot_window
        self._window_before_lanes = float(plot_window.value)
        self.panel = gui.add_panel()  # a panel of its own, docked left of the scene
        with self.panel.add_tab("Live plots", viser.Icon.CHART_LINE):
            self.lanes_option = gui.add_checkbox(
                "Stacked lanes", False, hint=f"each neuron in its own lane, {LANES_WINDOW_S:g} s window: "
                                             "crossings marked, lags printed, a symmetry element overlaid")
            self.plots = LivePlots(server)
            self.reflex_plot = ReflexPlot(server)  # issue 13: the slope reflex's torque and detections
            with gui.add_folder("Help", expand_by_default=False):
                gui.add_markdown(help_text("plots"))
        with self.panel.add_tab("Symmetry", viser.Icon.ROTATE_360):
            self.symmetry = SymmetryView(gui)
        self.panel.dock_left()
        self.panel.set_width(PLOT_PANEL_WIDTH_PX)
        self.lanes_option.on_update(lambda _: self.set_lanes(bool(self.lanes_option.value)))
        self.symmetry.element.on_update(self._on_element)

    def set_lanes(self, on: bool) -> None:
        """The traces as stacked lanes (on) or as the hip and knee plots; the window follows."""
        if on == self.plots.lanes.visible:
            return
        if self.lanes_option.value != on:
            self.lanes_option.value = on
        if on:
            self._window_before_lanes = float(self.plot_window.value)
        self.plot_window.value = LANES_WINDOW_S if on else self._window_before_lanes
        self.plots.set_lanes(on)

    def _on_element(self, _event) -> None:
        self.cube.show_mapping(self.symmetry.images())
        if self.symmetry.images() is not None:
            self.set_lanes(True)  # the overlay is drawn in the lanes

    def show(self, feed: PlotFeed, window_s: float, readout: Readout | None) -> None:
        phases = self.symmetry.show(readout) if readout is not None else None
        self.plots.show(feed, window_s, readout.probe_rows if readout is not None else (), phases,
                        self.symmetry.chosen())
        self.reflex_plot.show(feed, window_s)
