"""app.page.debounce.Debouncer: a burst of calls runs its last one, once, after the quiet time.

Time here is a clock the test advances (:class:`ManualTimers`, the Debouncer's timer factory):
what runs when is asserted exactly, whatever the machine's load. The last test runs the default
timers (threading.Timer) for what they do, not how fast."""

import threading

import pytest

from app.page.debounce import Debouncer


class ManualTimers:
    """A timer factory on a clock that moves only in :meth:`advance`; due timers fire in order."""

    def __init__(self):
        self.now_s = 0.0
        self.timers: list["ManualTimers.Timer"] = []

    class Timer:
        def __init__(self, clock, delay_s, fn, args):
            self.clock, self.delay_s, self.fn, self.args = clock, delay_s, fn, args
            self.due_s = None
            self.cancelled = self.fired = False

        def start(self):
            assert self.due_s is None, "a timer started twice"
            self.due_s = self.clock.now_s + self.delay_s

        def cancel(self):
            self.cancelled = True

    def __call__(self, delay_s, fn, args):
        timer = ManualTimers.Timer(self, delay_s, fn, args)
        self.timers.append(timer)
        return timer

    def advance(self, dt_s: float) -> None:
        end = self.now_s + dt_s
        while True:
            due = [t for t in self.timers if t.due_s is not None and not t.fired and not t.cancelled and t.due_s <= end]
            if not due:
                break
            timer = min(due, key=lambda t: t.due_s)
            self.now_s = timer.due_s
            timer.fired = True
            timer.fn(*timer.args)
        self.now_s = end


def test_a_burst_runs_only_its_last_call_after_the_quiet_time():
    clock = ManualTimers()
    d = Debouncer(settle_s=0.2, timer=clock)
    calls = []
    for value in (4, 45, 450):  # keystrokes 50 ms apart
        d.call("f", lambda v=value: calls.append((v, clock.now_s)))
        assert d.pending
        clock.advance(0.05)
    assert calls == [] and d.pending  # 0.15 s after the first keystroke, 0.05 s after the last
    clock.advance(0.1 + 0.2 - 0.15 - 1e-9)  # just before the quiet time after the last keystroke
    assert calls == [] and d.pending
    clock.advance(2e-9)
    assert calls == [(450, pytest.approx(0.3, abs=1e-12))] and not d.pending  # the last value, once, 0.2 s after it
    clock.advance(5.0)
    assert calls == [(450, pytest.approx(0.3, abs=1e-12))]  # the replaced keystrokes never run
    assert sum(t.cancelled for t in clock.timers) == 2 and sum(t.fired for t in clock.timers) == 1


def test_a_replaced_timer_that_fires_anyway_does_nothing():
    """threading.Timer.cancel cannot stop a timer already firing: its call must still not run."""
    clock = ManualTimers()
    d = Debouncer(settle_s=0.2, timer=clock)
    calls = []
    d.call("f", lambda: calls.append(4))
    first = clock.timers[0]
    d.call("f", lambda: calls.append(45))
    first.fn(*first.args)  # the first timer fires after all (it was already running)
    assert calls == [] and d.pending
    clock.advance(0.2)
    assert calls == [45] and not d.pending


def test_keys_are_independent():
    clock = ManualTimers()
    d = Debouncer(settle_s=0.1, timer=clock)
    calls = []
    d.call("a", lambda: calls.append(("a", clock.now_s)))
    clock.advance(0.05)
    d.call("b", lambda: calls.append(("b", clock.now_s)))
    clock.advance(0.05)
    assert calls == [("a", 0.1)] and d.pending  # b's call does not delay or replace a's
    clock.advance(0.05)
    assert calls == [("a", 0.1), ("b", pytest.approx(0.15, abs=1e-12))] and not d.pending


def test_the_default_timers_run_the_last_call_of_a_burst_on_their_thread():
    d = Debouncer(settle_s=0.5)
    calls, done = [], threading.Event()
    for value in (4, 45, 450):  # back to back, far less than 0.5 s apart
        d.call("f", lambda v=value: (calls.append((v, threading.current_thread())), done.set()))
        assert d.pending
    assert done.wait(60.0), "the debounced call never ran"  # a hang guard, not a time limit
    thread = calls[0][1]
    assert thread is not threading.current_thread() and thread.daemon
    d.call("g", lambda: done.set())  # a later call of another key, run after the replaced ones would have been
    done.clear()
    assert done.wait(60.0)
    assert [v for v, _ in calls] == [450] and not d.pending
