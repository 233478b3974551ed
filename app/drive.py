"""The Drive tab (issue 13): steering (a slider and the arrow keys), heading hold, walking
backward, the terrain, the slope reflex and the figure-eight track.

:func:`build_drive_tab` adds the widgets; :class:`DriveControls` wires them: each change puts
a command (app.feature_commands; backward is the named coupling setting sent as the Network
sliders' SetCouplings, so the gamma and delta sliders move), and :meth:`DriveControls.follow`
shows what the loop's readout says is in force: the widgets, the status line, the terrain and
the track in the scene, the couplings on the network cube.

Arrow keys: viser (1.1) receives key presses only as hotkeys of its command palette
(``gui.add_command(hotkey=...)``); left and right step the turn input by TURN_KEY_STEP, up sets
it to 0. viser's own camera controls also react to the arrow keys (they orbit the camera), so a
press steers and turns the view; the palette (Ctrl+K) lists the three commands.
"""

from __future__ import annotations

import math
import threading
from dataclasses import dataclass

import viser

from cpg.constants import NETWORK_SETTINGS
from robots.reflex import REFLEX_SETTINGS
from robots.terrain import TERRAIN_NAMES

from . import feature_commands as fc
from .assets import help_text
from .controls import NetworkControls, Sender
from .readout import Readout
from .scene import NetworkView
from .terrain_view import TerrainView

REFLEX_OFF = "off"
REFLEX_CHOICES = (REFLEX_OFF,) + tuple(REFLEX_SETTINGS)
TRACK_NAME = "figure8"
TURN_STEP = 0.05
TURN_KEY_STEP = 0.25
"""One arrow-key press changes the turn input by this."""
ARROW_KEYS = {"arrowleft": ("Steer left", TURN_KEY_STEP), "arrowright": ("Steer right", -TURN_KEY_STEP),
              "arrowup": ("Steer straight", None)}
"""Hotkey -> (command palette label, turn step; None: turn 0)."""


@dataclass
class DriveTab:
    turn: viser.GuiSliderHandle
    hold: viser.GuiCheckboxHandle
    backward: viser.GuiCheckboxHandle
    terrain: viser.GuiDropdownHandle
    reflex: viser.GuiDropdownHandle
    track: viser.GuiCheckboxHandle
    status: viser.GuiMarkdownHandle


def build_drive_tab(gui: viser.GuiApi) -> DriveTab:
    lo, hi = fc.TURN_RANGE
    turn = gui.add_slider("Turn (+ left)", min=lo, max=hi, step=TURN_STEP, initial_value=0.0,
                          marks=((lo, "right"), (0.0, "0"), (hi, "left")),
                          hint="robots.steering: shortens the inner side's stride; arrow keys left/right step it, up: 0")
    hold = gui.add_checkbox("Hold heading", False, hint="steer back to the heading the robot had when ticked")
    backward = gui.add_checkbox("Walk backward (γ ↔ δ)", False,
                                hint="the named coupling setting 'backward': gamma and delta exchanged (Network tab)")
    terrain = gui.add_dropdown("Terrain", TERRAIN_NAMES, initial_value="flat",
                               hint="a new world on this terrain (robots.terrain); the run starts over")
    reflex = gui.add_dropdown("Slope reflex", REFLEX_CHOICES, initial_value=REFLEX_OFF,
                              hint="thigh torques select walk on a slope, trot on the flat (robots.reflex)")
    track = gui.add_checkbox("Follow the figure-eight", False,
                             hint="pose-based follower (robots.track); the run starts over at the track's start")
    status = gui.add_markdown("**Steering:** off")
    with gui.add_folder("Help", expand_by_default=False):
        gui.add_markdown(help_text("drive"))
    return DriveTab(turn, hold, backward, terrain, reflex, track, status)


def status_markdown(r: Readout) -> str:
    """The tab's status line from the readout's features (names and numbers only)."""
    f = r.features
    text = f"**Steering:** {f.steering} &nbsp; **terrain** {f.terrain}"
    if f.reflex is not None:
        text += f"  \n**Reflex** ({f.reflex}): detects {f.reflex_gait or '-'}, {f.reflex_switches} switches"
    if f.track is not None:
        error = f"{f.mean_path_error_m:.3f} m" if math.isfinite(f.mean_path_error_m) else "-"
        progress = f"{100 * f.track_progress:.0f} %" if math.isfinite(f.track_progress) else "-"
        text += f"  \n**Track** {f.track}: lap {f.laps + 1} at {progress}, mean path error {error}"
    return text


class DriveControls:
    """The Drive tab's callbacks (commands out) and what it shows from the loop's readouts."""

    def __init__(self, gui: viser.GuiApi, tab: DriveTab, sender: Sender, network: NetworkControls,
                 scene: TerrainView, cube: NetworkView, gui_lock: threading.Lock):
        self.tab = tab
        self.sender = sender
        self.network = network
        self.scene = scene
        self.cube = cube
        self._gui_lock = gui_lock
        self.in_force: Readout | None = None
        tab.turn.on_update(lambda e: e.client is not None and self.send_turn())
        tab.hold.on_update(lambda e: e.client is not None and self.send(lambda: fc.SetHeadingHold(tab.hold.value)))
        tab.backward.on_update(lambda e: e.client is not None and self.send_backward())
        tab.terrain.on_update(lambda e: e.client is not None and self.send(lambda: fc.SetTerrain(tab.terrain.value)))
        tab.reflex.on_update(lambda e: e.client is not None and self.send(
            lambda: fc.SetReflex(None if tab.reflex.value == REFLEX_OFF else tab.reflex.value)))
        tab.track.on_update(lambda e: e.client is not None and self.send(
            lambda: fc.SetTrack(TRACK_NAME if tab.track.value else None)))
        for key, (label, step) in ARROW_KEYS.items():
            command = gui.add_command(label, description="turn input of the Drive tab", hotkey=key)
            command.on_trigger(lambda _, step=step: self.steer_by(step))

    def send(self, command_factory) -> bool:
        """Put a command; a rejected one is said on the message line and the widgets show the values in force."""
        if self.sender.put(command_factory):
            return True
        if self.in_force is not None:
            self._show(self.in_force)
        return False

    def send_turn(self) -> bool:
        return self.send(lambda: fc.SetTurn(self.tab.turn.value))

    def steer_by(self, step: float | None) -> None:
        """An arrow key: the turn input stepped (clipped to its range), or 0."""
        lo, hi = fc.TURN_RANGE
        turn = 0.0 if step is None else min(hi, max(lo, float(self.tab.turn.value) + step))
        with self._gui_lock:
            self.tab.turn.value = turn
        self.send_turn()

    def send_backward(self) -> None:
        """The named coupling setting through the Network sliders' command (the sliders move)."""
        self.network.apply_setting("backward" if self.tab.backward.value else "forward")

    def follow(self, r: Readout) -> None:
        """Show the readout's features and couplings unless the page has commands on the way."""
        self.in_force = r
        self.scene.show(r.features.terrain, r.features.terrain_seed, r.features.track)
        self.cube.show_couplings(r.couplings)
        status = status_markdown(r)
        if status != self.tab.status.content:
            self.tab.status.content = status
        if r.taken_s > self.sender.last_put_s and len(self.sender.commands) == 0:
            self._show(r)

    def _show(self, r: Readout) -> None:
        f, t = r.features, self.tab
        values = ((t.turn, f.turn), (t.hold, f.hold_heading), (t.terrain, f.terrain),
                  (t.reflex, f.reflex or REFLEX_OFF), (t.track, f.track is not None),
                  (t.backward, r.couplings == NETWORK_SETTINGS["backward"]))
        with self._gui_lock:
            for handle, value in values:
                if handle.value != value:
                    handle.value = value
