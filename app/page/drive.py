"""viser's threads (page callbacks) and the publisher thread (DriveControls.follow, from the readout): the Drive tab (issue 13): steering (a slider and the arrow keys), heading hold, walking
backward, the terrain, the slope reflex and the figure-eight track.

:func:`build_drive_tab` adds the widgets; :class:`DriveControls` wires them: each change puts
a command (app.protocol.feature_commands; backward is the named coupling setting sent as the Network
sliders' SetCouplings, so the gamma and delta sliders move), and :meth:`DriveControls.follow`
shows what the loop's readout says is in force: the widgets, the status line, the terrain and
the track in the scene, the couplings on the network cube.

The steering slider reads as a wheel: its right end steers right. Its value is therefore minus
the turn input of robots.sim.steering (positive: left), which the command and the status line carry.

Arrow keys: viser (1.1) receives key presses only as hotkeys of its command palette
(``gui.add_command(hotkey=...)``); left and right step the steering by TURN_KEY_STEP, up sets
it straight, only while no slider, field, dropdown or tab list has the focus: on a focused one
the keys are its own (app.page.assets.arrow_key_guard_html keeps them from the hotkeys; issue 26).
viser's camera controls also orbit the view on the arrow keys. The palette (Ctrl+K) lists the
three commands.

Every widget of the tab and the three commands go through the Gate (app.page.roles: presenters
only); on a viewer's page the arrow keys still orbit its own camera.
"""

from __future__ import annotations

import math
import threading
from dataclasses import dataclass

import viser

from cpg.paper import NETWORK_SETTINGS
from robots.features import REFLEX_SETTINGS
from robots.model import TERRAIN_NAMES
from robots.features import FOLLOW_MODES

from ..protocol import feature_commands as fc
from .assets import help_text
from cpg.paper import check_choice

from ..protocol.checks import number
from .controls import NetworkControls, Sender
from ..protocol.readout import Readout
from .roles import Gate
from ..view.scene import NetworkView
from ..view.terrain_view import TerrainView

REFLEX_OFF = "off"
REFLEX_CHOICES = (REFLEX_OFF,) + tuple(REFLEX_SETTINGS)
TRACK_NAME = "figure8"
FOLLOW_LABELS = {"pose": "the pose", "camera": "the onboard camera"}
"""The follower choice's labels (robots.features.track.FOLLOW_MODES)."""
assert set(FOLLOW_LABELS) == set(FOLLOW_MODES)
TURN_STEP = 0.05
TURN_KEY_STEP = 0.25
"""One arrow-key press changes the turn input by this."""
ARROW_KEYS = {"arrowleft": ("Steer left", -TURN_KEY_STEP), "arrowright": ("Steer right", TURN_KEY_STEP),
              "arrowup": ("Steer straight", None)}
"""Hotkey -> (command palette label, step of the steering slider (minus the turn input); None: straight)."""


def follow_of(label) -> str:
    """The follower (robots.features.track.FOLLOW_MODES) of the choice's label, checked."""
    modes = {v: k for k, v in FOLLOW_LABELS.items()}
    return modes[check_choice(label, tuple(modes), "follower =")]


def turn_of_steering(value) -> float:
    """The turn input (positive: left) of the steering slider's value (positive: right), checked."""
    return -number("steering", value, *fc.TURN_RANGE)


@dataclass
class DriveTab:
    turn: viser.GuiSliderHandle
    hold: viser.GuiCheckboxHandle
    backward: viser.GuiCheckboxHandle
    terrain: viser.GuiDropdownHandle
    reflex: viser.GuiDropdownHandle
    track: viser.GuiCheckboxHandle
    follow: viser.GuiDropdownHandle
    status: viser.GuiMarkdownHandle

    def inputs(self) -> dict[str, viser.GuiInputHandle]:
        """The widgets that show a value in force, by name."""
        return {"turn": self.turn, "hold": self.hold, "backward": self.backward, "terrain": self.terrain,
                "reflex": self.reflex, "track": self.track, "follow": self.follow}


def build_drive_tab(gui: viser.GuiApi) -> DriveTab:
    lo, hi = fc.TURN_RANGE
    turn = gui.add_slider("Steering", min=lo, max=hi, step=TURN_STEP, initial_value=0.0,
                          marks=((lo, "left"), (0.0, "straight"), (hi, "right")),
                          hint="minus the turn input of robots.sim.steering (shortens the inner side's stride); "
                               "arrow keys, with no slider or field focused (click the 3D view): left, right, up straight")
    hold = gui.add_checkbox("Hold heading", False, hint="steer back to the heading the robot had when ticked")
    backward = gui.add_checkbox("Walk backward (γ ↔ δ)", False,
                                hint="the named coupling setting 'backward': gamma and delta exchanged (Network tab)")
    terrain = gui.add_dropdown("Terrain", TERRAIN_NAMES, initial_value="flat",
                               hint="a new world on this terrain (robots.model.terrain); the run starts over")
    reflex = gui.add_dropdown("Slope reflex", REFLEX_CHOICES, initial_value=REFLEX_OFF,
                              hint="thigh torques select walk on a slope, trot on the flat (robots.features.reflex)")
    track = gui.add_checkbox("Follow the figure-eight", False,
                             hint="the run starts over at the track's start (robots.features.track)")
    follow = gui.add_dropdown("Steered by", tuple(FOLLOW_LABELS.values()), initial_value=FOLLOW_LABELS["pose"],
                              hint="the base pose against the track (pure pursuit), or the onboard camera "
                                   "reading the dark line (robots.features.camera; flat ground: a terrain hides the line)")
    status = gui.add_markdown("**Steering:** off")
    with gui.add_folder("Help", expand_by_default=False):
        gui.add_markdown(help_text("drive"))
    return DriveTab(turn, hold, backward, terrain, reflex, track, follow, status)


def status_markdown(r: Readout) -> str:
    """The tab's status line from the readout's features (names and numbers only)."""
    f = r.features
    text = f"**Steering:** {f.steering} &nbsp; **terrain** {f.terrain}"
    if f.reflex is not None:
        text += f"  \n**Reflex** ({f.reflex}): detects {f.reflex_gait or '-'}, {f.reflex_switches} switches"
    if f.track is not None:
        error = f"{f.mean_path_error_m:.3f} m" if math.isfinite(f.mean_path_error_m) else "-"
        progress = f"{100 * f.track_progress:.0f} %" if math.isfinite(f.track_progress) else "-"
        text += (f"  \n**Track** {f.track} ({f.follow}): lap {f.laps + 1} at {progress}, "
                 f"mean path error {error}")
    return text


class DriveControls:
    """The Drive tab's callbacks (commands out) and what it shows from the loop's readouts.

    Two threads, by viser's design and the loop's: :meth:`send` (and :meth:`steer_by`) run on
    viser's callback threads, where a widget's change arrives; :meth:`follow` runs on the
    publisher thread, where the loop's readout arrives (DashboardView.show_readout). Neither can
    be moved to the other: viser offers no way to run code on a callback thread, and a
    callback must not wait for the next readout to say a rejected value. What they share is
    ``shown`` (each widget's value last shown by the server or sent by the page), ``in_force``
    (the last readout) and the widgets; the lock (``gui_lock``, the page's one lock, also the
    Network and Gait tabs') covers every widget write and every ``shown`` write, so a readout
    never moves a widget between a callback's send and its record in ``shown``.

    A widget the page changed and whose command is not sent yet keeps the page's value: a
    readout moves only the widgets that still show their ``shown`` value (viser sets a
    widget's value before its callback runs, so a readout can come in between), and only a
    readout taken after the page's last command (checked again under the lock)."""

    def __init__(self, gui: viser.GuiApi, tab: DriveTab, sender: Sender, gate: Gate, network: NetworkControls,
                 scene: TerrainView, cube: NetworkView, gui_lock: threading.Lock):
        self.tab = tab
        self.sender = sender
        self.network = network
        self.scene = scene
        self.cube = cube
        self._gui_lock = gui_lock
        self.in_force: Readout | None = None
        self.shown = {name: handle.value for name, handle in tab.inputs().items()}
        gate.update(tab.turn, lambda e: e.client is not None and self.send_turn())
        gate.update(tab.hold, lambda e: e.client is not None and self.send("hold", lambda v: fc.SetHeadingHold(v)))
        gate.update(tab.backward, lambda e: e.client is not None and self.send_backward())
        gate.update(tab.terrain, lambda e: e.client is not None and self.send("terrain", lambda v: fc.SetTerrain(v)))
        gate.update(tab.reflex, lambda e: e.client is not None and self.send(
            "reflex", lambda v: fc.SetReflex(None if v == REFLEX_OFF else v)))
        gate.update(tab.track, lambda e: e.client is not None and self.send(
            "track", lambda v: fc.SetTrack(TRACK_NAME if v else None, follow_of(tab.follow.value))))
        gate.update(tab.follow, lambda e: e.client is not None and self.send(
            "follow", lambda v: fc.SetTrack(TRACK_NAME if tab.track.value else None, follow_of(v))))
        for key, (label, step) in ARROW_KEYS.items():
            command = gui.add_command(label, description="turn input of the Drive tab", hotkey=key)
            gate.trigger(command, lambda _, step=step: self.steer_by(step))

    def send(self, name: str, command_of) -> bool:
        """viser's callback threads: put ``command_of(value)`` for the widget ``name``'s value; a
        rejected one is said on the message line and the widgets show the values in force
        (the last readout's, which the publisher thread gave :meth:`follow`)."""
        value = self.tab.inputs()[name].value
        if self.sender.put(lambda: command_of(value)):
            with self._gui_lock:  # after the put: a readout under the lock sees the put or this record
                self.shown[name] = value
            return True
        if self.in_force is not None:
            self._show(self.in_force, force=True)
        return False

    def send_turn(self) -> bool:
        return self.send("turn", lambda v: fc.SetTurn(turn_of_steering(v)))

    def steer_by(self, step: float | None) -> None:
        """An arrow key: the steering slider stepped (clipped to its range), or straight."""
        lo, hi = fc.TURN_RANGE
        try:
            steering = 0.0 if step is None else min(hi, max(lo, -turn_of_steering(self.tab.turn.value) + step))
        except ValueError:  # a bad value on the slider: from straight
            steering = 0.0
        with self._gui_lock:
            self.tab.turn.value = steering
        self.send_turn()

    def send_backward(self) -> None:
        """The named coupling setting through the Network sliders' command (the sliders move)."""
        backward = bool(self.tab.backward.value)
        with self._gui_lock:
            self.shown["backward"] = backward
        self.network.apply_setting("backward" if backward else "forward")

    def follow(self, r: Readout) -> None:
        """Publisher thread: show the readout's features and couplings unless the page has
        commands on the way (see the class: the widgets are shared with :meth:`send`)."""
        self.in_force = r
        self.scene.show(r.features.terrain, r.features.terrain_seed, r.features.track)
        self.cube.show_couplings(r.couplings)
        status = status_markdown(r)
        if status != self.tab.status.content:
            self.tab.status.content = status
        if r.taken_s > self.sender.last_put_s and len(self.sender.commands) == 0:
            self._show(r)

    def _show(self, r: Readout, force: bool = False) -> None:
        """The widgets at the readout's values; without ``force``, not those the page changed since."""
        f = r.features
        values = {"turn": -f.turn + 0.0, "hold": f.hold_heading, "backward": r.couplings == NETWORK_SETTINGS["backward"],
                  "terrain": f.terrain, "reflex": f.reflex or REFLEX_OFF, "track": f.track is not None,
                  "follow": FOLLOW_LABELS[f.follow]}
        handles = self.tab.inputs()
        with self._gui_lock:
            if not force and r.taken_s <= self.sender.last_put_s:  # a command was put since follow looked
                return
            for name, value in values.items():
                handle = handles[name]
                if not force and handle.value != self.shown[name]:
                    continue  # the page's change, its command on the way
                if handle.value != value:
                    handle.value = value
                self.shown[name] = value
