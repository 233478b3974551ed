"""Publisher thread: hands poses, plots and the readout to the view, each at its own rate.

It reads only what the physics thread hands over (:class:`Handover`: the latest robot
state, the recordings' ring buffers, the transition marks, a copy of the readout), so a
slow client or a slow push never slows the physics, and it never touches PyBullet or the
network.
"""

from __future__ import annotations

import threading
import time
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Callable, Protocol

from ..protocol.commands import ShowStudy
from ..protocol.features import ReflexFeed
from ..protocol.live_map import MapProgress
from ..protocol.readout import Marks, Readout

if TYPE_CHECKING:  # types only
    from robots.ring import RingBuffer
    from robots.sim import RobotState

POSE_EVERY_S = 1.0 / 40.0
"""Scene pose pushes at up to 40 Hz (issue: 30 Hz or more)."""
PLOT_EVERY_S = 1.0 / 25.0
"""Plots at up to 25 Hz (issue: 20 Hz or more)."""


class Recording(Protocol):
    """What the publisher reads of the run's recordings (app.simulation.record.RunRecording): its
    ring buffers, which the simulation thread appends to (each read is a copy of the rows), and
    its events (a tuple the simulation thread replaces whole: never a container it mutates)."""

    @property
    def network_rows(self) -> RingBuffer: ...

    @property
    def robot_rows(self) -> RingBuffer: ...

    @property
    def events(self) -> tuple[tuple[str, float], ...]: ...


class View(Protocol):
    """What the loop's publisher hands data to (app.page.gui.DashboardView)."""

    def show_pose(self, state: RobotState, robot_rows: RingBuffer) -> None: ...

    def show_plots(self, feed: PlotFeed) -> None: ...

    def show_readout(self, readout: Readout) -> None: ...


@dataclass(frozen=True)
class PlotFeed:
    """What the plots are drawn from, one push."""

    network_rows: RingBuffer
    robot_rows: RingBuffer
    marks: Marks
    events: tuple[tuple[str, float], ...]
    """app.simulation.record.RunRecording.events of this run."""
    intervals: MapProgress | None
    """The live successful intervals (app.simulation.intervals), if computed."""
    reflex: ReflexFeed | None = None
    """The slope reflex's signals (app.simulation.features), when it is on."""
    study: ShowStudy | None = None
    """A point of a study store loaded on the page (app.page.study_view), drawn in place of the live map."""


@dataclass
class Handover:
    """Written by the physics thread (each field replaced whole), read by the publisher."""

    recording: Recording
    state: RobotState | None = None
    readout: Readout | None = None
    marks: Marks = field(default_factory=Marks)
    intervals: MapProgress | None = None
    reflex: ReflexFeed | None = None
    study: ShowStudy | None = None
    readout_ready: threading.Event = field(default_factory=threading.Event)

    def hand_readout(self, readout: Readout) -> None:
        readout.taken_s = time.perf_counter()
        self.readout = readout.copy()
        self.readout_ready.set()


class Publisher:
    """The thread pushing to ``view``; ``report`` gets a line when a push fails."""

    def __init__(self, view: View, handover: Handover, report: Callable[[str], None], timings_s: dict):
        self.view = view
        self.handover = handover
        self.report = report
        self.timings_s = timings_s
        self.pose_pushes = 0
        self.plot_pushes = 0
        self.readout_pushes = 0
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="cpg8-publisher", daemon=True)

    def start(self) -> None:
        self._thread.start()

    def stop(self, timeout_s: float) -> None:
        self._stop.set()
        self.handover.readout_ready.set()
        self._thread.join(timeout_s)

    @property
    def alive(self) -> bool:
        return self._thread.is_alive()

    def _timed(self, key: str, since_s: float) -> None:
        self.timings_s[key] = self.timings_s.get(key, 0.0) + time.perf_counter() - since_s

    def _run(self) -> None:
        h = self.handover
        next_pose = next_plot = time.perf_counter()
        pushed_state = None
        plotted_t = plotted_intervals = plotted_study = None
        while not self._stop.is_set():
            now = time.perf_counter()
            try:
                state = h.state
                if now >= next_pose:
                    next_pose = max(next_pose + POSE_EVERY_S, now - POSE_EVERY_S)
                    if state is not None and state is not pushed_state:
                        self.view.show_pose(state, h.recording.robot_rows)
                        pushed_state = state
                        self.pose_pushes += 1
                        self._timed("pose", now)
                now = time.perf_counter()
                if now >= next_plot:
                    next_plot = max(next_plot + PLOT_EVERY_S, now - PLOT_EVERY_S)
                    newest = h.recording.network_rows.newest_t()
                    study = h.study
                    if newest is not None and (newest != plotted_t or h.intervals is not plotted_intervals
                                               or study is not plotted_study):
                        self.view.show_plots(PlotFeed(h.recording.network_rows, h.recording.robot_rows, h.marks,
                                                      h.recording.events, h.intervals, h.reflex, study))
                        plotted_t, plotted_intervals, plotted_study = newest, h.intervals, study
                        self.plot_pushes += 1
                        self._timed("plots", now)
                if h.readout_ready.is_set():
                    h.readout_ready.clear()
                    now = time.perf_counter()
                    if h.readout is not None:
                        self.view.show_readout(h.readout)
                        self.readout_pushes += 1
                        self._timed("readout", now)
            except Exception as exc:  # a failed push never ends the server
                self.report(f"display error: {type(exc).__name__}: {exc}")
                time.sleep(0.1)
            delay = min(next_pose, next_plot) - time.perf_counter()
            if delay > 0:
                h.readout_ready.wait(delay)
