"""viser's threads (page callbacks) and the publisher thread (what follows the readout and the live map): the Gait tab's controller (:class:`GaitControls`): what a target button commands, the pair
the live map is asked for (SetProbe), the found interval taken as the Wait window, and
Appendix C's values filled into the pulse and window fields. Wiring only: it reads widgets
and the loop's published values (through callables), and puts commands."""

from __future__ import annotations

import threading
from typing import Callable

from cpg.transitions import plan_for
from cpg.paper import NO_WAIT_STRATEGY_NAMES, STRATEGIES

from ..protocol import commands as cmd
from .controls import Sender
from .debounce import Debouncer
from ..protocol.live_map import MapProgress, found_interval, parameters_in_force, params_hash
from ..protocol.readout import Readout
from ..protocol.text import literal
from .roles import Gate
from .tabs import STRATEGY_TEXT, GaitTab


class GaitControls:
    """``last_gait`` and ``last_intervals`` give what the loop last published. Every control of
    the tab but the probe log's downloads goes through ``gate`` (app.page.roles: presenters only): the
    fields are what the presenter's next target button sends."""

    def __init__(self, tab: GaitTab, sender: Sender, gate: Gate, debounce: Debouncer, gui_lock: threading.Lock,
                 last_gait: Callable[[], str], last_intervals: Callable[[], MapProgress | None],
                 last_readout: Callable[[], Readout | None] = lambda: None):
        self.tab = tab
        self._last_readout = last_readout
        self.sender = sender
        self._gui_lock = gui_lock
        self.last_gait = last_gait
        self._last_intervals = last_intervals
        gate.click(tab.buttons, self._on_gait)
        gate.click(tab.cancel, lambda _: sender.put(cmd.CancelTransition))
        gate.update(tab.pair_target, lambda _: self.fill_pair_defaults(force=True))
        gate.update(tab.pulse_curve, lambda _: sender.put(lambda: cmd.SetPulseCurve(tab.pulse_curve.value)))
        gate.click(tab.use_found, self._on_use_found)
        for handle in (tab.strategy, tab.use_edited, tab.pair_target, tab.window_lo, tab.window_hi,
                       *tab.pulse_inputs.values(), *tab.pulse_neurons):
            gate.update(handle, lambda e: e.client is not None and debounce.call("probe", self.send_probe))

    def _on_gait(self, event) -> None:
        """A target button: the pulse and window fields always show the pair that runs."""
        target, g = event.target.value, self.tab
        if target != g.pair_target.value:
            if g.use_edited.value:
                self.sender.say(f"Input rejected: the edited parameters are for {self.last_gait()} -> "
                                f"{g.pair_target.value}, not -> {target}; choose it under \"Parameters for target\" "
                                "or untick \"Use edited parameters\"")
                return
            if target in g.pair_target.options:
                g.pair_target.value = target  # fills the fields with Appendix C's values for the pair
        self.sender.put(lambda: self.transition_command(target))

    def send_probe(self) -> None:
        """Tell the loop which transition the page is set up for (the live intervals' pair)."""
        target = self.tab.pair_target.value

        def probe() -> cmd.SetProbe:
            if target == self.last_gait():
                return cmd.SetProbe(target)
            t = self.transition_command(target)
            return cmd.SetProbe(t.target, t.strategy, t.pulse, t.window)

        self.sender.put(probe)

    def found(self):
        """The live map's best interval, if the map is finished and is for the pair, strategy, pulse
        and network parameters in force now (app.protocol.live_map.found_interval); else None; and why."""
        g, r = self.tab, self._last_readout()
        if r is None or r.hip is None:
            return None, "no readout from the simulation yet"
        source, target = self.last_gait(), g.pair_target.value
        if source == target:
            return None, f"the target {target} is the gait running: no pair"
        try:
            t = self.transition_command(target)
            plan = plan_for(source, target, t.strategy, t.pulse, t.window,
                            pulse_curve=None if t.pulse is not None else r.pulse_curve)
        except ValueError as exc:
            return None, str(exc)
        in_force = params_hash(parameters_in_force(r.hip, r.knee, r.couplings, r.pulse_curve))
        return found_interval(self._last_intervals(), source, target, plan.strategy, plan.pulse, in_force)

    def show_found(self) -> None:
        """The button enabled only for a finished map of what is in force, its note saying why not
        (publisher thread, from each readout and map progress; viser's threads after a click)."""
        interval, why = self.found()
        note = f"*{literal(why)}*"
        with self._gui_lock:
            if self.tab.use_found.disabled != (interval is None):
                self.tab.use_found.disabled = interval is None
            if self.tab.use_found_note.content != note:
                self.tab.use_found_note.content = note

    def _on_use_found(self, event) -> None:
        found, why = self.found()
        if found is None:
            self.sender.say(f"Input rejected: no interval to use: {why}")
            self.show_found()
            return
        g = self.tab
        with self._gui_lock:
            g.show_window(found.as_window())
            g.use_edited.value = True
        if g.strategy_choice() in NO_WAIT_STRATEGY_NAMES:  # a window needs a Wait strategy
            g.strategy.value = STRATEGY_TEXT["wait_" + g.strategy_choice()]
        self.send_probe()
        lo, hi = found.as_window()
        self.sender.say(f"Wait window set to the interval found live: [{lo:.3f}, {hi:.3f}]")

    def transition_command(self, target: str) -> cmd.Transition:
        """What a click on ``target`` commands: the strategy chosen, with the edited pulse and
        window when "Use edited parameters" is ticked."""
        choice = self.tab.strategy_choice()
        strategy = None if choice == cmd.PAPER_STRATEGY else choice
        if not self.tab.use_edited.value:
            return cmd.Transition(target, strategy)
        if strategy is None:
            current = self.last_gait()
            strategy = plan_for(current, target).strategy if current != target else None
        kind = STRATEGIES.get(strategy)  # None: source and target are the same gait
        pulse = self.tab.edited_pulse() if kind is not None and kind.pulses else None
        window = self.tab.edited_window() if kind is not None and kind.waits else None
        return cmd.Transition(target, strategy, pulse, window)

    def fill_pair_defaults(self, force: bool = False) -> None:
        """Fill pulse and window fields with Appendix C's values for (current gait, chosen target).

        Not while "Use edited parameters" is ticked (the user's values stay), unless
        ``force`` (the user chose another pair for the fields).
        """
        g = self.tab
        with self._gui_lock:  # an uploaded settings file may be ticking "Use edited" now
            source, target = self.last_gait(), g.pair_target.value
            if source == target or (g.use_edited.value and not force):
                return
            try:
                pp = plan_for(source, target, "wait_power_pair", window=plan_for(source, target).window or (0.0, 2.0))
            except ValueError:
                return
            g.show_pulse(pp.pulse)
            g.show_window(pp.window)
