"""The page: controls (callbacks only put commands), readouts, uPlot plots, the scene view.

:class:`DashboardView` is what the simulation loop hands poses, plots and readouts to.
Callbacks run in viser's threads and never touch the simulation: they validate and
put a command. Programmatic widget updates (client None) are ignored by callbacks.
"""

from __future__ import annotations

import base64
import html
import math
import threading
import time
from dataclasses import asdict
from pathlib import Path

import numpy as np
import viser
from viser.theme import TitlebarConfig, TitlebarImage

from cpg.constants import (
    GAIT_NAMES,
    GAIT_SYMMETRIES,
    HIP_NEURONS,
    GAITS,
    LAYER_LIMITS,
    Couplings,
)
from cpg.strategies import (
    PULSE_STRATEGIES,
    WAITING_STRATEGIES,
    PULSE_CURVES,
    PULSE_LIMITS,
    STRATEGY_LABELS,
)
from cpg.plans import DEFAULT_PULSE, plan_for

from . import commands as cmd
from .loop import MESSAGE_HOLD_S
from .camera import FollowCamera
from .plots import LivePlots
from .scene import FootTrails, NetworkView, RobotView, add_ground, configure_lighting

STATIC_DIR = Path(__file__).resolve().parent.parent / "static"
JOINT_EPS_RAD = 2e-4
"""A joint rotation is resent only when its angle moved by more than this."""
BASE_EPS_M = 2e-4
LAYER_LABELS = {"rate_per_s": "a", "drive": "f", "sine_gain": "k₁", "sine_rad_per_s": "k₂"}
LAYER_MARKS = {"hip": "ʰ", "knee": "ᵏ"}
"""The paper's superscripts h (hip layer) and k (knee layer): a^h is shown as aʰ."""
LAYER_STEPS = {"rate_per_s": 0.1, "drive": 0.5, "sine_gain": 0.005, "sine_rad_per_s": 0.5}
PULSE_LABELS = {"gain_ratio": "R_P", "duration_s": "T_P (s)", "rise_fraction": "eta_R", "fall_fraction": "eta_F"}
STRATEGY_TEXT = {cmd.PAPER_STRATEGY: "paper's strategy for this pair", **STRATEGY_LABELS}
TRAIL_S = 1.0
MAX_SETTINGS_BYTES = 65_536
"""Largest settings JSON the page may upload (an exported one is about 1 kB)."""
def help_text(name: str) -> str:
    """A help page of static/help (fixed names only; nothing from the page becomes a path)."""
    if name not in ("gait", "network", "run", "plots", "export"):
        raise ValueError(f"help page {name!r}: unknown")
    return (STATIC_DIR / "help" / f"{name}.md").read_text(encoding="utf-8")


def icon_data_url(name: str) -> str:
    """A PNG of static/icons (drawn by static/make_icons.py) as a data: URL (fixed names only)."""
    if name != "logo" and name not in GAIT_NAMES:
        raise ValueError(f"icon {name!r}: allowed are logo, {', '.join(GAIT_NAMES)}")
    file = "logo.png" if name == "logo" else f"gait_{name}.png"
    data = (STATIC_DIR / "icons" / file).read_bytes()
    return "data:image/png;base64," + base64.b64encode(data).decode("ascii")


def titlebar() -> TitlebarConfig:
    """The titlebar: the logo (the network cube of Fig. "8neuron"), no buttons."""
    image = TitlebarImage(image_url_light=icon_data_url("logo"), image_url_dark=None,
                          image_alt="cpg8: the eight-neuron network", href=None)
    return TitlebarConfig(buttons=None, image=image)


def gait_icons_html() -> str:
    """The five gaits' footfall icons (static/icons/gait_*.png) in one row, laid out like a
    labelled viser input so each icon stands above its button of "Target gait"."""
    figures = []
    for name in GAIT_NAMES:
        lags = ", ".join(f"{v:g}" for v in GAIT_SYMMETRIES[name].lags)
        tip = html.escape(f"{name}: stance of LF, RF, LH, RH over one cycle; "
                          f"phase lags of hip neurons 2, 3, 4 behind 1: {lags}")
        figures.append(f'<div style="flex:1 1 0;min-width:0;text-align:center" title="{tip}">'
                       f'<img src="{icon_data_url(name)}" alt="{name} footfalls" '
                       'style="width:100%;max-width:72px;vertical-align:middle"></div>')
    # Label column as viser's LabeledInput (7.25em, padding xs), inputs beside it (gap 0.375em).
    return (
        '<div style="display:flex;align-items:center;padding:0 var(--mantine-spacing-xs) 0.375em">'
        '<div style="width:7.25em;flex-shrink:0;padding-right:var(--mantine-spacing-xs);box-sizing:border-box;'
        'color:var(--mantine-color-dimmed);line-height:1.2">'
        '<div style="font-size:0.875em">Footfalls</div>'
        '<div style="font-size:0.7em">rows LF RF LH RH, one cycle</div></div>'
        '<div style="display:flex;gap:0.375em;flex:1;min-width:0">' + "".join(figures)
        + "</div></div>"
    )


class DashboardView:
    """Builds the GUI and scene on ``server``; callbacks write into ``commands``."""

    def __init__(self, server: viser.ViserServer, commands: cmd.Commands, settings: cmd.Settings, urdf):
        self.server = server
        self.commands = commands
        self.settings = settings.validate()
        self.loop = None  # set by the Dashboard once the loop exists (for export)
        self._gui_lock = threading.Lock()
        self.follow_camera = self.settings.follow_camera
        self.plot_window_s = self.settings.plot_window_s
        self.last_readout = None
        server.gui.configure_theme(control_width="large", show_share_button=False, titlebar_content=titlebar())
        server.scene.set_up_direction("+z")
        self.shadows_on = self.settings.shadows
        self.environment_on = self.settings.environment_light
        configure_lighting(server, self.shadows_on, self.environment_on)
        add_ground(server)
        self.robot = RobotView(server, urdf)
        self.network = NetworkView(server)
        self.trails = FootTrails(server)
        self._last_base = None
        self._last_joints = None
        self._last_trail = 0.0
        self._build_gui()
        self.camera = FollowCamera(server)

    # ------------------------------------------------------------------ GUI
    def _build_gui(self) -> None:
        gui = self.server.gui
        s = self.settings
        self.readout_md = gui.add_markdown("**Gait seen:** -")
        self.message_md = gui.add_markdown(" ")
        self._page_message = self._loop_message = ("", -math.inf)
        self._message_lock = threading.Lock()
        tabs = gui.add_tab_group()

        # -- Gait tab
        with tabs.add_tab("Gait", viser.Icon.WALK):
            self.gait_icons = gui.add_html(gait_icons_html())
            self.gait_buttons = gui.add_button_group("Target gait", GAIT_NAMES)
            self.gait_buttons.on_click(self._on_gait)
            self.strategy = gui.add_dropdown(
                "Strategy", tuple(STRATEGY_TEXT[k] for k in cmd.STRATEGY_CHOICES),
                initial_value=STRATEGY_TEXT[s.strategy],
            )
            self.use_edited = gui.add_checkbox("Use edited parameters", False)
            self.pair_target = gui.add_dropdown("Parameters for target", GAIT_NAMES, initial_value="trot")
            self.pair_target.on_update(lambda e: self._fill_pair_defaults(force=True))
            with gui.add_folder("Power Pair (Appendix C)", expand_by_default=False):
                self.pulse_inputs = {
                    k: gui.add_number(PULSE_LABELS[k], 1.0 if k == "gain_ratio" else 0.1,
                                      min=lo, max=hi, step=0.001)
                    for k, (lo, hi) in PULSE_LIMITS.items()
                }
                self.pulse_neurons = [gui.add_checkbox(f"stimulate neuron {n}", n in DEFAULT_PULSE.neurons)
                                      for n in HIP_NEURONS]
                self.pulse_curve = gui.add_dropdown(
                    "pulse edges", tuple(PULSE_CURVES), initial_value=s.pulse_curve,
                    hint="authors: the authors' released code (default); paper_text: Appendix C's "
                         "log10 over one decade. Applies to every Power Pair from now on.",
                )
                self.pulse_curve.on_update(lambda _: self._put(lambda: cmd.SetPulseCurve(self.pulse_curve.value)))
            with gui.add_folder("Wait interval of F(x1)", expand_by_default=False):
                self.window_lo = gui.add_number("from", 0.0, min=0.0, max=2.0, step=0.001)
                self.window_hi = gui.add_number("to", 2.0, min=0.0, max=2.0, step=0.001)
            with gui.add_folder("Help", expand_by_default=False):
                gui.add_markdown(help_text("gait"))

        # -- Network tab
        with tabs.add_tab("Network", viser.Icon.TOPOLOGY_STAR_3):
            self.layer_sliders: dict[str, dict[str, viser.GuiSliderHandle]] = {}
            for layer in ("hip", "knee"):
                with gui.add_folder(f"MLR, {layer} layer"):
                    values = getattr(s, layer)
                    self.layer_sliders[layer] = {}
                    for k, (lo, hi) in LAYER_LIMITS.items():
                        hi_shown = min(hi, {"rate_per_s": 40.0, "drive": 120.0, "sine_gain": 1.0,
                                            "sine_rad_per_s": 120.0}[k])
                        slider = gui.add_slider(
                            f"{LAYER_LABELS[k]}{LAYER_MARKS[layer]}", min=lo if k == "rate_per_s" else 0.0,
                            max=hi_shown, step=LAYER_STEPS[k], initial_value=float(values[k]),
                            marks=self._paper_marks(layer, k), hint=self._paper_hint(layer, k),
                        )
                        slider.on_update(self._on_layers)
                        self.layer_sliders[layer][k] = slider
            with gui.add_folder("Couplings"):
                paper = Couplings()
                self.coupling_sliders = {}
                for k in cmd.COUPLING_FIELDS:
                    slider = gui.add_slider(
                        k, min=-1.0, max=1.0, step=0.01, initial_value=float(s.couplings[k]),
                        marks=(-1.0, getattr(paper, k), 0.0, 1.0),
                        hint=f"paper: {k} = {getattr(paper, k):g} (Table \"network parameter\"); "
                             "ticks at -1, the paper's value, 0 and 1",
                    )
                    slider.on_update(self._on_couplings)
                    self.coupling_sliders[k] = slider
            gui.add_button("Reset to paper values", icon=viser.Icon.RESTORE).on_click(self._on_paper_values)
            with gui.add_folder("Help", expand_by_default=False):
                gui.add_markdown(help_text("network"))

        # -- Run tab
        with tabs.add_tab("Run", viser.Icon.PLAYER_PLAY):
            self.run_buttons = gui.add_button_group("Run", ("play", "pause", "step", "reset"))
            self.run_buttons.on_click(self._on_run)
            self.speed = gui.add_slider("Speed (x real time)", min=0.25, max=4.0, step=0.25,
                                        initial_value=float(s.speed), marks=((0.25, "0.25"), (1.0, "1"), (4.0, "4")))
            self.speed.on_update(self._on_speed)
            self.mapping = gui.add_dropdown("Mapping", tuple(cmd.MAPPING_LABELS[m] for m in cmd.MAPPINGS),
                                            initial_value=cmd.MAPPING_LABELS[s.mapping])
            self.mapping.on_update(self._on_mapping)
            self.perturb = gui.add_button_group("Perturb hip neurons", ("constant", "random", "noise 0.008", "noise 0.005"))
            self.perturb.on_click(self._on_perturb)
            self.auto_reset = gui.add_checkbox("Reset automatically after a fall", s.auto_reset)
            self.auto_reset.on_update(self._on_auto_reset)
            self.follow = gui.add_checkbox("Camera follows the robot", s.follow_camera)
            self.follow.on_update(self._on_follow)
            self.shadows = gui.add_checkbox("Shadows (slow without a GPU)", s.shadows)
            self.shadows.on_update(self._on_lighting)
            self.environment = gui.add_checkbox("Environment lighting (slow without a GPU)", s.environment_light)
            self.environment.on_update(self._on_lighting)
            self.window_slider = gui.add_slider("Plot window (s)", min=1.0, max=20.0, step=0.5,
                                                initial_value=float(s.plot_window_s))
            self.window_slider.on_update(self._on_plot_window)
            with gui.add_folder("Help", expand_by_default=False):
                gui.add_markdown(help_text("run"))

        # -- Export tab
        with tabs.add_tab("Export", viser.Icon.DOWNLOAD):
            self.export_span = gui.add_number("Last N seconds", float(s.export_s), min=1.0, max=120.0, step=1.0)
            gui.add_button("Download CSV", icon=viser.Icon.FILE_SPREADSHEET).on_click(self._on_export_csv)
            gui.add_button("Download CSV before the last reset", icon=viser.Icon.HISTORY).on_click(
                self._on_export_previous)
            gui.add_button("Download settings JSON", icon=viser.Icon.SETTINGS).on_click(self._on_export_json)
            self.upload = gui.add_upload_button("Load settings JSON", icon=viser.Icon.UPLOAD,
                                                mime_type="application/json")
            self.upload.on_upload(self._on_upload)
            with gui.add_folder("Help", expand_by_default=False):
                gui.add_markdown(help_text("export"))

        # -- Plots: a panel of their own, docked left of the scene
        self.plot_panel = gui.add_panel()
        with self.plot_panel.add_tab("Live plots", viser.Icon.CHART_LINE):
            self.plots = LivePlots(self.server)
            with gui.add_folder("Help", expand_by_default=False):
                gui.add_markdown(help_text("plots"))
        self.plot_panel.dock_left()
        self.plot_panel.set_width(380)
        self._layers_shown = self._slider_layers()
        self._couplings_shown = self._slider_couplings()
        self._fill_pair_defaults()

    @staticmethod
    def _paper_marks(layer: str, key: str):
        """Unlabelled ticks at the paper's value of each gait (Table "gait parameter"): five
        labels on a 380 px slider overlap; the hint names the gait of each value."""
        return tuple(sorted({float(getattr(getattr(GAITS[name], layer), key)) for name in GAIT_NAMES}))

    @staticmethod
    def _paper_hint(layer: str, key: str) -> str:
        """The slider's hover text: the paper's symbol and its value for each gait."""
        values = ", ".join(f"{name} {float(getattr(getattr(GAITS[name], layer), key)):g}" for name in GAIT_NAMES)
        return f"paper: {LAYER_LABELS[key]}{LAYER_MARKS[layer]} (Table \"gait parameter\"): {values}; ticks mark these values"

    # ------------------------------------------------------------- messages
    def say(self, text: str) -> None:
        """A message of the page (a rejected input, an export): shown now, for MESSAGE_HOLD_S."""
        with self._message_lock:
            self._page_message = (text, time.perf_counter())
        self._show_message()

    def _show_message(self, loop_text: str = "", loop_s: float = -math.inf) -> None:
        """The newer of the page's and the loop's messages, until it is MESSAGE_HOLD_S old."""
        with self._message_lock:  # viser's callback threads and the publisher thread
            if loop_text:
                self._loop_message = (loop_text, loop_s)
            text, since = max(self._page_message, self._loop_message, key=lambda m: m[1])
            if time.perf_counter() - since > MESSAGE_HOLD_S:
                text = ""
            content = f"**{text}**" if text else " "
            if content != self.message_md.content:
                self.message_md.content = content

    # ------------------------------------------------------------ callbacks
    def _put(self, command_factory) -> None:
        """Build (validating) and queue a command; a bad value shows as the message."""
        try:
            self.commands.put(command_factory())
        except (ValueError, TypeError) as exc:
            self.say(f"Input rejected: {exc}")

    def _on_gait(self, event) -> None:
        target = event.target.value
        self._put(lambda: self._transition_command(target))

    def _strategy_choice(self) -> str:
        """The strategy dropdown's key, checked again on the server (a client can send any string)."""
        for key, text in STRATEGY_TEXT.items():
            if text == self.strategy.value:
                return key
        raise ValueError(f"strategy = {self.strategy.value!r}: allowed are {', '.join(map(repr, STRATEGY_TEXT.values()))}")

    def _transition_command(self, target: str) -> cmd.Transition:
        choice = self._strategy_choice()
        strategy = None if choice == cmd.PAPER_STRATEGY else choice
        if not self.use_edited.value:
            return cmd.Transition(target, strategy)
        if strategy is None:
            strategy = self._paper_strategy(target)
        pulse = self._edited_pulse() if strategy in PULSE_STRATEGIES else None
        window = self._edited_window() if strategy in WAITING_STRATEGIES else None
        return cmd.Transition(target, strategy, pulse, window)

    def _edited_pulse(self) -> dict:
        """The Power Pair panel's values as a pulse mapping (validated again by cmd.check_pulse)."""
        pulse: dict = {k: float(h.value) for k, h in self.pulse_inputs.items()}
        pulse["neurons"] = [n for n, box in zip(HIP_NEURONS, self.pulse_neurons) if box.value]
        pulse["curve"] = self.pulse_curve.value
        return pulse

    def _edited_window(self) -> tuple[float, float]:
        return (float(self.window_lo.value), float(self.window_hi.value))

    def _paper_strategy(self, target: str) -> str | None:
        current = self.last_gait()
        if current == target:
            return None
        return plan_for(current, target).strategy

    def last_gait(self) -> str:
        """The gait in effect, from the last readout the loop published (never the loop's objects)."""
        return self.last_readout.gait if self.last_readout is not None else self.settings.gait

    def _fill_pair_defaults(self, force: bool = False) -> None:
        """Fill pulse and window fields with Appendix C's values for (current gait, chosen target).

        Not while "Use edited parameters" is ticked (the user's values stay), unless
        ``force`` (the user chose another pair for the fields).
        """
        with self._gui_lock:  # an uploaded settings file may be ticking "Use edited" now
            source, target = self.last_gait(), self.pair_target.value
            if source == target or (self.use_edited.value and not force):
                return
            try:
                pp = plan_for(source, target, "wait_power_pair", window=plan_for(source, target).window or (0.0, 2.0))
            except ValueError:
                return
            for k, handle in self.pulse_inputs.items():
                handle.value = float(getattr(pp.pulse, k))
            for n, box in zip(HIP_NEURONS, self.pulse_neurons):
                box.value = n in pp.pulse.neurons
            self.window_lo.value, self.window_hi.value = (float(v) for v in pp.window)

    def _slider_layers(self) -> tuple[dict, dict]:
        return tuple({k: float(h.value) for k, h in self.layer_sliders[layer].items()} for layer in ("hip", "knee"))

    def _slider_couplings(self) -> dict:
        return {k: float(h.value) for k, h in self.coupling_sliders.items()}

    def _on_layers(self, event) -> None:
        if event.client is None:
            return
        hip, knee = self._slider_layers()
        self._layers_shown = (hip, knee)
        self._put(lambda: cmd.SetLayers(hip, knee))

    def _on_couplings(self, event) -> None:
        if event.client is None:
            return
        values = self._slider_couplings()
        self._couplings_shown = values
        self._put(lambda: cmd.SetCouplings(values))

    def _on_paper_values(self, event) -> None:
        gait = self.last_gait()
        hip, knee = asdict(GAITS[gait].hip), asdict(GAITS[gait].knee)
        self._set_sliders(hip, knee, asdict(Couplings()))
        self._put(lambda: cmd.SetLayers(hip, knee))
        self._put(lambda: cmd.SetCouplings(Couplings()))

    def _set_sliders(self, hip: dict, knee: dict, couplings: dict | None) -> None:
        with self._gui_lock:
            for layer, values in (("hip", hip), ("knee", knee)):
                for k, handle in self.layer_sliders[layer].items():
                    v = float(np.clip(values[k], handle.min, handle.max))
                    if abs(handle.value - v) > 1e-9:
                        handle.value = v
            self._layers_shown = (dict(hip), dict(knee))
            if couplings is not None:
                for k, handle in self.coupling_sliders.items():
                    v = float(np.clip(couplings[k], handle.min, handle.max))
                    if abs(handle.value - v) > 1e-9:
                        handle.value = v
                self._couplings_shown = dict(couplings)

    def _on_run(self, event) -> None:
        action = event.target.value
        factory = {"play": cmd.Play, "pause": cmd.Pause, "step": cmd.Step, "reset": cmd.Reset}.get(action)
        if factory is None:
            self.say(f"Input rejected: run action {action!r}")
            return
        self._put(factory)

    def _on_speed(self, event) -> None:
        if event.client is None:
            return
        value = self.speed.value
        self._put(lambda: cmd.SetSpeed(value))

    def _on_mapping(self, event) -> None:
        if event.client is None:
            return
        label = self.mapping.value
        name = next((k for k, v in cmd.MAPPING_LABELS.items() if v == label), label)
        self._put(lambda: cmd.SetMapping(name))

    def _on_perturb(self, event) -> None:
        kind = {"constant": "constant", "random": "random", "noise 0.008": "noise_large",
                "noise 0.005": "noise_small"}.get(event.target.value, event.target.value)
        self._put(lambda: cmd.Perturb(kind))

    def _on_auto_reset(self, event) -> None:
        if event.client is None:
            return
        value = self.auto_reset.value
        self._put(lambda: cmd.SetAutoReset(value))

    def _on_follow(self, event) -> None:
        self.follow_camera = bool(self.follow.value)

    def _on_lighting(self, event) -> None:
        """Either lighting checkbox: the scene takes both as they stand now."""
        if event.client is None:
            return
        self.shadows_on, self.environment_on = bool(self.shadows.value), bool(self.environment.value)
        configure_lighting(self.server, self.shadows_on, self.environment_on)

    def _on_plot_window(self, event) -> None:
        try:
            self.plot_window_s = cmd._number("plot window", self.window_slider.value, *cmd.PLOT_WINDOW_LIMITS_S)
        except ValueError as exc:
            self.say(f"Input rejected: {exc}")

    def _on_export_csv(self, event) -> None:
        if event.client is None or self.loop is None:
            return
        try:
            text = self.loop.export_csv(self.export_span.value)
        except ValueError as exc:
            self.say(f"Input rejected: {exc}")
            return
        event.client.send_file_download(f"cpg8-trace-{time.strftime('%Y%m%d-%H%M%S')}.csv", text.encode(), save_immediately=True)

    def _on_export_previous(self, event) -> None:
        if event.client is None or self.loop is None:
            return
        try:
            text = self.loop.export_csv(self.export_span.value, previous=True)
        except ValueError as exc:
            self.say(f"Cannot export: {exc}")
            return
        event.client.send_file_download(f"cpg8-before-reset-{time.strftime('%Y%m%d-%H%M%S')}.csv", text.encode(), save_immediately=True)

    def _on_upload(self, event) -> None:
        uploaded = self.upload.value
        if uploaded is None:
            return
        try:
            self.apply_settings_json(uploaded.content)
        except ValueError as exc:
            self.say(f"Settings rejected: {exc}")

    def apply_settings_json(self, content: bytes) -> cmd.Settings:
        """Settings uploaded from the page (the JSON "Download settings JSON" gives): parsed
        and validated, then applied as commands and widget values. Only parsed as JSON:
        nothing in it becomes a path or code. Raises ValueError with one line."""
        if len(content) > MAX_SETTINGS_BYTES:
            raise ValueError(f"settings file of {len(content)} bytes: allowed are at most {MAX_SETTINGS_BYTES}")
        try:
            text = bytes(content).decode("utf-8")
        except UnicodeDecodeError:
            raise ValueError("settings file: not UTF-8 text") from None
        s = cmd.Settings.from_json(text)
        commands = [cmd.Reset(s.gait), cmd.SetLayers(s.hip, s.knee), cmd.SetCouplings(s.couplings),
                    cmd.SetSpeed(s.speed), cmd.SetMapping(s.mapping), cmd.SetAutoReset(s.auto_reset),
                    cmd.SetPulseCurve(s.pulse_curve)]
        for command in commands:
            self.commands.put(command)
        with self._gui_lock:
            self.strategy.value = STRATEGY_TEXT[s.strategy]
            self.pulse_curve.value = s.pulse_curve
            self.speed.value = float(s.speed)
            self.mapping.value = cmd.MAPPING_LABELS[s.mapping]
            self.auto_reset.value = s.auto_reset
            self.follow.value = s.follow_camera
            self.follow_camera = s.follow_camera
            self.shadows.value = s.shadows
            self.environment.value = s.environment_light
            if (s.shadows, s.environment_light) != (self.shadows_on, self.environment_on):
                self.shadows_on, self.environment_on = s.shadows, s.environment_light
                configure_lighting(self.server, s.shadows, s.environment_light)
            self.window_slider.value = float(s.plot_window_s)
            self.plot_window_s = float(s.plot_window_s)
            self.export_span.value = float(s.export_s)
            self.use_edited.value = s.pulse is not None or s.window is not None
            if s.pulse is not None:
                for k, handle in self.pulse_inputs.items():
                    handle.value = float(s.pulse[k])
                for n, box in zip(HIP_NEURONS, self.pulse_neurons):
                    box.value = n in s.pulse["neurons"]
            if s.window is not None:
                self.window_lo.value, self.window_hi.value = (float(v) for v in s.window)
        self.settings = s
        self.say(f"Settings loaded: {s.gait}, mapping {cmd.MAPPING_LABELS[s.mapping]}")
        return s

    def view_settings(self) -> cmd.Settings:
        """The settings shown on the page (view options and strategy choices)."""
        s = cmd.Settings(**asdict(self.settings))
        choice = self._strategy_choice()
        s.strategy = choice
        s.plot_window_s = float(self.plot_window_s)
        s.export_s = float(self.export_span.value)
        s.follow_camera = bool(self.follow_camera)
        s.shadows = bool(self.shadows_on)
        s.environment_light = bool(self.environment_on)
        s.pulse_curve = self.pulse_curve.value
        if self.use_edited.value:
            s.pulse = self._edited_pulse()
            s.window = list(self._edited_window())
        return s

    def settings_json(self) -> str:
        base = self.view_settings()
        if self.loop is not None:
            base = self.loop.current_settings(base)
        return base.to_json()

    def _on_export_json(self, event) -> None:
        if event.client is None:
            return
        try:
            text = self.settings_json()
        except ValueError as exc:
            self.say(f"Cannot export settings: {exc}")
            return
        event.client.send_file_download("cpg8-settings.json", text.encode(), save_immediately=True)

    # --------------------------------------------------------- from the loop
    def show_pose(self, state, robot_rows) -> None:
        """Push what changed since the last push: base, moved joints, neuron spheres."""
        base = np.concatenate([np.asarray(state.base_position_m, float), np.asarray(state.base_quat_xyzw, float)])
        joints = np.array([state.joint_angles_rad[n] for n in self.robot.joint_names], float)
        self.camera.note_time(state.t_s)
        with self.server.atomic():
            if self._last_base is None or np.abs(base - self._last_base).max() > BASE_EPS_M:
                self.robot.set_base(state.base_position_m, state.base_quat_xyzw)
                self.network.follow(state.base_position_m)
                self._last_base = base
            if self._last_joints is None:
                self.robot.set_joints(state.joint_angles_rad)
                self._last_joints = joints
            else:
                moved = np.abs(joints - self._last_joints) > JOINT_EPS_RAD
                if np.any(moved):
                    self.robot.set_joints_subset(joints, moved)
                    self._last_joints = np.where(moved, joints, self._last_joints)
            self.network.set_potentials(state.neuron_x)
        now = time.perf_counter()
        if now - self._last_trail > 0.2:
            self._last_trail = now
            rows = robot_rows.last(TRAIL_S)
            if len(rows) > 2:
                feet = rows[::2, 8:20].reshape(-1, 4, 3)
                self.trails.set_paths(feet)
        if self.follow_camera:
            self.camera.follow(state.base_position_m)

    def show_plots(self, network_rows, robot_rows, marks) -> None:
        fallback = self._chosen_window() if marks.window is None else (0.0, 0.0)
        self.plots.show(network_rows, robot_rows, marks, self.plot_window_s, fallback)

    def _chosen_window(self) -> tuple[float, float]:
        """Successful interval of the pair (current gait -> "Parameters for target") when no
        transition was commanded yet; (0, 0) draws no band (pairs without one)."""
        try:
            source, target = self.last_gait(), self.pair_target.value
            window = plan_for(source, target).window if source != target else None
        except ValueError:
            window = None
        return tuple(window) if window is not None else (0.0, 0.0)

    def show_readout(self, r) -> None:
        """Readout text, message and (when they changed) the sliders, from a snapshot."""
        self.last_readout = r
        lags = ", ".join(f"{v:.2f}" for v in r.lags) if r.lags and all(math.isfinite(v) for v in r.lags) else "-"
        period = f"{r.period_s:.3f} s" if math.isfinite(r.period_s) else "-"

        def num(v, fmt):
            return format(v, fmt) if math.isfinite(v) else "-"

        rtf = num(r.rtf, ".2f")
        lag = f" (lag {r.lag_s * 1000.0:.0f} ms)" if math.isfinite(r.lag_s) else ""
        state = "playing" if r.playing else "paused"
        text = (
            f"**Gait seen:** {r.reading} &nbsp; (lags {lags}; period {period})  \n"
            f"**Symmetry:** {r.symmetry}  \n"
            f"**Command:** {r.gait_command} &nbsp; **Transition:** {r.transition}  \n"
            f"**Speed** {num(r.forward_speed_m_per_s, '.2f')} m/s &nbsp; **height** {num(r.height_m, '.3f')} m"
            f" &nbsp; **roll** {num(math.degrees(r.roll_rad) if math.isfinite(r.roll_rad) else math.nan, '.1f')}°"
            f" &nbsp; **pitch** {num(math.degrees(r.pitch_rad) if math.isfinite(r.pitch_rad) else math.nan, '.1f')}°  \n"
            f"**t** = {r.t_s:.2f} s &nbsp; {state} at {r.speed:g}x &nbsp; **RTF** {rtf}{lag}"
            f" &nbsp; mapping {cmd.MAPPING_LABELS.get(r.mapping, r.mapping)}"
        )
        if text != self.readout_md.content:  # only what changed goes on the wire
            self.readout_md.content = text
        self._show_message(r.message, r.message_s)
        # Sliders follow the network (a transition changes the MLR parameters).
        hip, knee, couplings = r.hip, r.knee, r.couplings
        if hip and knee and couplings and len(self.commands) == 0 and ((hip, knee) != self._layers_shown or couplings != self._couplings_shown):
            self._set_sliders(hip, knee, couplings)
            self._fill_pair_defaults()
