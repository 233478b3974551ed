"""viser's threads (page callbacks) and the publisher thread (NetworkControls.follow, from the readout): controllers of the page: how commands leave it (:class:`Sender`) and the Network tab's
sliders (:class:`NetworkControls`), which apply what the user settled on and otherwise
follow the network the loop reports."""

from __future__ import annotations

import math
import threading
import time
from typing import Callable

from cpg.paper import GAITS, Couplings, LayerDrive, check_network_setting

from ..protocol import commands as cmd
from .debounce import Debouncer
from .messages import MessageLine
from ..protocol.readout import Readout
from .roles import Gate
from .tabs import NetworkTab


class Sender:
    """Builds (validating) and queues the page's commands; a rejected one is said on the page."""

    def __init__(self, commands: cmd.Commands, message: MessageLine):
        self.commands = commands
        self.message = message
        self.last_put_s = -math.inf
        """perf_counter time of the last command put (a readout taken before it is stale)."""

    def say(self, text: str) -> None:
        """A message of the page (a rejected input, an export), shown literally."""
        self.message.say(text)

    def put(self, command_factory) -> bool:
        try:
            command = command_factory()
            self.commands.put(command)
        except (ValueError, TypeError) as exc:
            self.say(f"Input rejected: {exc}")
            return False
        self.last_put_s = time.perf_counter()
        return True

    def put_all(self, commands) -> None:
        """Commands already built and validated (an uploaded settings file)."""
        for command in commands:
            self.commands.put(command)
        self.last_put_s = time.perf_counter()


class NetworkControls:
    """MLR and coupling sliders: debounced commands, the values in force shown again after
    a rejected one, and the network's values shown when a transition changes them. Every
    slider and the paper-values button go through ``gate`` (app.page.roles: presenters only)."""

    def __init__(self, tab: NetworkTab, sender: Sender, gate: Gate, debounce: Debouncer, gui_lock: threading.Lock,
                 hip: LayerDrive, knee: LayerDrive, couplings: Couplings, last_gait: Callable[[], str]):
        self.tab = tab
        self.sender = sender
        self.debounce = debounce
        self._gui_lock = gui_lock
        self.shown = (hip, knee, couplings)
        """What the sliders show and the network was last told (hip, knee, couplings)."""
        self._last_gait = last_gait
        for slider in [h for layer in tab.layer_sliders.values() for h in layer.values()]:
            gate.update(slider, lambda e: e.client is not None and debounce.call("layers", self._apply_layers))
        for slider in tab.coupling_sliders.values():
            gate.update(slider, lambda e: e.client is not None and debounce.call("couplings", self._apply_couplings))
        gate.click(tab.paper_values, self._on_paper_values)

    def _rejected(self, exc: ValueError) -> None:
        self.sender.say(f"Input rejected: {exc}")
        self.show(*self.shown)

    def _apply_layers(self) -> None:
        try:
            hip, knee = self.tab.layers()
        except ValueError as exc:
            self._rejected(exc)
            return
        if (hip, knee) == self.shown[:2]:
            return  # the page repeats a value it settled on (a field and its slider): nothing new
        self.shown = (hip, knee, self.shown[2])
        self.sender.put(lambda: cmd.SetLayers(hip, knee))

    def _apply_couplings(self) -> None:
        try:
            couplings = self.tab.couplings()
        except ValueError as exc:
            self._rejected(exc)
            return
        if couplings == self.shown[2]:
            return
        self.shown = self.shown[:2] + (couplings,)
        self.sender.put(lambda: cmd.SetCouplings(couplings))

    def _on_paper_values(self, event) -> None:
        gait = self._last_gait()
        self.show(GAITS[gait].hip, GAITS[gait].knee, Couplings())
        self.sender.put(lambda: cmd.PaperNetwork(gait))  # the network's state too, not only its parameters

    def apply_setting(self, name: str) -> None:
        """A named coupling setting (cpg.paper.constants.NETWORK_SETTINGS: forward, backward) as the
        sliders' own command; the sliders show it at once."""
        couplings = check_network_setting(name)
        self.show(self.shown[0], self.shown[1], couplings)
        self.sender.put(lambda: cmd.SetCouplings(couplings))

    def show(self, hip: LayerDrive, knee: LayerDrive, couplings: Couplings) -> None:
        with self._gui_lock:
            self.tab.show(hip, knee, couplings)
            self.shown = (hip, knee, couplings)

    def follow(self, r: Readout) -> bool:
        """Show the network's values of readout ``r`` unless the page has changes on the way
        (queued, debounced, or newer than ``r``). True when the sliders moved."""
        network = (r.hip, r.knee, r.couplings)
        current = (r.taken_s > self.sender.last_put_s and len(self.sender.commands) == 0
                   and not self.debounce.pending)
        if r.hip is None or not current or network == self.shown:
            return False
        self.show(*network)
        return True
