"""app.page.debounce.Debouncer: a burst of calls runs its last one, once, after the quiet time."""

import threading
import time

from app.page.debounce import Debouncer


def test_a_burst_runs_only_its_last_call_after_the_quiet_time():
    d = Debouncer(settle_s=0.2)
    calls, done = [], threading.Event()
    t0 = time.perf_counter()
    for value in (4, 45, 450):  # keystrokes 50 ms apart
        d.call("f", lambda v=value: (calls.append((v, time.perf_counter() - t0)), done.set()))
        assert d.pending
        time.sleep(0.05)
    assert done.wait(2.0)
    time.sleep(0.3)
    assert [v for v, _ in calls] == [450] and calls[0][1] >= 0.1 + 0.2 - 0.02
    assert not d.pending


def test_keys_are_independent():
    d = Debouncer(settle_s=0.1)
    calls = []
    d.call("a", lambda: calls.append("a"))
    d.call("b", lambda: calls.append("b"))
    time.sleep(0.4)
    assert sorted(calls) == ["a", "b"]
