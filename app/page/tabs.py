"""Main thread (page building): the page's tabs: one builder each, returning a dataclass of its widget handles (the way
viser's URDF example builds its sliders). Builders add widgets only; the view wires the
callbacks. The handles' methods read and write values as the library's types.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import viser

from cpg.paper import GAIT_NAMES, GAITS, HIP_NEURONS, LAYER_LIMITS, Couplings, LayerDrive
from cpg.paper import PULSE_CURVES, PULSE_LIMITS, STRATEGIES, PowerPairPulse
from cpg.transitions import DEFAULT_PULSE
from robots.model import MAPPING_NAMES

from ..protocol import commands as cmd
from ..protocol.settings import Settings
from .assets import gait_icons_html, help_text

LAYER_LABELS = {"rate_per_s": "a", "drive": "f", "sine_gain": "k₁", "sine_rad_per_s": "k₂"}
LAYER_UNITS = {"rate_per_s": " (1/s)", "drive": "", "sine_gain": "", "sine_rad_per_s": " (rad/s)"}
"""Units after a slider's label: f and k1 are dimensionless (eq. driving signals)."""
LAYER_MARKS = {"hip": "ʰ", "knee": "ᵏ"}
"""The paper's superscripts h (hip layer) and k (knee layer): a^h is shown as aʰ."""
LAYER_STEPS = {"rate_per_s": 0.1, "drive": 0.5, "sine_gain": 0.005, "sine_rad_per_s": 0.5}
LAYER_SHOWN_MAX = {"rate_per_s": 40.0, "drive": 120.0, "sine_gain": 1.0, "sine_rad_per_s": 120.0}
"""Slider ends (the server accepts up to cpg.paper.constants.LAYER_LIMITS)."""
PULSE_LABELS = {"gain_ratio": "R_P", "duration_s": "T_P (s)", "rise_fraction": "eta_R", "fall_fraction": "eta_F"}
STRATEGY_TEXT = {cmd.PAPER_STRATEGY: "paper's strategy for this pair", **{s.name: s.label for s in STRATEGIES.values()}}
RUN_ACTIONS = ("play", "pause", "step", "reset")
PERTURB_BUTTONS = {"constant": "constant", "random": "random", "noise 0.008": "noise_large",
                   "noise 0.005": "noise_small"}
"""Button text -> app.protocol.commands.PERTURBATION_KINDS."""
WINDOW_LIMITS = (0.0, 2.0)
"""F(x1) lies in [0, 2] (Appendix C, eq. Function_neuron1)."""


def strategy_key(text: str) -> str:
    """The strategy dropdown's key for its text (a client can send any string)."""
    for key, shown in STRATEGY_TEXT.items():
        if shown == text:
            return key
    raise ValueError(f"strategy = {text!r}: allowed are {', '.join(map(repr, STRATEGY_TEXT.values()))}")


def mapping_key(label: str) -> str:
    return next((k for k, v in cmd.MAPPING_LABELS.items() if v == label), label)


@dataclass
class GaitTab:
    icons: viser.GuiHtmlHandle
    buttons: viser.GuiButtonGroupHandle
    cancel: viser.GuiButtonHandle
    strategy: viser.GuiDropdownHandle
    use_edited: viser.GuiCheckboxHandle
    pair_target: viser.GuiDropdownHandle
    pulse_inputs: dict[str, viser.GuiNumberHandle]
    pulse_neurons: list[viser.GuiCheckboxHandle]
    pulse_curve: viser.GuiDropdownHandle
    window_lo: viser.GuiNumberHandle
    window_hi: viser.GuiNumberHandle
    use_found: viser.GuiButtonHandle
    use_found_note: viser.GuiMarkdownHandle
    """Why "Use the interval found live" is disabled, or the interval it takes (issue 26)."""
    probe_log: viser.GuiMarkdownHandle
    probe_csv: viser.GuiButtonHandle
    probe_store: viser.GuiButtonHandle

    def strategy_choice(self) -> str:
        return strategy_key(self.strategy.value)

    def edited_pulse(self) -> PowerPairPulse:
        """The Power Pair panel's values (validated by cmd.check_pulse)."""
        pulse: dict = {k: float(h.value) for k, h in self.pulse_inputs.items()}
        pulse["neurons"] = [n for n, box in zip(HIP_NEURONS, self.pulse_neurons) if box.value]
        pulse["curve"] = self.pulse_curve.value
        return cmd.check_pulse(pulse)

    def edited_window(self) -> tuple[float, float]:
        return cmd.check_window((float(self.window_lo.value), float(self.window_hi.value)))

    def show_pulse(self, pulse: PowerPairPulse) -> None:
        for k, handle in self.pulse_inputs.items():
            handle.value = float(getattr(pulse, k))
        for n, box in zip(HIP_NEURONS, self.pulse_neurons):
            box.value = n in pulse.neurons

    def show_window(self, window: tuple[float, float]) -> None:
        self.window_lo.value, self.window_hi.value = (float(v) for v in window)


def build_gait_tab(gui: viser.GuiApi, s: Settings) -> GaitTab:
    icons = gui.add_html(gait_icons_html())
    buttons = gui.add_button_group("Target gait", GAIT_NAMES)
    cancel = gui.add_button("Cancel transition", icon=viser.Icon.X,
                            hint="abort a transition waiting for its F(x1) window or a Power Pair pulse in progress")
    strategy = gui.add_dropdown("Strategy", tuple(STRATEGY_TEXT[k] for k in cmd.STRATEGY_CHOICES),
                                initial_value=STRATEGY_TEXT[s.strategy])
    use_edited = gui.add_checkbox("Use edited parameters", False)
    pair_target = gui.add_dropdown("Parameters for target", GAIT_NAMES, initial_value="trot")
    with gui.add_folder("Power Pair (Appendix C)", expand_by_default=False):
        pulse_inputs = {
            k: gui.add_number(PULSE_LABELS[k], 1.0 if k == "gain_ratio" else 0.1, min=lo, max=hi, step=0.001)
            for k, (lo, hi) in PULSE_LIMITS.items()
        }
        pulse_neurons = [gui.add_checkbox(f"stimulate neuron {n}", n in DEFAULT_PULSE.neurons) for n in HIP_NEURONS]
        pulse_curve = gui.add_dropdown(
            "pulse edges", tuple(PULSE_CURVES), initial_value=s.pulse_curve,
            hint="authors: the authors' released code (default); paper_text: Appendix C's "
                 "log10 over one decade. Applies to every Power Pair from now on.",
        )
    with gui.add_folder("Wait interval of F(x1)", expand_by_default=False):
        window_lo = gui.add_number("from", WINDOW_LIMITS[0], min=WINDOW_LIMITS[0], max=WINDOW_LIMITS[1], step=0.001)
        window_hi = gui.add_number("to", WINDOW_LIMITS[1], min=WINDOW_LIMITS[0], max=WINDOW_LIMITS[1], step=0.001)
        use_found = gui.add_button("Use the interval found live", icon=viser.Icon.TARGET,
                                   hint="the best successful interval of the live map (blue band on the F(x1) plot) "
                                        "as the Wait window, with \"Use edited parameters\" ticked; only a finished "
                                        "map of the pair, strategy and parameters in force", disabled=True)
        use_found_note = gui.add_markdown("*no live map for the pair in force yet*")
    with gui.add_folder("Probe log", expand_by_default=True):
        probe_log = gui.add_markdown("No transition commanded from the page yet.")
        probe_csv = gui.add_button("Download probe log CSV", icon=viser.Icon.FILE_SPREADSHEET)
        probe_store = gui.add_button("Download probe log as a trial store", icon=viser.Icon.DATABASE)
    with gui.add_folder("Help", expand_by_default=False):
        gui.add_markdown(help_text("gait"))
    return GaitTab(icons, buttons, cancel, strategy, use_edited, pair_target, pulse_inputs, pulse_neurons,
                   pulse_curve, window_lo, window_hi, use_found, use_found_note, probe_log, probe_csv, probe_store)


def _paper_marks(layer: str, key: str) -> tuple[float, ...]:
    """Unlabelled ticks at the paper's value of each gait (Table "gait parameter"): five
    labels on a 380 px slider overlap; the hint names the gait of each value."""
    return tuple(sorted({float(getattr(getattr(GAITS[name], layer), key)) for name in GAIT_NAMES}))


def _paper_hint(layer: str, key: str) -> str:
    """The slider's hover text: the paper's symbol and its value for each gait."""
    values = ", ".join(f"{name} {float(getattr(getattr(GAITS[name], layer), key)):g}" for name in GAIT_NAMES)
    return f"paper: {LAYER_LABELS[key]}{LAYER_MARKS[layer]} (Table \"gait parameter\"): {values}; ticks mark these values"


def _set_clipped(handle, value: float) -> None:
    v = float(np.clip(value, handle.min, handle.max))
    shown = handle.value
    if not isinstance(shown, (int, float)) or not abs(shown - v) <= 1e-9:  # also after a blank or NaN field
        handle.value = v


@dataclass
class NetworkTab:
    layer_sliders: dict[str, dict[str, viser.GuiSliderHandle]]
    """layer ("hip", "knee") -> LayerDrive field -> slider."""
    coupling_sliders: dict[str, viser.GuiSliderHandle]
    paper_values: viser.GuiButtonHandle

    def layers(self) -> tuple[LayerDrive, LayerDrive]:
        hip, knee = ({k: float(h.value) for k, h in self.layer_sliders[layer].items()} for layer in ("hip", "knee"))
        return cmd.check_layer("hip", hip), cmd.check_layer("knee", knee)

    def couplings(self) -> Couplings:
        return cmd.check_couplings({k: float(h.value) for k, h in self.coupling_sliders.items()})

    def show(self, hip: LayerDrive, knee: LayerDrive, couplings: Couplings) -> None:
        for layer, values in (("hip", hip), ("knee", knee)):
            for k, handle in self.layer_sliders[layer].items():
                _set_clipped(handle, getattr(values, k))
        for k, handle in self.coupling_sliders.items():
            _set_clipped(handle, getattr(couplings, k))


def build_network_tab(gui: viser.GuiApi, s: Settings) -> NetworkTab:
    layer_sliders: dict[str, dict[str, viser.GuiSliderHandle]] = {}
    for layer in ("hip", "knee"):
        values = s.hip if layer == "hip" else s.knee
        with gui.add_folder(f"MLR, {layer} layer"):
            layer_sliders[layer] = {
                k: gui.add_slider(
                    f"{LAYER_LABELS[k]}{LAYER_MARKS[layer]}{LAYER_UNITS[k]}", min=lo if k == "rate_per_s" else 0.0,
                    max=min(hi, LAYER_SHOWN_MAX[k]), step=LAYER_STEPS[k], initial_value=float(getattr(values, k)),
                    marks=_paper_marks(layer, k), hint=_paper_hint(layer, k),
                )
                for k, (lo, hi) in LAYER_LIMITS.items()
            }
    paper = Couplings()
    with gui.add_folder("Couplings"):
        coupling_sliders = {
            k: gui.add_slider(
                k, min=cmd.COUPLING_RANGE[0], max=cmd.COUPLING_RANGE[1], step=0.01,
                initial_value=float(getattr(s.couplings, k)),
                marks=(cmd.COUPLING_RANGE[0], getattr(paper, k), 0.0, cmd.COUPLING_RANGE[1]),
                hint=f"paper: {k} = {getattr(paper, k):g} (Table \"network parameter\"); "
                     "ticks at -1, the paper's value, 0 and 1. To type a value between -1 and 0, type "
                     "it without its 0 (-.8): the field drops the sign of a typed -0",
            )
            for k in cmd.COUPLING_FIELDS
        }
    paper_values = gui.add_button(
        "Reset to paper values", icon=viser.Icon.RESTORE,
        hint="Table 'gait parameter' and the paper's couplings, and the network's state where the paper's run "
             "of the gait stands 10 s after Table 'initial state' (parameters alone can leave another rhythm running)")
    with gui.add_folder("Help", expand_by_default=False):
        gui.add_markdown(help_text("network"))
    return NetworkTab(layer_sliders, coupling_sliders, paper_values)


@dataclass
class RunTab:
    run_buttons: viser.GuiButtonGroupHandle
    speed: viser.GuiSliderHandle
    mapping: viser.GuiDropdownHandle
    perturb: viser.GuiButtonGroupHandle
    auto_reset: viser.GuiCheckboxHandle
    follow: viser.GuiCheckboxHandle
    shadows: viser.GuiCheckboxHandle
    environment: viser.GuiCheckboxHandle
    plot_window: viser.GuiSliderHandle


def build_run_tab(gui: viser.GuiApi, s: Settings) -> RunTab:
    run_buttons = gui.add_button_group("Run", RUN_ACTIONS)
    speed = gui.add_slider("Speed (x real time)", min=cmd.SPEED_LIMITS[0], max=cmd.SPEED_LIMITS[1], step=0.25,
                           initial_value=float(s.speed), marks=((0.25, "0.25"), (1.0, "1"), (4.0, "4")))
    mapping = gui.add_dropdown("Mapping", tuple(cmd.MAPPING_LABELS[m] for m in MAPPING_NAMES),
                               initial_value=cmd.MAPPING_LABELS[s.mapping])
    perturb = gui.add_button_group("Perturb hip neurons", tuple(PERTURB_BUTTONS))
    auto_reset = gui.add_checkbox("Reset automatically after a fall", s.auto_reset)
    follow = gui.add_checkbox("Camera follows the robot", s.follow_camera)
    shadows = gui.add_checkbox("Shadows (slow without a GPU)", s.shadows)
    environment = gui.add_checkbox("Environment lighting (slow without a GPU)", s.environment_light)
    plot_window = gui.add_slider("Plot window (s)", min=cmd.PLOT_WINDOW_LIMITS_S[0], max=cmd.PLOT_WINDOW_LIMITS_S[1],
                                 step=0.5, initial_value=float(s.plot_window_s))
    with gui.add_folder("Help", expand_by_default=False):
        gui.add_markdown(help_text("run"))
    return RunTab(run_buttons, speed, mapping, perturb, auto_reset, follow, shadows, environment, plot_window)


@dataclass
class ExportTab:
    span: viser.GuiNumberHandle
    csv: viser.GuiButtonHandle
    previous_csv: viser.GuiButtonHandle
    settings_json: viser.GuiButtonHandle
    upload: viser.GuiUploadButtonHandle


def build_export_tab(gui: viser.GuiApi, s: Settings) -> ExportTab:
    span = gui.add_number("Last N seconds", float(s.export_s), min=cmd.EXPORT_LIMITS_S[0],
                          max=cmd.EXPORT_LIMITS_S[1], step=1.0)
    csv = gui.add_button("Download CSV", icon=viser.Icon.FILE_SPREADSHEET)
    previous_csv = gui.add_button("Download CSV before the last reset", icon=viser.Icon.HISTORY)
    settings_json = gui.add_button("Download settings JSON", icon=viser.Icon.SETTINGS)
    upload = gui.add_upload_button("Load settings JSON", icon=viser.Icon.UPLOAD, mime_type="application/json")
    with gui.add_folder("Help", expand_by_default=False):
        gui.add_markdown(help_text("export"))
    return ExportTab(span, csv, previous_csv, settings_json, upload)
