"""One handler per command type of the page (functools.singledispatch on the command's
class, given explicitly: the loop's type is for readers only), run by the simulation thread
(:meth:`app.loop.SimulationLoop.apply_commands`)."""

from __future__ import annotations

import functools
from typing import TYPE_CHECKING

from cpg.plans import plan_for
from cpg.strategies import PULSE_STRATEGIES

from . import commands as cmd
from .readout import Marks

if TYPE_CHECKING:  # types only: the loop imports this module
    from .loop import SimulationLoop


@functools.singledispatch
def apply(c, loop: SimulationLoop) -> None:  # pragma: no cover - Commands.put admits only COMMAND_TYPES
    raise ValueError(f"command {c!r}: unknown")


@apply.register(cmd.Transition)
def _(c: cmd.Transition, loop: SimulationLoop) -> None:
    net = loop.sim.network
    source = net.gait
    if c.target == source and net.status == "idle":
        loop.say(f"already in {source}")
        return
    if net.status == "pulse":  # held until the pulse ends, then planned from the gait reached
        net.command(c.target, None)
        return
    # an edited pulse keeps its own edges; the paper's takes the network's (app: "pulse edges")
    plan = plan_for(source, c.target, c.strategy, c.pulse, c.window,
                    pulse_curve=None if c.pulse is not None else net.pulse_curve)
    key = loop.probes.command(net, plan, net.f_x1)
    net.command(c.target, plan)
    pulse = plan.pulse if plan.strategy in PULSE_STRATEGIES else None
    loop.handover.marks = Marks(command_s=net.t_s, window=plan.window, target=c.target, pulse=pulse, probe_key=key)
    loop.recording.note_event("command", net.t_s)
    loop.readout.gait_command = c.target


@apply.register(cmd.SetProbe)
def _(c: cmd.SetProbe, loop: SimulationLoop) -> None:
    if c.target != loop.sim.network.gait:
        plan_for(loop.sim.network.gait, c.target, c.strategy, c.pulse, c.window)  # one line if it cannot run
    loop.probe = c
    loop.map_wanted = True


@apply.register(cmd.CancelTransition)
def _(c: cmd.CancelTransition, loop: SimulationLoop) -> None:
    net = loop.sim.network
    if not net.cancel("cancelled from the page"):
        loop.say("no transition to cancel")
    loop.readout.gait_command = net.gait


@apply.register(cmd.SetLayers)
def _(c: cmd.SetLayers, loop: SimulationLoop) -> None:
    loop.sim.network.set_layers(hip=c.hip, knee=c.knee)
    loop.map_wanted = True


@apply.register(cmd.SetCouplings)
def _(c: cmd.SetCouplings, loop: SimulationLoop) -> None:
    loop.sim.network.set_couplings(c.couplings)
    loop.map_wanted = True


@apply.register(cmd.Play)
def _(c: cmd.Play, loop: SimulationLoop) -> None:
    loop.clock.play()


@apply.register(cmd.Pause)
def _(c: cmd.Pause, loop: SimulationLoop) -> None:
    loop.clock.pause()


@apply.register(cmd.Step)
def _(c: cmd.Step, loop: SimulationLoop) -> None:
    loop.clock.step(c.span_s)


@apply.register(cmd.Reset)
def _(c: cmd.Reset, loop: SimulationLoop) -> None:
    gait = c.gait or loop.sim.network.gait
    loop.sim.reset(gait)
    loop.after_reset()
    loop.readout.gait_command = gait


@apply.register(cmd.SetSpeed)
def _(c: cmd.SetSpeed, loop: SimulationLoop) -> None:
    loop.clock.set_speed(c.speed)


@apply.register(cmd.Perturb)
def _(c: cmd.Perturb, loop: SimulationLoop) -> None:
    loop.perturbations.start(c.kind, loop.sim.network)
    loop.recording.note_event("perturbation", loop.sim.t_s)
    loop.say(f"perturbation: {c.kind.replace('_', ' ')} at t = {loop.sim.t_s:.2f} s")


@apply.register(cmd.SetMapping)
def _(c: cmd.SetMapping, loop: SimulationLoop) -> None:
    loop.sim.set_mapping(c.mapping)
    loop.readout.mapping = c.mapping


@apply.register(cmd.SetAutoReset)
def _(c: cmd.SetAutoReset, loop: SimulationLoop) -> None:
    loop.auto_reset = c.enabled


@apply.register(cmd.SetPulseCurve)
def _(c: cmd.SetPulseCurve, loop: SimulationLoop) -> None:
    loop.sim.network.pulse_curve = c.curve
    loop.map_wanted = True


@apply.register(cmd.ExportProbes)
def _(c: cmd.ExportProbes, loop: SimulationLoop) -> None:
    try:
        c.reply.set_result(loop.probes.to_csv() if c.kind == "csv" else loop.probes.to_store(c.settings_json))
    except ValueError as exc:
        c.reply.set_exception(exc)


@apply.register(cmd.ExportRun)
def _(c: cmd.ExportRun, loop: SimulationLoop) -> None:
    try:
        c.reply.set_result(loop.recording.export_csv(c.span_s, c.previous))
    except ValueError as exc:
        c.reply.set_exception(exc)
