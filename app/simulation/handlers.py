"""Simulation thread: one handler per command type of the page (functools.singledispatch on the
command's class), run by :meth:`app.simulation.loop.SimulationLoop.apply_commands`. A handler
gets a :class:`Context`, exactly what it may read and change, never the ctx."""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import TYPE_CHECKING, Callable

from cpg.paper import Couplings
from cpg.transitions import HipPerturbations, plan_for
from robots.features import ReflexSwitch

from ..protocol import commands as cmd
from ..protocol import feature_commands as fc
from ..protocol.readout import Readout
from ..view.publisher import Handover
from .clock import RealTimeClock
from .features import Features, rebuilt_world
from .probes import ProbeLog
from .record import RunRecording
from .transition_log import TransitionLog, f_at

if TYPE_CHECKING:  # types only
    from cpg.transitions import LiveNetwork
    from robots.sim import Go1Simulation


@dataclass
class Context:
    """What the handlers may read and change, built by the loop (app.simulation.loop.SimulationLoop)
    and shared with it: the run's state a command sets (the simulation, the probe, whether a new
    live map is wanted, auto reset), which the loop reads from here, and the loop's collaborators."""

    sim: Go1Simulation
    """The Go1 and, through it, the network (:attr:`network`); SetTerrain replaces it."""
    clock: RealTimeClock
    readout: Readout
    """The readout's message and commanded gait (the loop fills in the rest)."""
    say: Callable[[str], None]
    """The message line (the loop's ``say``)."""
    start_over: Callable[[], None]
    """After ``sim`` was reset or replaced: the recordings, marks, features and clock of a new run
    (the loop's ``after_reset``)."""
    recording: RunRecording
    transitions: TransitionLog
    probes: ProbeLog
    perturbations: HipPerturbations
    features: Features
    handover: Handover
    """Only its ``study`` is set here (ShowStudy)."""
    probe: cmd.SetProbe
    """The transition the page is set up for (its latest SetProbe)."""
    auto_reset: bool
    map_wanted: bool = True
    """The network or the probe changed: a new map is asked for once the network is idle."""

    @property
    def network(self) -> LiveNetwork:
        return self.sim.network


@functools.singledispatch
def apply(c, ctx: Context) -> None:  # pragma: no cover - Commands.put admits only COMMAND_TYPES
    raise ValueError(f"command {c!r}: unknown")


@apply.register(cmd.Transition)
def _(c: cmd.Transition, ctx: Context) -> None:
    net = ctx.network
    source = net.gait
    if c.target == source and net.status == "idle":
        ctx.say(f"already in {source}")
        return
    if net.status == "pulse":  # held until the pulse ends, then planned from the gait reached
        net.command(c.target, None)
        return
    # an edited pulse keeps its own edges; the paper's takes the network's (app: "pulse edges")
    plan = plan_for(source, c.target, c.strategy, c.pulse, c.window,
                    pulse_curve=None if c.pulse is not None else net.pulse_curve)
    ctx.transitions.commanded(net, plan, net.t_s, net.f_x1)
    net.command(c.target, plan)
    ctx.readout.gait_command = c.target


def reflex_switched(switch: ReflexSwitch, ctx: Context) -> None:
    """The slope reflex commanded a gait (robots.features.reflex, through LiveNetwork.command during the
    last chunk): its probe row and marks, as a command from the page has (origin "reflex")."""
    net = ctx.network
    plan = net.plan
    if plan is None or plan.target != switch.target:  # held during a pulse (LiveNetwork plans it later): no row
        ctx.say(f"reflex: {switch.source} -> {switch.target} at t = {switch.t_s:.2f} s, held until the pulse ends")
        return
    ctx.transitions.commanded(net, plan, switch.t_s, f_at(ctx.sim, switch.t_s), origin="reflex")
    ctx.readout.gait_command = switch.target
    ctx.say(f"reflex: {switch.source} -> {switch.target} at t = {switch.t_s:.2f} s "
            f"(mean thigh torque {switch.mean_torque_nm:.2f} N m)")


@apply.register(cmd.SetProbe)
def _(c: cmd.SetProbe, ctx: Context) -> None:
    if c.target != ctx.network.gait:
        plan_for(ctx.network.gait, c.target, c.strategy, c.pulse, c.window)  # one line if it cannot run
    ctx.probe = c
    ctx.map_wanted = True


@apply.register(cmd.CancelTransition)
def _(c: cmd.CancelTransition, ctx: Context) -> None:
    net = ctx.network
    if not net.cancel("cancelled from the page"):
        ctx.say("no transition to cancel")
    ctx.readout.gait_command = net.gait


@apply.register(cmd.SetLayers)
def _(c: cmd.SetLayers, ctx: Context) -> None:
    ctx.network.set_layers(hip=c.hip, knee=c.knee)
    ctx.map_wanted = True


@apply.register(cmd.SetCouplings)
def _(c: cmd.SetCouplings, ctx: Context) -> None:
    ctx.network.set_couplings(c.couplings)
    ctx.map_wanted = True


@apply.register(cmd.PaperNetwork)
def _(c: cmd.PaperNetwork, ctx: Context) -> None:
    net = ctx.network
    net.set_couplings(Couplings())
    net.restart(c.gait, settled_s=cmd.PAPER_SETTLED_S)
    ctx.map_wanted = True
    ctx.readout.gait_command = c.gait
    ctx.say(f"paper values: {c.gait}'s parameters and the paper's run of it {cmd.PAPER_SETTLED_S:g} s "
            f"after Table 'initial state'")


@apply.register(cmd.Play)
def _(c: cmd.Play, ctx: Context) -> None:
    ctx.clock.play()


@apply.register(cmd.Pause)
def _(c: cmd.Pause, ctx: Context) -> None:
    ctx.clock.pause()


@apply.register(cmd.Step)
def _(c: cmd.Step, ctx: Context) -> None:
    ctx.clock.step(c.span_s)


@apply.register(cmd.Reset)
def _(c: cmd.Reset, ctx: Context) -> None:
    gait = c.gait or ctx.network.gait
    ctx.sim.reset(gait)
    ctx.start_over()
    ctx.readout.gait_command = gait


@apply.register(cmd.SetSpeed)
def _(c: cmd.SetSpeed, ctx: Context) -> None:
    ctx.clock.set_speed(c.speed)


@apply.register(cmd.Perturb)
def _(c: cmd.Perturb, ctx: Context) -> None:
    ctx.perturbations.start(c.kind, ctx.network)
    ctx.recording.note_event("perturbation", ctx.sim.t_s)
    ctx.say(f"perturbation: {c.kind.replace('_', ' ')} at t = {ctx.sim.t_s:.2f} s")


@apply.register(cmd.SetMapping)
def _(c: cmd.SetMapping, ctx: Context) -> None:
    ctx.sim.set_mapping(c.mapping)
    ctx.readout.mapping = c.mapping


@apply.register(cmd.SetAutoReset)
def _(c: cmd.SetAutoReset, ctx: Context) -> None:
    ctx.auto_reset = c.enabled


@apply.register(cmd.SetPulseCurve)
def _(c: cmd.SetPulseCurve, ctx: Context) -> None:
    ctx.network.pulse_curve = c.curve
    ctx.map_wanted = True


@apply.register(cmd.ShowStudy)
def _(c: cmd.ShowStudy, ctx: Context) -> None:
    """Handed to the publisher as the live map is (app.view.publisher.Handover), drawn by app.view.plots."""
    ctx.handover.study = c if c.point is not None else None


@apply.register(cmd.ExportProbes)
def _(c: cmd.ExportProbes, ctx: Context) -> None:
    try:
        c.reply.set_result(ctx.probes.to_csv() if c.kind == "csv" else ctx.probes.to_store(c.settings_json))
    except ValueError as exc:
        c.reply.set_exception(exc)


@apply.register(cmd.ExportRun)
def _(c: cmd.ExportRun, ctx: Context) -> None:
    try:
        c.reply.set_result(ctx.recording.export_csv(c.span_s, c.previous))
    except ValueError as exc:
        c.reply.set_exception(exc)


# ------------------------------------------------------------------ issue 13's features (app.simulation.features)


@apply.register(fc.SetTurn)
def _(c: fc.SetTurn, ctx: Context) -> None:
    ctx.features.set_turn(c.turn)
    g = ctx.features.guided
    if g.follower is not None or g.hold is not None:
        ctx.say(f"turn {c.turn:+.2f} kept for later: the {'track follower' if g.follower else 'heading hold'} steers now")


@apply.register(fc.SetHeadingHold)
def _(c: fc.SetHeadingHold, ctx: Context) -> None:
    ctx.features.set_hold(c.enabled)


@apply.register(fc.SetTerrain)
def _(c: fc.SetTerrain, ctx: Context) -> None:
    """A new world (physics world) on the terrain, with the same network and mapping; the run starts over."""
    ctx.sim = rebuilt_world(ctx.sim, c.terrain)
    ctx.start_over()
    ctx.readout.gait_command = ctx.network.gait
    ctx.say(f"terrain: {c.terrain}; the run starts over")


@apply.register(fc.SetReflex)
def _(c: fc.SetReflex, ctx: Context) -> None:
    ctx.features.set_reflex(c.setting)
    reflex = ctx.features.guided.reflex
    if reflex is not None and ctx.network.gait not in (reflex.flat_gait, reflex.slope_gait):
        ctx.say(f"reflex on: it switches between {reflex.flat_gait} (flat) and {reflex.slope_gait} (slope); "
                f"the network runs {ctx.network.gait}")


@apply.register(fc.SetTrack)
def _(c: fc.SetTrack, ctx: Context) -> None:
    """Track following on (the run starts over at the track's start) or off."""
    ctx.features.set_track(c.track, c.follow)
    if c.track is not None:
        apply(cmd.Reset(), ctx)
