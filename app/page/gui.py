"""Main thread (building), viser's threads (page callbacks), publisher thread (show_pose, show_plots, show_readout): the page: tabs (app.page.tabs), readout and message line, plots (app.view.plots), scene (app.view.scene).

:class:`DashboardView` is what the simulation loop's publisher hands poses, plots and
readouts to. Callbacks run in viser's threads and never touch the simulation: they
validate and put a command (app.protocol.commands); the one question they ask (an export) is
answered by the loop on a Future. Programmatic widget updates (client None) are ignored
by callbacks. Every control that commands the simulation is registered through the Gate
(app.page.roles: a viewer's page is refused and the control put back; the list is in app.page.roles).
"""

from __future__ import annotations

import threading

import viser

from ..protocol import commands as cmd
from ..protocol.settings import Settings
from .assets import arrow_key_guard_html, help_text, page_title_html, titlebar
from .controls import NetworkControls, Sender
from .debounce import Debouncer
from .downloads import Downloads
from .drive import DriveControls, build_drive_tab
from .messages import MessageLine
from .gait_controls import GaitControls
from ..view.layout import READOUT_HEIGHT_PX, fixed_height
from ..view.plot_panel import PlotPanel
from ..protocol.checks import number
from ..protocol.readout import Readout, probe_table, readout_markdown, settings_in_force
from .roles import Gate, Roles
from ..view.scene import SceneView
from .study_view import StudyView
from ..view.terrain_view import TerrainView
from .tabs import (
    PERTURB_BUTTONS,
    STRATEGY_TEXT,
    build_export_tab,
    build_gait_tab,
    build_network_tab,
    build_run_tab,
    mapping_key,
)

MAX_SETTINGS_BYTES = 65_536
"""Largest settings JSON the page may upload (an exported one is about 1 kB)."""


class DashboardView:
    """Builds the GUI and scene on ``server``; callbacks write into ``commands``. ``gate``
    decides who may command (None: every page, app.page.roles.Roles in mode "all")."""

    def __init__(self, server: viser.ViserServer, commands: cmd.Commands, settings: Settings, urdf,
                 gate: Gate | None = None):
        self.server = server
        self.commands = commands
        self.gate = gate if gate is not None else Gate(Roles(server, "all"))
        self.settings = settings.validate()
        s = self.settings
        self._gui_lock = threading.Lock()
        self.debounce = Debouncer()
        self.plot_window_s = s.plot_window_s
        self.last_readout: Readout | None = None
        self.last_intervals = None  # the live map's progress (app.simulation.intervals.MapProgress) last plotted
        server.gui.configure_theme(control_width="large", show_share_button=False, titlebar_content=titlebar())
        self.scene = SceneView(server, urdf, s.shadows, s.environment_light)
        self.scene.follow_camera = s.follow_camera
        gui = server.gui
        self.readout_md = gui.add_markdown(fixed_height("**Gait seen:** -", READOUT_HEIGHT_PX))
        self.sender = Sender(commands, MessageLine(gui.add_markdown(" ")))
        self.message = self.sender.message
        tabs = gui.add_tab_group()
        with tabs.add_tab("Gait", viser.Icon.WALK):
            self.gait_tab = build_gait_tab(gui, s)
            self.study = StudyView(gui, self.sender, self.gate,
                                   lambda: (self.last_gait(), self.gait_tab.pair_target.value))
        with tabs.add_tab("Network", viser.Icon.TOPOLOGY_STAR_3):
            self.network_tab = build_network_tab(gui, s)
        with tabs.add_tab("Run", viser.Icon.PLAYER_PLAY):
            self.run_tab = build_run_tab(gui, s)
        with tabs.add_tab("Drive", viser.Icon.STEERING_WHEEL):
            drive_tab = build_drive_tab(gui)  # issue 13 (app.page.drive)
        with tabs.add_tab("Export", viser.Icon.DOWNLOAD):
            self.export_tab = build_export_tab(gui, s)
        self.panel = PlotPanel(server, self.scene.network, self.run_tab.plot_window, self.gate, help_text("plots"))
        self.plots = self.panel.plots
        self.network = NetworkControls(self.network_tab, self.sender, self.gate, self.debounce, self._gui_lock,
                                       s.hip, s.knee, s.couplings, self.last_gait)
        self.gait = GaitControls(self.gait_tab, self.sender, self.gate, self.debounce, self._gui_lock,
                                 self.last_gait, lambda: self.last_intervals, lambda: self.last_readout)
        self.drive = DriveControls(gui, drive_tab, self.sender, self.gate, self.network, TerrainView(server),
                                   self.scene.network, self._gui_lock)
        self.downloads = Downloads(self.sender, lambda: self.export_tab.span.value, self.settings_json)
        self._wire()
        self.gait.fill_pair_defaults()
        gui.add_html(page_title_html())  # last: no gap above the controls
        gui.add_html(arrow_key_guard_html())  # arrows on a focused widget do not steer (issue 26)

    def _wire(self) -> None:
        g, r, e, gate = self.gait_tab, self.run_tab, self.export_tab, self.gate
        gate.click(r.run_buttons, self._on_run)
        gate.update(r.speed, self._on_speed)
        gate.update(r.mapping, self._from_page(lambda: cmd.SetMapping(mapping_key(r.mapping.value))))
        gate.click(r.perturb,
                   lambda ev: self._put(lambda: cmd.Perturb(PERTURB_BUTTONS.get(ev.target.value, ev.target.value))))
        gate.update(r.auto_reset, self._from_page(lambda: cmd.SetAutoReset(r.auto_reset.value)))
        # view options: viser's widgets are one set for every page, so a viewer's change would be
        # every page's; gated too (app.page.roles). A viewer moves its own camera. Downloads: ungated.
        gate.update(r.follow, lambda _: setattr(self.scene, "follow_camera", bool(r.follow.value)))
        gate.update(r.shadows, self._on_lighting)
        gate.update(r.environment, self._on_lighting)
        gate.update(r.plot_window, self._on_plot_window)
        d = self.downloads
        g.probe_csv.on_click(lambda ev: d.probes(ev, "csv"))
        g.probe_store.on_click(lambda ev: d.probes(ev, "store"))
        e.csv.on_click(lambda ev: d.run_csv(ev, previous=False))
        e.previous_csv.on_click(lambda ev: d.run_csv(ev, previous=True))
        e.settings_json.on_click(d.settings)
        gate.upload(e.upload, self._on_upload)

    # ------------------------------------------------------------ callbacks
    def say(self, text: str) -> None:
        """A message of the page (a rejected input, an export), shown literally."""
        self.sender.say(text)

    def _put(self, command_factory) -> None:
        """Build (validating) and queue a command; a bad value shows as the message."""
        self.sender.put(command_factory)

    def _from_page(self, command_factory):
        """A widget callback that puts a command when the page (not the server) changed it."""
        def callback(event) -> None:
            if event.client is not None:
                self._put(command_factory)
        return callback

    def last_gait(self) -> str:
        """The gait in effect, from the last readout the loop published (never the loop's objects)."""
        return self.last_readout.gait if self.last_readout is not None else self.settings.gait

    def _on_speed(self, event) -> None:
        if event.client is not None:
            self.debounce.call("speed", self._apply_speed)

    def _apply_speed(self) -> None:
        speed = self.run_tab.speed
        if not self.sender.put(lambda: cmd.SetSpeed(speed.value)):  # rejected: the speed in force again
            speed.value = float(self.last_readout.speed if self.last_readout is not None else self.settings.speed)

    def _on_run(self, event) -> None:
        action = event.target.value
        factory = {"play": cmd.Play, "pause": cmd.Pause, "step": cmd.Step, "reset": cmd.Reset}.get(action)
        if factory is None:
            self.say(f"Input rejected: run action {action!r}")
            return
        self._put(factory)

    def _on_lighting(self, event) -> None:
        """Either lighting checkbox: the scene takes both as they stand now."""
        if event.client is not None:
            self.scene.set_lighting(self.run_tab.shadows.value, self.run_tab.environment.value)

    def _on_plot_window(self, event) -> None:
        try:
            self.plot_window_s = number("plot window", self.run_tab.plot_window.value, *cmd.PLOT_WINDOW_LIMITS_S)
        except ValueError as exc:
            self.say(f"Input rejected: {exc}")

    def _on_upload(self, event) -> None:
        uploaded = self.export_tab.upload.value
        if uploaded is None:
            return
        try:
            self.apply_settings_json(uploaded.content)
        except ValueError as exc:
            self.say(f"Settings rejected: {exc}")

    def apply_settings_json(self, content: bytes) -> Settings:
        """Settings uploaded from the page (the JSON "Download settings JSON" gives): parsed
        and validated, then applied as commands and widget values. Only parsed as JSON:
        nothing in it becomes a path or code. Raises ValueError with one line."""
        if len(content) > MAX_SETTINGS_BYTES:
            raise ValueError(f"settings file of {len(content)} bytes: allowed are at most {MAX_SETTINGS_BYTES}")
        try:
            text = bytes(content).decode("utf-8")
        except UnicodeDecodeError:
            raise ValueError("settings file: not UTF-8 text") from None
        s = Settings.from_json(text)
        in_force = settings_in_force(self.view_settings(), self.last_readout or Readout())
        self.sender.put_all((cmd.Reset(s.gait), cmd.SetLayers(s.hip, s.knee), cmd.SetCouplings(s.couplings),
                             cmd.SetSpeed(s.speed), cmd.SetMapping(s.mapping), cmd.SetAutoReset(s.auto_reset),
                             cmd.SetPulseCurve(s.pulse_curve), *s.feature_commands(in_force)))
        g, r = self.gait_tab, self.run_tab
        with self._gui_lock:
            g.strategy.value = STRATEGY_TEXT[s.strategy]
            g.pulse_curve.value = s.pulse_curve
            r.speed.value = float(s.speed)
            r.mapping.value = cmd.MAPPING_LABELS[s.mapping]
            r.auto_reset.value = s.auto_reset
            r.follow.value = self.scene.follow_camera = s.follow_camera
            r.shadows.value, r.environment.value = s.shadows, s.environment_light
            self.scene.set_lighting(s.shadows, s.environment_light)
            r.plot_window.value = self.plot_window_s = float(s.plot_window_s)
            self.export_tab.span.value = float(s.export_s)
            g.use_edited.value = s.pulse is not None or s.window is not None
            if s.pulse is not None:
                g.show_pulse(s.pulse)
            if s.window is not None:
                g.show_window(s.window)
        self.settings = s
        self.say(f"Settings loaded: {s.gait}, mapping {cmd.MAPPING_LABELS[s.mapping]}")
        return s

    def view_settings(self) -> Settings:
        """The settings shown on the page (view options and strategy choices)."""
        g = self.gait_tab
        edited = g.use_edited.value
        return Settings(
            **{**vars(self.settings), "strategy": g.strategy_choice(), "plot_window_s": float(self.plot_window_s),
               "export_s": float(self.export_tab.span.value), "follow_camera": bool(self.scene.follow_camera),
               "shadows": self.scene.lighting[0], "environment_light": self.scene.lighting[1],
               "pulse_curve": g.pulse_curve.value, "pulse": g.edited_pulse() if edited else None,
               "window": g.edited_window() if edited else None})

    def settings_json(self) -> str:
        """The page's settings with the network's as the last readout reported them."""
        readout = self.last_readout if self.last_readout is not None else Readout()
        return settings_in_force(self.view_settings(), readout).to_json()

    # --------------------------------------------------------- from the loop
    def show_pose(self, state, robot_rows) -> None:
        self.scene.show_pose(state, robot_rows)

    def show_plots(self, feed) -> None:
        changed = feed.intervals is not self.last_intervals
        self.last_intervals = feed.intervals
        if changed:
            self.gait.show_found()
        self.panel.show(feed, self.plot_window_s, self.last_readout)

    def show_readout(self, r: Readout) -> None:
        """Readout text, message and (when they changed) the sliders, from a snapshot."""
        self.last_readout = r
        text = fixed_height(readout_markdown(r), READOUT_HEIGHT_PX)  # no readout change moves a button
        if text != self.readout_md.content:  # only what changed goes on the wire
            self.readout_md.content = text
        self.message.show(r.message, r.message_s, r.playing)
        table = probe_table(r.probe_rows)
        if table != self.gait_tab.probe_log.content:
            self.gait_tab.probe_log.content = table
        self.drive.follow(r)
        self.study.follow((r.gait, self.gait_tab.pair_target.value))
        # Sliders follow the network (a transition changes the MLR parameters).
        if self.network.follow(r):
            self.gait.fill_pair_defaults()
        self.gait.show_found()  # the found-interval button for the pair and parameters now in force
        if self.gait_tab.cancel.disabled == r.transition_pending:  # nothing to cancel while idle
            self.gait_tab.cancel.disabled = not r.transition_pending
