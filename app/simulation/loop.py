"""Simulation thread: owns the Go1Simulation (and through it the LiveNetwork), applies
the page's commands, records the run and hands snapshots to the publisher thread
(:mod:`app.view.publisher`). No thread but this one touches PyBullet or the network.

Simulated time is locked to wall time by :class:`app.simulation.clock.RealTimeClock`: the thread pays
the time owed in 10 ms chunks, applying pending commands between chunks.
"""

from __future__ import annotations

import collections
import threading
import time

import numpy as np

from cpg.transitions import HipPerturbations
from robots.sim import Go1Simulation

from ..protocol import commands as cmd
from ..protocol.settings import Settings
from .clock import RealTimeClock
from .features import Features
from .handlers import Context, apply, reflex_switched
from ..protocol.live_map import MapProgress
from .intervals import LiveIntervals, map_request, prediction_text
from ..protocol.text import error_text
from .probes import ProbeLog
from ..view.publisher import Handover, Publisher, View
from ..protocol.readout import Marks, Readout, settings_in_force
from .reading import CLASSIFY_SPAN_S, classify_into, fill_readout
from .record import NETWORK_RATE_HZ, ROBOT_EVERY_S, RunRecording
from .transition_log import TransitionLog

READOUT_EVERY_S = 0.25
CLASSIFY_EVERY_S = 0.5
CHUNK_S = ROBOT_EVERY_S
"""Sim span per robot sample (robot buffer at 100 Hz); commands apply between chunks."""
BATCH_WALL_S = 0.03
"""Longest the physics thread advances before it records and reads the clock again."""
FALL_RESET_AFTER_S = 1.0
"""With auto reset on, a fallen robot is reset after this much wall time."""


class SimulationLoop:
    """The simulation thread. ``view`` None: no publisher (tests, benchmarks)."""

    def __init__(self, settings: Settings, commands: cmd.Commands, view: View | None = None,
                 sim: Go1Simulation | None = None, live_intervals: bool = False):
        self.settings = settings.validate()
        self.commands = commands
        s = self.settings
        sim = sim if sim is not None else Go1Simulation(gait=s.gait, mapping=s.mapping, terrain=s.terrain)
        self.clock = RealTimeClock(s.speed, CHUNK_S)
        self.recording = RunRecording()
        self.readout = Readout(mapping=s.mapping, speed=s.speed, gait_command=s.gait)
        self.handover = Handover(self.recording)
        self.frames = 0
        self.timings_s = dict.fromkeys(("physics", "pose", "plots", "readout"), 0.0)
        self.applied_log: collections.deque = collections.deque(maxlen=1000)
        """(put_time_s, applied_time_s, command type) of the last 1000 commands, perf_counter clock;
        appended by this thread and read by others (latencies_s) under ``_applied_lock``."""
        self._applied_lock = threading.Lock()
        self.applied = 0
        self.publisher = Publisher(view, self.handover, self.say, self.timings_s) if view is not None else None
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self.perturbations = HipPerturbations(seed=0)
        self.probes = ProbeLog()
        """The transitions commanded from the page or the reflex (app.simulation.probes), kept across resets."""
        self.transitions = TransitionLog(self.probes, self.handover, self.recording)
        self.features = Features(sim, self.say)
        """Steering, heading hold, terrain, reflex, track (app.simulation.features, issue 13)."""
        self.intervals = LiveIntervals(self._intervals_report) if live_intervals else None
        """The live successful intervals' worker (app.simulation.intervals; None: not computed)."""
        self.context = Context(
            sim=sim, clock=self.clock, readout=self.readout, say=self.say, start_over=self.after_reset,
            recording=self.recording, transitions=self.transitions, probes=self.probes,
            perturbations=self.perturbations, features=self.features, handover=self.handover,
            probe=cmd.SetProbe("trot"), auto_reset=s.auto_reset, map_wanted=True)
        """What the command handlers may read and change (app.simulation.handlers); the run's state
        they set (the simulation, the probe, the map wanted, auto reset) lives there, read below."""
        self._mapped_gait: str | None = None
        self._fall_seen_wall: float | None = None
        self.settings.apply_to_network(self.sim.network)

    # ------------------------------------------------- state the handlers set
    @property
    def sim(self) -> Go1Simulation:
        """The Go1 and its network (SetTerrain replaces it: app.simulation.handlers.Context.sim)."""
        return self.context.sim

    @property
    def auto_reset(self) -> bool:
        return self.context.auto_reset

    @property
    def probe(self) -> cmd.SetProbe:
        """The transition the page is set up for (its latest SetProbe)."""
        return self.context.probe

    @property
    def marks(self) -> Marks:
        """The last transition's marks (handed to the publisher as they are)."""
        return self.handover.marks

    @property
    def network_rows(self):
        return self.recording.network_rows

    @property
    def robot_rows(self):
        return self.recording.robot_rows

    # --------------------------------------------------------------- thread
    def start(self) -> None:
        self._thread = threading.Thread(target=self._run, name="cpg8-simulation", daemon=True)
        self._thread.start()
        if self.publisher is not None:
            self.publisher.start()
        if self.intervals is not None:
            self.intervals.start()

    def stop(self, timeout_s: float = 5.0) -> None:
        self._stop.set()
        self.commands.wakeup.set()
        if self._thread is not None:
            self._thread.join(timeout_s)
        if self.publisher is not None:
            self.publisher.stop(timeout_s)
        if self.intervals is not None:
            self.intervals.stop(timeout_s)
        self.sim.close()

    @property
    def alive(self) -> bool:
        return self._thread is not None and self._thread.is_alive() and (
            self.publisher is None or self.publisher.alive)

    def _run(self) -> None:
        """Physics thread: pay the time owed since the last pass, then sleep until a chunk is due."""
        last_wall = time.perf_counter()
        next_readout = next_classify = last_wall
        while not self._stop.is_set():
            try:
                self.apply_commands()
                now = time.perf_counter()
                self.advance_for_wall(now - last_wall, budget_s=BATCH_WALL_S)
                last_wall = now
                now = time.perf_counter()
                if now >= next_classify:
                    self._classify()
                    next_classify = now + CLASSIFY_EVERY_S
                self._check_fall()
                self._ask_for_map()
                if now >= next_readout:
                    self._publish_readout()
                    next_readout = now + READOUT_EVERY_S
            except Exception as exc:  # nothing ends the server: report, reset, go on
                self._recover(exc)
                last_wall = time.perf_counter()
            self.frames += 1
            wait = self.clock.wait_s()
            if wait <= 0.0:
                continue  # still behind (a batch ran out of its budget): no sleep
            self.commands.wakeup.wait(min(max(wait, 0.001), 0.05))
            self.commands.wakeup.clear()

    def _ask_for_map(self) -> None:
        """Hand the interval worker a snapshot of the network (when idle) and the probe's pair."""
        net = self.sim.network
        if net.gait != self._mapped_gait:
            self.context.map_wanted = True
        if self.intervals is None or not self.context.map_wanted or net.status != "idle":
            return
        self.context.map_wanted = False
        self._mapped_gait = net.gait
        request = map_request(net, self.probe)
        if request is None:
            self.handover.intervals = None
        else:
            self.intervals.request(request)

    def _intervals_report(self, progress: MapProgress) -> None:
        """The interval worker's thread: hand the progress over (replaced whole)."""
        self.handover.intervals = progress

    def say(self, text: str) -> None:
        """Set the message line (shown for MESSAGE_HOLD_S unless replaced)."""
        self.readout.message = text
        self.readout.message_s = time.perf_counter()

    def _recover(self, exc: Exception) -> None:
        message = f"error at t = {self.sim.t_s:.2f} s, robot reset: {error_text(exc)}"
        try:
            self.sim.reset(self.sim.network.gait)
            self.after_reset()
        except Exception as inner:  # a broken reset: stop advancing, keep the thread
            self.clock.pause()
            message += f"; reset failed ({error_text(inner)}); paused"
        self.say(message)
        try:
            self._publish_readout()
        except Exception:  # the next readout will tell; the simulation thread lives on
            pass

    # ------------------------------------------------------------- commands
    def apply_commands(self) -> int:
        """Apply every pending command now; returns how many."""
        items = self.commands.drain()
        for put_time, command in items:
            try:
                apply(command, self.context)
            except ValueError as exc:  # a refused command: its one line
                self.say(str(exc))
            except Exception as exc:  # a command that broke (e.g. PyBullet building a terrain):
                self.say(f"{type(command).__name__} failed: {error_text(exc)}")  # the rest still applies
            with self._applied_lock:
                self.applied_log.append((put_time, time.perf_counter(), type(command).__name__))
            self.applied += 1
        if items:
            self._publish_readout()
        return len(items)

    def after_reset(self) -> None:
        # The run before the reset stays exportable (ExportRun(previous=True)) until the next reset.
        self.recording.start_over()
        self.perturbations.clear()
        self.handover.marks = Marks()
        self.features.restart(self.sim)
        self.context.map_wanted = True  # a new run from Table "initial state"
        self._fall_seen_wall = None
        self.clock.restart()

    # -------------------------------------------------------------- advance
    def advance_for_wall(self, wall_elapsed_s: float, budget_s: float | None = None) -> float:
        """Owe wall_elapsed_s times the speed (plus any single steps) and pay it in chunks.

        With ``budget_s`` the payment stops after that much wall time and the remaining
        debt waits for the next call. Returns the simulated seconds done.
        """
        t_start = time.perf_counter()
        self.clock.owe(wall_elapsed_s)
        done = 0.0
        while self.clock.chunk_due():
            self._advance_chunk()
            self.clock.paid_chunk()
            done += CHUNK_S
            if budget_s is not None:
                if time.perf_counter() - t_start > budget_s:
                    break
                if len(self.commands):  # a command from the page: apply it now, not after the batch
                    self.apply_commands()
        if done > 0:
            self.recording.record_network(self.sim)
            self.transitions.batch_done(self.sim.network, NETWORK_RATE_HZ)
        self.timings_s["physics"] += time.perf_counter() - t_start
        self.clock.note_pass(t_start, self.sim.t_s, done)
        return done

    def _advance_chunk(self) -> None:
        net = self.sim.network
        self.perturbations.advance(net, self.features.advance, CHUNK_S)  # with the features' controllers
        x = np.asarray(net.x, float)
        if not np.all(np.isfinite(x)):
            raise FloatingPointError(f"network state is not finite at t = {self.sim.t_s:.3f} s: x = {x}")
        self.handover.state = self.recording.record_robot(self.sim)
        for switch in self.features.take_switches():
            reflex_switched(switch, self.context)
        self.transitions.chunk_done(self.sim)

    # -------------------------------------------------------------- reading
    def _classify(self) -> None:
        classify_into(self.readout, self.recording.network_rows.last(CLASSIFY_SPAN_S), self.marks.settling())

    def _check_fall(self) -> None:
        if not self.sim.fallen():
            self._fall_seen_wall = None
            self.readout.fallen = False
            return
        self.readout.fallen = True
        now = time.perf_counter()
        if self._fall_seen_wall is None:
            self._fall_seen_wall = now
            self.transitions.fell()
            self.say(f"the robot fell at t = {self.sim.metrics.fall_time_s:.2f} s"
                     + ("; resetting" if self.auto_reset else "; press reset"))
            self._publish_readout()
        elif self.auto_reset and now - self._fall_seen_wall > FALL_RESET_AFTER_S:
            message = f"the robot fell at t = {self.sim.metrics.fall_time_s:.2f} s; robot was reset"
            self.sim.reset(self.sim.network.gait)
            self.after_reset()
            self.say(message)

    @property
    def latencies_s(self) -> list[float]:
        """Put -> applied of the last 1000 commands, seconds."""
        with self._applied_lock:
            log = tuple(self.applied_log)
        return [applied - put for put, applied, _ in log]

    def rtf(self) -> float:
        """The real-time factor now (app.simulation.clock.RealTimeClock.rtf)."""
        return self.clock.rtf(self.sim.t_s)

    def _update_readout(self) -> Readout:
        r = fill_readout(self.readout, self.sim, self.clock, self.marks, self.robot_rows, self.auto_reset)
        progress = self.handover.intervals
        r.intervals = progress.text() if progress is not None else ""
        r.prediction = prediction_text(progress, self.sim.network, self.probe.target)
        r.probe_rows = self.probes.last()
        r.features = self.features.readout()
        self.handover.reflex = self.features.reflex_feed()
        return r

    def _publish_readout(self) -> None:
        """Physics thread: hand a copy of the readout to the publisher thread."""
        self.handover.hand_readout(self._update_readout())

    def current_settings(self, base: Settings) -> Settings:
        """``base`` (the page's view settings) with what the running network really uses."""
        return settings_in_force(base, self._update_readout())
