"""viser's threads (page callbacks) and the timers' threads (the settled call): apply what the user settled on, not every keystroke.

viser reports each keystroke of a number field (typing 500 into f^h reports 5, 50 and 500)
and each step of a slider drag. :class:`Debouncer` runs the last call of a burst once the
widget has been quiet for :data:`SETTLE_S`, so typing 500 applies 500 only.
"""

from __future__ import annotations

import threading
from typing import Callable, Protocol

SETTLE_S = 0.8
"""Quiet time after the last change of a widget before its value is applied."""


class Timer(Protocol):
    """What :class:`Debouncer` needs of a timer: started once, cancelled at most once."""

    def start(self) -> None: ...

    def cancel(self) -> None: ...


TimerFactory = Callable[[float, Callable[..., None], tuple], Timer]
"""``(delay_s, fn, args)``: a timer that calls ``fn(*args)`` ``delay_s`` after its start."""


def thread_timer(delay_s: float, fn: Callable[..., None], args: tuple) -> threading.Timer:
    """The default :data:`TimerFactory`: a daemon ``threading.Timer`` (wall time)."""
    timer = threading.Timer(delay_s, fn, args)
    timer.daemon = True
    return timer


class Debouncer:
    """One pending call per key (a widget or a group of widgets), on timers (by default
    ``threading.Timer`` threads; ``timer``: another :data:`TimerFactory`, e.g. a test's clock)."""

    def __init__(self, settle_s: float = SETTLE_S, timer: TimerFactory = thread_timer):
        self.settle_s = float(settle_s)
        self._timer = timer
        self._lock = threading.Lock()
        self._timers: dict[str, tuple[object, Timer]] = {}
        """key: (token of the pending call, its timer)."""

    def call(self, key: str, fn: Callable[[], None]) -> None:
        """Run ``fn`` settle_s from now, unless another call for ``key`` comes first."""
        with self._lock:
            old = self._timers.pop(key, None)
            if old is not None:
                old[1].cancel()
            token = object()
            timer = self._timer(self.settle_s, self._run, (key, fn, token))
            self._timers[key] = (token, timer)
            timer.start()

    def _run(self, key: str, fn: Callable[[], None], token: object) -> None:
        with self._lock:
            pending = self._timers.get(key)
            if pending is None or pending[0] is not token:
                return  # replaced after this timer fired
            del self._timers[key]
        fn()

    @property
    def pending(self) -> bool:
        """A change waits to be applied (the view must not overwrite the widgets meanwhile)."""
        with self._lock:
            return bool(self._timers)
