"""One handler per command type of the page (functools.singledispatch on the command's
class, given explicitly: the loop's type is for readers only), run by the simulation thread
(:meth:`app.simulation.loop.SimulationLoop.apply_commands`)."""

from __future__ import annotations

import functools
from typing import TYPE_CHECKING

from cpg.paper import Couplings
from cpg.transitions import plan_for
from robots.features import ReflexSwitch

from ..protocol import commands as cmd
from ..protocol import feature_commands as fc
from .features import rebuilt_world
from .transition_log import f_at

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
    loop.transitions.commanded(net, plan, net.t_s, net.f_x1)
    net.command(c.target, plan)
    loop.readout.gait_command = c.target


def reflex_switched(switch: ReflexSwitch, loop: SimulationLoop) -> None:
    """The slope reflex commanded a gait (robots.features.reflex, through LiveNetwork.command during the
    last chunk): its probe row and marks, as a command from the page has (origin "reflex")."""
    net = loop.sim.network
    plan = net.plan
    if plan is None or plan.target != switch.target:  # held during a pulse (LiveNetwork plans it later): no row
        loop.say(f"reflex: {switch.source} -> {switch.target} at t = {switch.t_s:.2f} s, held until the pulse ends")
        return
    loop.transitions.commanded(net, plan, switch.t_s, f_at(loop.sim, switch.t_s), origin="reflex")
    loop.readout.gait_command = switch.target
    loop.say(f"reflex: {switch.source} -> {switch.target} at t = {switch.t_s:.2f} s "
             f"(mean thigh torque {switch.mean_torque_nm:.2f} N m)")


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


@apply.register(cmd.PaperNetwork)
def _(c: cmd.PaperNetwork, loop: SimulationLoop) -> None:
    net = loop.sim.network
    net.set_couplings(Couplings())
    net.restart(c.gait, settled_s=cmd.PAPER_SETTLED_S)
    loop.map_wanted = True
    loop.readout.gait_command = c.gait
    loop.say(f"paper values: {c.gait}'s parameters and the paper's run of it {cmd.PAPER_SETTLED_S:g} s "
             f"after Table 'initial state'")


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


@apply.register(cmd.ShowStudy)
def _(c: cmd.ShowStudy, loop: SimulationLoop) -> None:
    """Handed to the publisher as the live map is (app.view.publisher.Handover), drawn by app.view.plots."""
    loop.handover.study = c if c.point is not None else None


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


# ------------------------------------------------------------------ issue 13's features (app.simulation.features)


@apply.register(fc.SetTurn)
def _(c: fc.SetTurn, loop: SimulationLoop) -> None:
    loop.features.set_turn(c.turn)
    g = loop.features.guided
    if g.follower is not None or g.hold is not None:
        loop.say(f"turn {c.turn:+.2f} kept for later: the {'track follower' if g.follower else 'heading hold'} steers now")


@apply.register(fc.SetHeadingHold)
def _(c: fc.SetHeadingHold, loop: SimulationLoop) -> None:
    loop.features.set_hold(c.enabled)


@apply.register(fc.SetTerrain)
def _(c: fc.SetTerrain, loop: SimulationLoop) -> None:
    """A new world (physics world) on the terrain, with the same network and mapping; the run starts over."""
    loop.sim = rebuilt_world(loop.sim, c.terrain)
    loop.after_reset()
    loop.readout.gait_command = loop.sim.network.gait
    loop.say(f"terrain: {c.terrain}; the run starts over")


@apply.register(fc.SetReflex)
def _(c: fc.SetReflex, loop: SimulationLoop) -> None:
    loop.features.set_reflex(c.setting)
    reflex = loop.features.guided.reflex
    if reflex is not None and loop.sim.network.gait not in (reflex.flat_gait, reflex.slope_gait):
        loop.say(f"reflex on: it switches between {reflex.flat_gait} (flat) and {reflex.slope_gait} (slope); "
                 f"the network runs {loop.sim.network.gait}")


@apply.register(fc.SetTrack)
def _(c: fc.SetTrack, loop: SimulationLoop) -> None:
    """Track following on (the run starts over at the track's start) or off."""
    loop.features.set_track(c.track, c.follow)
    if c.track is not None:
        apply(cmd.Reset(), loop)
