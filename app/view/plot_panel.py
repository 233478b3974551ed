"""Publisher thread (PlotPanel.show) and viser's threads (its widgets' callbacks, a page's layout): the column docked left of the scene: above, the live plots (app.view.plots, with the strip plot
and the stacked lanes as an option) and the Symmetry tab (app.view.symmetry_view: phase wheel, card,
the element shown on the cube and in the lanes); below, the legs (footfalls, phase portrait),
so both halves are in view at 1280x720. A page whose scene would be narrow beside the column
(800x600: a 17 px strip of scene beside the floating control panel) starts with the column minimized.
Wiring only: it draws what the publisher hands over and the loop's last readout."""

from __future__ import annotations

import time
from typing import Callable, Protocol

import viser

from .lanes import LANES_WINDOW_S
from .plots import LivePlots
from .publisher import PlotFeed
from ..protocol.readout import Readout
from .reflex_plot import ReflexPlot
from .scene import NetworkView
from .symmetry_view import SymmetryView
from .viser_adapter import minimize_panel_on_page

PLOT_PANEL_WIDTH_PX = 380
NARROW_CANVAS_ASPECT = 0.9
"""A page whose scene canvas beside the plot column is narrower than this times its height
(800x600: 0.75; 1024x768: 0.89; 1280x720: 1.33; 1400x900: 1.19) has most of it under the
floating control panel: its column is minimized (its rail opens it again)."""
LAYOUT_DECIDED_S = 10.0
"""Camera reports of a new page are read for its layout for this long after the first, never
later: the column's state is then the user's."""


class UpdateGate(Protocol):
    """What the panel registers its shared widgets through (app.page.roles.Gate: presenters only)."""

    def update(self, handle, callback: Callable) -> None: ...


class PlotPanel:
    """``plot_window`` is the Run tab's slider (the lanes switch it to LANES_WINDOW_S and back);
    ``help_markdown`` the plots' help page (app.page.assets.help_text("plots"))."""

    def __init__(self, server: viser.ViserServer, cube: NetworkView, plot_window: viser.GuiSliderHandle,
                 gate: UpdateGate, help_markdown: str):
        gui = server.gui
        self.cube = cube
        self.plot_window = plot_window
        self._window_before_lanes = float(plot_window.value)
        self.panel = gui.add_panel()  # a panel of its own, docked left of the scene
        with self.panel.add_tab("Live plots", viser.Icon.CHART_LINE):
            self.lanes_option = gui.add_checkbox(
                "Stacked lanes", False, hint=f"each neuron in its own lane, {LANES_WINDOW_S:g} s window: "
                                             "crossings marked, lags printed, a symmetry element overlaid")
            self.legs = gui.add_panel()  # below: the robot's legs (a panel of its own)
            self.plots = LivePlots(server, legs=self.legs.add_tab("Legs", viser.Icon.WALK))
            self.reflex_plot = ReflexPlot(server)  # issue 13: the slope reflex's torque and detections
            with gui.add_folder("Help", expand_by_default=False):
                gui.add_markdown(help_markdown)
        with self.panel.add_tab("Symmetry", viser.Icon.ROTATE_360):
            self.symmetry = SymmetryView(gui)
        self.panel.dock_left()
        self.panel.set_width(PLOT_PANEL_WIDTH_PX)
        self.legs.dock_below(self.panel)
        self._first_report_s: dict[int, float] = {}
        server.on_client_connect(self._watch_layout)
        server.on_client_disconnect(lambda client: self._first_report_s.pop(client.client_id, None))
        gate.update(self.lanes_option, lambda _: self.set_lanes(bool(self.lanes_option.value)))  # shared widgets
        gate.update(self.symmetry.element, self._on_element)

    def _watch_layout(self, client: viser.ClientHandle) -> None:
        client.camera.on_update(lambda camera: self._layout_page(client))

    def _layout_page(self, client: viser.ClientHandle) -> bool:
        """Minimize the plot column on a page whose canvas is narrow (within LAYOUT_DECIDED_S of
        its first camera report; once). True when it did."""
        camera, now = client.camera, time.perf_counter()
        first = self._first_report_s.setdefault(client.client_id, now)
        if now - first > LAYOUT_DECIDED_S or camera.image_height <= 0:
            return False
        if camera.image_width / camera.image_height >= NARROW_CANVAS_ASPECT:
            return False
        self._first_report_s[client.client_id] = -float("inf")  # decided
        minimize_panel_on_page(self.panel, client)
        return True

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
