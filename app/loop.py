"""The simulation thread (owns the Go1Simulation and through it the LiveNetwork) and the
publisher thread (hands poses, plots and readouts to :class:`app.gui.DashboardView`).

Simulated time is locked to wall time: the physics thread owes ``speed`` simulated
seconds per wall second and pays the debt in 10 ms chunks (headless physics runs
several times faster than real time), applying pending commands between chunks. A
stall (CPU starvation by a browser on the same machine) is caught up afterwards, up to
:data:`MAX_CATCHUP_S` of wall time; a longer stall is dropped and counted, so the run
never spirals. The publisher thread reads only snapshots (the latest robot state, the
ring buffers, a copy of the readout), so a slow client or a slow push never slows the
physics. No thread but the physics thread touches PyBullet or the network.

Real-time factor (RTF, :meth:`SimulationLoop.rtf`): simulated seconds advanced over the
last 2 s of wall time, divided by those wall seconds times the chosen speed, both ends
taken at passes of the physics thread that ended in step with the clock (1.0: the
simulation keeps up; a stall that is caught up within 0.25 s does not lower it, a
longer one does). The lag (:meth:`SimulationLoop.lag_s`, the most wall time the
simulation was behind the clock in the last 2 s) is shown beside it.
"""

from __future__ import annotations

import collections
import functools
import math
import threading
import time
import traceback
from dataclasses import asdict, dataclass, field

import numpy as np

from cpg.constants import PERTURBATIONS, Couplings, LayerDrive
from cpg.strategies import CHECK_SPAN_S, EARLY_CHECK_S, LATE_CHECK_S
from cpg.outcomes import label_at, verdict
from cpg.plans import plan_for

from . import commands as cmd
from .record import NETWORK_RATE_HZ, ROBOT_EVERY_S, RunRecording

POSE_EVERY_S = 1.0 / 40.0
"""Scene pose pushes at up to 40 Hz (issue: 30 Hz or more)."""
PLOT_EVERY_S = 1.0 / 25.0
"""Plots at up to 25 Hz (issue: 20 Hz or more)."""
READOUT_EVERY_S = 0.25
CLASSIFY_EVERY_S = 0.5
CHUNK_S = ROBOT_EVERY_S
"""Sim span per robot sample (robot buffer at 100 Hz); commands apply between chunks."""
MAX_CATCHUP_S = 1.0
"""Most wall time of simulation owed after a stall (caught up at several times real
time); a longer stall is dropped (counted in ``dropped_s``) so the loop never spirals."""
BATCH_WALL_S = 0.03
"""Longest the physics thread advances before it records and reads the clock again."""
RTF_WINDOW_S = 2.0
MESSAGE_HOLD_S = 10.0
"""How long the page shows a message (an error, a rejected input, a perturbation, a fall)
unless a newer one replaces it."""



@dataclass
class Readout:
    """What the page shows as text; written by the loop, read by the view."""

    t_s: float = 0.0
    playing: bool = True
    speed: float = 1.0
    rtf: float = float("nan")
    lag_s: float = float("nan")
    gait_command: str = "walk"
    gait: str = "walk"
    """The gait whose parameters are in effect in the network."""
    reading: str = "-"
    lags: tuple = ()
    period_s: float = float("nan")
    symmetry: str = "-"
    transition: str = "idle"
    forward_speed_m_per_s: float = float("nan")
    height_m: float = float("nan")
    roll_rad: float = float("nan")
    pitch_rad: float = float("nan")
    message: str = ""
    message_s: float = -math.inf
    """perf_counter time the message was set (the page shows it for MESSAGE_HOLD_S)."""
    mapping: str = "linear"
    fallen: bool = False
    hip: dict = field(default_factory=dict)
    knee: dict = field(default_factory=dict)
    couplings: dict = field(default_factory=dict)


@dataclass
class Marks:
    """Times of the last transition command and its execution (F(x1) plot markers)."""

    command_s: float | None = None
    execute_s: float | None = None
    window: tuple[float, float] | None = None
    target: str | None = None
    switch_s: float | None = None
    """When the target's parameters took effect."""
    early: str | None = None
    """The classifier's label EARLY_CHECK_S after the switch (None until then)."""
    late: str | None = None
    """The same at LATE_CHECK_S."""

    def checks_text(self) -> str:
        """The early and late outcome of the last transition, as the readout shows it."""
        if self.switch_s is None or self.target is None:
            return ""
        early = self.early or "pending"
        late = self.late or "pending"
        text = f"at {EARLY_CHECK_S:g} s: {early}, at {LATE_CHECK_S:g} s: {late}"
        if self.late is not None:
            text += f" ({verdict(self.early, self.late, self.target)})"
        return text


class SimulationLoop:
    """The simulation thread. ``view`` may be None (tests, benchmarks)."""

    def __init__(self, settings: cmd.Settings, commands: cmd.Commands, view=None, sim=None):
        from robots.sim import Go1Simulation

        self.settings = settings.validate()
        self.commands = commands
        self.view = view
        self.sim = sim if sim is not None else Go1Simulation(gait=self.settings.gait, mapping=self.settings.mapping)
        self.recording = RunRecording()
        self.network_rows = self.recording.network_rows  # the same buffers, for the publisher
        self.robot_rows = self.recording.robot_rows
        self.readout = Readout(mapping=self.settings.mapping, speed=self.settings.speed,
                               gait_command=self.settings.gait)
        self.marks = Marks()
        self.playing = True
        self.speed = self.settings.speed
        self.auto_reset = self.settings.auto_reset
        self.frames = 0
        self.pose_pushes = 0
        self.plot_pushes = 0
        self.readout_pushes = 0
        self.dropped_s = 0.0  # wall time of stalls longer than MAX_CATCHUP_S, not simulated
        self.timings_s = dict.fromkeys(("physics", "pose", "plots", "readout"), 0.0)
        self._debt = 0.0
        self._readout_snapshot: Readout | None = None
        self._readout_dirty = threading.Event()
        self._state = None
        self._publisher: threading.Thread | None = None
        self.applied_log: collections.deque = collections.deque(maxlen=1000)
        """(put_time_s, applied_time_s, command type) of the last 1000 commands, perf_counter clock."""
        self.applied = 0
        self._lock = threading.Lock()  # guards settings snapshot for export
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._pending_step_s = 0.0
        self._noise: list[tuple[float, float]] = []  # (end_t_s, amplitude) of running noises
        self._rng = np.random.default_rng(0)
        self._fall_seen_wall: float | None = None
        self._rtf_window: collections.deque = collections.deque()  # (wall_s, sim_s) while playing
        self._apply_initial()

    # ---------------------------------------------------------------- setup
    def _apply_initial(self) -> None:
        s = self.settings
        net = self.sim.network
        default = self.settings.with_gait_defaults(s.gait)
        if s.hip != default.hip or s.knee != default.knee:
            net.set_layers(hip=LayerDrive(**s.hip), knee=LayerDrive(**s.knee))
        if s.couplings != asdict(Couplings()):
            net.set_couplings(Couplings(**s.couplings))
        net.pulse_curve = s.pulse_curve

    # --------------------------------------------------------------- thread
    def start(self) -> None:
        self._thread = threading.Thread(target=self._run, name="cpg8-simulation", daemon=True)
        self._thread.start()
        if self.view is not None:
            self._publisher = threading.Thread(target=self._publish_run, name="cpg8-publisher", daemon=True)
            self._publisher.start()

    def stop(self, timeout_s: float = 5.0) -> None:
        self._stop.set()
        self.commands.wakeup.set()
        self._readout_dirty.set()
        for thread in (self._thread, self._publisher):
            if thread is not None:
                thread.join(timeout_s)
        self.sim.close()

    @property
    def alive(self) -> bool:
        return self._thread is not None and self._thread.is_alive() and (
            self._publisher is None or self._publisher.is_alive())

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
                if now >= next_readout:
                    self._publish_readout()
                    next_readout = now + READOUT_EVERY_S
            except Exception as exc:  # nothing ends the server: report, reset, go on
                self._recover(exc)
                last_wall = time.perf_counter()
            self.frames += 1
            if self._debt >= CHUNK_S and self.playing:
                continue  # still behind (a batch ran out of its budget): no sleep
            wait = (CHUNK_S - self._debt) / self.speed if self.playing else 0.05
            self.commands.wakeup.wait(min(max(wait, 0.001), 0.05))
            self.commands.wakeup.clear()

    def _publish_run(self) -> None:
        """Publisher thread: pose, plots and readout from snapshots, each at its own rate."""
        next_pose = next_plot = time.perf_counter()
        pushed_state = None
        plotted_t = None
        while not self._stop.is_set():
            now = time.perf_counter()
            try:
                state = self._state
                if now >= next_pose:
                    next_pose = max(next_pose + POSE_EVERY_S, now - POSE_EVERY_S)
                    if state is not None and state is not pushed_state:
                        self.view.show_pose(state, self.robot_rows)
                        pushed_state = state
                        self.pose_pushes += 1
                        self.timings_s["pose"] += time.perf_counter() - now
                now = time.perf_counter()
                if now >= next_plot:
                    next_plot = max(next_plot + PLOT_EVERY_S, now - PLOT_EVERY_S)
                    newest = self.network_rows.newest_t()
                    if newest is not None and newest != plotted_t:
                        self.view.show_plots(self.network_rows, self.robot_rows, self.marks)
                        plotted_t = newest
                        self.plot_pushes += 1
                        self.timings_s["plots"] += time.perf_counter() - now
                if self._readout_dirty.is_set():
                    self._readout_dirty.clear()
                    now = time.perf_counter()
                    snapshot = self._readout_snapshot
                    if snapshot is not None:
                        self.view.show_readout(snapshot)
                        self.readout_pushes += 1
                        self.timings_s["readout"] += time.perf_counter() - now
            except Exception as exc:  # a failed push never ends the server
                self.say(f"display error: {type(exc).__name__}: {exc}")
                time.sleep(0.1)
            delay = min(next_pose, next_plot) - time.perf_counter()
            if delay > 0:
                self._readout_dirty.wait(delay)

    def say(self, text: str) -> None:
        """Set the message line (shown for MESSAGE_HOLD_S unless replaced)."""
        self.readout.message = text
        self.readout.message_s = time.perf_counter()

    def _recover(self, exc: Exception) -> None:
        kind = type(exc).__name__
        where = traceback.extract_tb(exc.__traceback__)[-1] if exc.__traceback__ else None
        text = f"{kind}: {exc}"
        if where is not None:
            text += f" ({where.filename.rsplit('/', 1)[-1]}:{where.lineno})"
        message = f"error at t = {self.sim.t_s:.2f} s, robot reset: {text}"
        try:
            self.sim.reset(self.sim.network.gait)
        except Exception as inner:  # pragma: no cover - a broken reset: stop advancing
            self.playing = False
            message += f"; reset failed ({inner}); paused"
        self.say(message)
        self._after_reset()
        self._publish_readout()

    # ------------------------------------------------------------- commands
    def apply_commands(self) -> int:
        """Apply every pending command now; returns how many."""
        items = self.commands.drain()
        for put_time, command in items:
            try:
                self._apply(command)
            except ValueError as exc:
                self.say(str(exc))
            self.applied_log.append((put_time, time.perf_counter(), type(command).__name__))
            self.applied += 1
        if items:
            self._publish_readout()
        return len(items)

    # One handler per command type (functools.singledispatchmethod on the command's class).
    @functools.singledispatchmethod
    def _apply(self, c) -> None:  # pragma: no cover - Commands.put admits only COMMAND_TYPES
        raise ValueError(f"command {c!r}: unknown")

    @_apply.register
    def _(self, c: cmd.Transition) -> None:
        net = self.sim.network
        source = net.gait
        if c.target == source and net.status == "idle":
            self.say(f"already in {source}")
            return
        plan = None
        if c.strategy is not None or c.pulse is not None or c.window is not None:
            plan = plan_for(source, c.target, c.strategy, c.pulse, c.window)
        net.command(c.target, plan)
        used = net.plan if net.plan is not None else plan_for(source, c.target)
        self.marks = Marks(command_s=net.t_s, execute_s=None, window=used.window, target=c.target)
        self.readout.gait_command = c.target

    @_apply.register
    def _(self, c: cmd.SetLayers) -> None:
        self.sim.network.set_layers(hip=c.hip, knee=c.knee)

    @_apply.register
    def _(self, c: cmd.SetCouplings) -> None:
        self.sim.network.set_couplings(c.couplings)

    @_apply.register
    def _(self, c: cmd.Play) -> None:
        if not self.playing:
            self._rtf_window.clear()  # the pause is no time the simulation owed
        self.playing = True

    @_apply.register
    def _(self, c: cmd.Pause) -> None:
        self.playing = False
        self._debt = 0.0

    @_apply.register
    def _(self, c: cmd.Step) -> None:
        self._pending_step_s += c.span_s

    @_apply.register
    def _(self, c: cmd.Reset) -> None:
        gait = c.gait or self.sim.network.gait
        self.sim.reset(gait)
        self._after_reset()
        self.readout.gait_command = gait

    @_apply.register
    def _(self, c: cmd.SetSpeed) -> None:
        if c.speed != self.speed:
            self._rtf_window.clear()
        self.speed = c.speed

    @_apply.register
    def _(self, c: cmd.Perturb) -> None:
        self._perturb(c.kind)

    @_apply.register
    def _(self, c: cmd.SetMapping) -> None:
        self.sim.set_mapping(c.mapping)
        self.readout.mapping = c.mapping

    @_apply.register
    def _(self, c: cmd.SetAutoReset) -> None:
        self.auto_reset = c.enabled

    @_apply.register
    def _(self, c: cmd.SetPulseCurve) -> None:
        self.sim.network.pulse_curve = c.curve

    def _after_reset(self) -> None:
        # The run before the reset stays exportable (export_csv(previous=True)) until the next reset.
        self.recording.start_over()
        self._noise.clear()
        self.marks = Marks()
        self._fall_seen_wall = None
        self._rtf_window.clear()

    # Fig. "5gaits and perturbations"(f): perturbations of the hip neurons' x (neurons 1-4).
    def _perturb(self, kind: str) -> None:
        net = self.sim.network
        if kind == "constant":
            net.kick_hip(PERTURBATIONS.constant)
        elif kind == "random":
            a = PERTURBATIONS.random_amplitude
            net.kick_hip(self._rng.uniform(-a, a, 4))
        else:
            start, end, amplitude = PERTURBATIONS.noise[0 if kind == "noise_large" else 1]
            self._noise.append((self.sim.t_s + (end - start), amplitude))
        self.say(f"perturbation: {kind.replace('_', ' ')} at t = {self.sim.t_s:.2f} s")

    # -------------------------------------------------------------- advance
    def advance_for_wall(self, wall_elapsed_s: float, budget_s: float | None = None) -> float:
        """Owe wall_elapsed_s times the speed (plus any single steps) and pay it in chunks.

        The debt is capped at MAX_CATCHUP_S of wall time (the rest is dropped and counted
        in ``dropped_s``). With ``budget_s`` the payment stops after that much wall time
        and the remaining debt waits for the next call. Returns the simulated seconds done.
        """
        t_start = time.perf_counter()
        owed = self._pending_step_s
        self._pending_step_s = 0.0
        if self.playing:
            owed += max(wall_elapsed_s, 0.0) * self.speed
        self._debt += owed
        cap = MAX_CATCHUP_S * self.speed + (owed if not self.playing else 0.0)
        if self._debt > cap:
            self.dropped_s += (self._debt - cap) / self.speed
            self._debt = cap
        done = 0.0
        while self._debt >= CHUNK_S - 1e-12:
            self._advance_chunk()
            self._debt -= CHUNK_S
            done += CHUNK_S
            if budget_s is not None:
                if time.perf_counter() - t_start > budget_s:
                    break
                if len(self.commands):  # a command from the page: apply it now, not after the batch
                    self.apply_commands()
        if done > 0:
            self.recording.record_network(self.sim)
            self._check_outcome()
            self._state = self._latest_state
        self.timings_s["physics"] += time.perf_counter() - t_start
        if self.playing:
            now = time.perf_counter()
            lag_s = (self._debt + done) / self.speed  # behind the clock at the start of this pass
            caught_up = self._debt < CHUNK_S
            # The debt was owed up to the start of this pass: that is the clock time the
            # simulated time now matches (the pass itself may be preempted for a while).
            self._rtf_window.append((t_start, self.sim.t_s, lag_s, caught_up))
            while len(self._rtf_window) > 2 and self._rtf_window[1][0] < now - RTF_WINDOW_S:
                self._rtf_window.popleft()
        return done

    def _advance_chunk(self) -> None:
        if self._noise:
            # Uniform noise on x1..x4, one draw a millisecond, while a noise perturbation runs.
            for k in range(int(round(CHUNK_S / 0.001))):
                amplitude = max(a for _, a in self._noise)
                self.sim.network.kick_hip(self._rng.uniform(-amplitude, amplitude, 4))
                self.sim.advance(0.001)
            self._noise = [(end, a) for end, a in self._noise if end > self.sim.t_s]
        else:
            self.sim.advance(CHUNK_S)
        x = np.asarray(self.sim.network.x, float)
        if not np.all(np.isfinite(x)):
            raise FloatingPointError(f"network state is not finite at t = {self.sim.t_s:.3f} s: x = {x}")
        self._latest_state = self.recording.record_robot(self.sim)
        self._note_execution()

    def _check_outcome(self) -> None:
        """Read the early and late outcome of the last transition once their times pass."""
        m = self.marks
        if m.command_s is None or m.late is not None:
            return
        if m.switch_s is None:
            switch_s = self.sim.network.switch_time_s
            if switch_s is None or switch_s < m.command_s - 1e-9:
                return
            m.switch_s = float(switch_s)
        recorded_s = self.network_rows.newest_t()  # the rows lag the simulation by up to one batch
        if recorded_s is None:
            return
        for name, after in (("early", EARLY_CHECK_S), ("late", LATE_CHECK_S)):
            check_s = after - 0.5 / NETWORK_RATE_HZ  # the rows are on a 2 ms grid
            if getattr(m, name) is None and recorded_s >= m.switch_s + check_s:
                # copy only the rows the check reads (a batch or a stall may have passed it)
                rows = self.network_rows.last(recorded_s - (m.switch_s + check_s) + CHECK_SPAN_S + 0.01)
                label = label_at(rows[:, 0], rows[:, 1:9], m.switch_s, check_s) if len(rows) else None
                setattr(m, name, label or "no data")

    def _note_execution(self) -> None:
        if self.marks.command_s is None or self.marks.execute_s is not None:
            return
        net = self.sim.network
        for event in reversed(list(net.events)):
            if event.t_s < self.marks.command_s - 1e-9:
                break
            if event.kind == "execute":  # cpg.live.EVENT_KINDS
                self.marks.execute_s = float(event.t_s)
                return

    # -------------------------------------------------------------- reading
    def _classify(self) -> None:
        from cpg.classify import classify

        rows = self.network_rows.last(2.5)
        if len(rows) < 50:
            self.readout.reading = "-"
            return
        reading = classify(rows[:, 0], rows[:, 1:5])
        self.readout.reading = reading.label
        self.readout.lags = tuple(float(v) for v in reading.lags)
        self.readout.period_s = float(reading.period_s)
        self.readout.symmetry = symmetry_text(reading)

    def _check_fall(self) -> None:
        if not self.sim.fallen():
            self._fall_seen_wall = None
            self.readout.fallen = False
            return
        self.readout.fallen = True
        now = time.perf_counter()
        if self._fall_seen_wall is None:
            self._fall_seen_wall = now
            self.say(f"the robot fell at t = {self.sim.metrics.fall_time_s:.2f} s"
                     + ("; resetting" if self.auto_reset else "; press reset"))
            self._publish_readout()
        elif self.auto_reset and now - self._fall_seen_wall > 1.0:
            message = f"the robot fell at t = {self.sim.metrics.fall_time_s:.2f} s; robot was reset"
            self.sim.reset(self.sim.network.gait)
            self._after_reset()
            self.say(message)

    @property
    def latencies_s(self) -> list[float]:
        """Put -> applied of the last 1000 commands, seconds."""
        return [applied - put for put, applied, _ in list(self.applied_log)]

    def rtf(self) -> float:
        """Simulated seconds over wall seconds in the last RTF_WINDOW_S while playing, over the speed.

        Both ends are passes of the physics thread (each after paying what was owed), so
        a stall shows only if it is not caught up. NaN right after a reset or a pause.
        """
        if not self.playing:
            return float("nan")
        w = [e for e in list(self._rtf_window) if e[3]]
        if len(w) < 2 or w[-1][0] - w[0][0] < 0.5:
            return float("nan")
        (wall0, sim0, _, _), (wall1, sim1, _, _) = w[0], w[-1]
        now = time.perf_counter()
        if now - wall1 > 0.25:  # not in step for a while: count the wall time up to now
            wall1, sim1 = now, self.sim.t_s
        return (sim1 - sim0) / ((wall1 - wall0) * self.speed)

    def lag_s(self) -> float:
        """Most wall time the simulation was behind the clock over the last 2 s (NaN: no data)."""
        w = list(self._rtf_window)
        return max(e[2] for e in w) if w and self.playing else float("nan")

    def _update_readout(self) -> Readout:
        r = self.readout
        net = self.sim.network
        r.t_s = self.sim.t_s
        r.gait = net.gait
        r.playing = self.playing
        r.speed = self.speed
        r.rtf = self.rtf()
        r.lag_s = self.lag_s()
        status = net.status_text()
        events = list(net.events)
        if events and events[-1].kind == "cancel":
            status = f"cancelled: {events[-1].detail}"
        elif status.startswith("executed") and self.marks.execute_s is not None:
            checks = self.marks.checks_text()
            status += f"; {checks}" if checks else f"; gait seen since: {r.reading}"
        r.transition = status
        r.hip = {k: float(getattr(net.hip, k)) for k in cmd.LAYER_FIELDS}
        r.knee = {k: float(getattr(net.knee, k)) for k in cmd.LAYER_FIELDS}
        r.couplings = asdict(net.couplings)
        if len(self.robot_rows):
            last = self.robot_rows.last(0.0)[-1]
            r.forward_speed_m_per_s = float(last[7])
            r.height_m, r.roll_rad, r.pitch_rad = float(last[3]), float(last[4]), float(last[5])
        return r

    # -------------------------------------------------------------- publish
    def _publish_readout(self) -> None:
        """Physics thread: snapshot the readout for the publisher thread."""
        r = self._update_readout()
        self._readout_snapshot = Readout(**{k: getattr(r, k) for k in r.__dataclass_fields__})
        self._readout_dirty.set()

    # ---------------------------------------------------------------- export
    def export_csv(self, span_s: float, previous: bool = False) -> str:
        """The recordings as CSV (app.record.RunRecording.export_csv)."""
        return self.recording.export_csv(span_s, previous)

    @property
    def previous_run(self) -> tuple[np.ndarray, np.ndarray] | None:
        """Neuron and robot rows of the run before the last reset (None before one)."""
        return self.recording.previous_run

    def current_settings(self, base: cmd.Settings) -> cmd.Settings:
        """``base`` (the page's view settings) with what the running network really uses."""
        net = self.sim.network
        out = cmd.Settings(**asdict(base))
        out.gait = net.gait
        out.mapping = self.sim.mapping
        out.speed = self.speed
        out.hip = {k: float(getattr(net.hip, k)) for k in cmd.LAYER_FIELDS}
        out.knee = {k: float(getattr(net.knee, k)) for k in cmd.LAYER_FIELDS}
        out.couplings = asdict(net.couplings)
        out.auto_reset = self.auto_reset
        out.pulse_curve = net.pulse_curve
        return out.validate()


def symmetry_text(reading) -> str:
    """H, K and H/K of the measured rhythm (cpg.symmetry from its phase lags); '-' if unstable."""
    from cpg.symmetry import symmetries_from_lags

    if not reading.stable:
        return "-"
    try:
        # the library's tolerance (0.05 cycle), so the page and `python -m cpg symmetry` agree
        report = symmetries_from_lags(reading.lags)
    except ValueError:
        return "-"
    return greek(f"H = {report.H_name}, K = {report.K_name}, H/K = {report.H_over_K_short}")


GREEK = (("omega", "ω"), ("kappa", "κ"), ("lambda", "λ"), ("^2", "²"), ("^3", "³"), ("Z2", "Z₂"), ("Z4", "Z₄"),
         ("D2", "D₂"), ("D4", "D₄"))
"""cpg.symmetry's ASCII names as the paper writes them (the page only; the CLI keeps ASCII)."""


def greek(text: str) -> str:
    for ascii_name, symbol in GREEK:
        text = text.replace(ascii_name, symbol)
    return text

