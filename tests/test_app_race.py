"""Issue 26, defect 4: the simulation loop and the publisher thread against each other, without
a browser. The page showed "display error: RuntimeError: deque mutated during iteration": the
publisher read the recording's events (a deque the simulation thread appends to and clears).

CPython 3.11 copies a plain deque with ``list()`` without letting another thread in, so the race
shows only where iteration runs Python code between items (a free-threaded build, a comprehension,
a view that iterates what it is handed). The test makes every deque of the recording such a deque
(:class:`YieldingDeque`: it lets other threads run between items), then has the loop append events
and start over as fast as commands come while the publisher pushes plots; the publisher must report
no error, and every event tuple it was handed must be one the loop wrote, in time order."""

from __future__ import annotations

import collections
import threading
import time

from conftest import wait_until

from app.protocol import commands as cmd
from app.protocol.settings import Settings


class YieldingDeque(collections.deque):
    """A deque whose iteration lets other threads run between items."""

    def __iter__(self):
        for item in super().__iter__():
            time.sleep(0)
            yield item


class EventsView:
    """A view (app.view.publisher.View) that reads what it is handed as the page's plots do,
    item by item, and keeps what it saw."""

    def __init__(self):
        self.seen: list[tuple] = []
        self.plots = 0

    def show_pose(self, state, robot_rows) -> None:
        pass

    def show_plots(self, feed) -> None:
        events = [(kind, float(when)) for kind, when in feed.events]  # as app.view.plots.mark_series reads them
        self.seen.append(tuple(events))
        self.plots += 1

    def show_readout(self, readout) -> None:
        pass


def yielding(obj) -> None:
    """Every deque attribute of ``obj`` replaced by a YieldingDeque with the same items and bound."""
    for name, value in list(vars(obj).items()):
        if isinstance(value, collections.deque) and not isinstance(value, YieldingDeque):
            setattr(obj, name, YieldingDeque(value, maxlen=value.maxlen))


def test_loop_and_publisher_share_the_events_without_a_race():
    from app.simulation.loop import SimulationLoop

    view = EventsView()
    loop = SimulationLoop(Settings(), cmd.Commands(), view=view)
    yielding(loop.recording)
    reports: list[str] = []
    loop.publisher.report = reports.append  # the publisher's error line ("display error: ...")
    loop.start()
    stop = threading.Event()

    def read_from_another_thread():  # as a test or an export reads the recording while the loop runs
        while not stop.is_set():
            list(loop.recording.events)
            loop.latencies_s  # under the loop's lock
            time.sleep(0.001)

    reader = threading.Thread(target=read_from_another_thread, daemon=True)
    reader.start()
    try:
        wait_until(lambda: loop.sim.t_s > 0.2, 120, "the loop to run")
        sent = 0
        while view.plots < 60 and not reports and sent < 20000:
            loop.commands.put(cmd.Perturb("random"))  # one "perturbation" event each
            sent += 1
            if sent % 40 == 0:
                loop.commands.put(cmd.Reset("trot"))  # the events start over
            time.sleep(0.002)
        wait_until(lambda: view.plots >= 60 or reports, 120, "60 plot pushes")
        assert loop.alive
        assert reports == [], reports[:3]
        assert any(len(events) > 1 for events in view.seen)
        for events in view.seen:  # each a snapshot the loop wrote: kinds known, times in order
            assert all(kind in ("command", "execution", "perturbation", "reflex") for kind, _ in events)
            times = [t for _, t in events]
            assert times == sorted(times)
    finally:
        stop.set()
        reader.join(5)
        loop.stop()
