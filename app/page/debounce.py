"""Apply what the user settled on, not every keystroke.

viser reports each keystroke of a number field (typing 500 into f^h reports 5, 50 and 500)
and each step of a slider drag. :class:`Debouncer` runs the last call of a burst once the
widget has been quiet for :data:`SETTLE_S`, so typing 500 applies 500 only.
"""

from __future__ import annotations

import threading
from typing import Callable

SETTLE_S = 0.8
"""Quiet time after the last change of a widget before its value is applied."""


class Debouncer:
    """One pending call per key (a widget or a group of widgets), on timer threads."""

    def __init__(self, settle_s: float = SETTLE_S):
        self.settle_s = float(settle_s)
        self._lock = threading.Lock()
        self._timers: dict[str, threading.Timer] = {}

    def call(self, key: str, fn: Callable[[], None]) -> None:
        """Run ``fn`` settle_s from now, unless another call for ``key`` comes first."""
        with self._lock:
            old = self._timers.pop(key, None)
            if old is not None:
                old.cancel()
            timer = threading.Timer(self.settle_s, self._run, (key, fn))
            timer.daemon = True
            self._timers[key] = timer
            timer.start()

    def _run(self, key: str, fn: Callable[[], None]) -> None:
        with self._lock:
            if self._timers.get(key) is not threading.current_thread():
                return  # replaced after this timer fired
            del self._timers[key]
        fn()

    @property
    def pending(self) -> bool:
        """A change waits to be applied (the view must not overwrite the widgets meanwhile)."""
        with self._lock:
            return bool(self._timers)
