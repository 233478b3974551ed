"""viser's threads (page messages) and the publisher thread (the loop's), under one lock: the page's message line: the newer of the page's own message (a rejected input, an
export) and the loop's (a perturbation, a fall, an error), until it is MESSAGE_HOLD_S old in
playing time (the pause does not age it).
Shown literally (app.protocol.text.literal): messages quote what the user typed or uploaded. The line
has a fixed height (app.view.layout.MESSAGE_HEIGHT_PX): a message never moves the buttons below it."""

from __future__ import annotations

import math
import threading
import time

import viser

from ..view.layout import MESSAGE_HEIGHT_PX, fixed_height
from ..protocol.readout import MESSAGE_HOLD_S
from ..protocol.text import literal


class MessageLine:
    """One markdown handle, written from viser's callback threads and the publisher thread.

    A message's age counts only while the run plays (its readouts say so): a perturbation's
    message given while paused stays until the run has played ``hold_s`` past it."""

    def __init__(self, handle: viser.GuiMarkdownHandle, hold_s: float = MESSAGE_HOLD_S):
        self.handle = handle
        self.hold_s = hold_s
        self.page = ("", -math.inf)
        self.loop = ("", -math.inf)
        """(text, perf_counter time its age counts from) of the page's and the loop's message."""
        self._loop_given = ("", -math.inf)
        self._paused_at: float | None = None
        self._lock = threading.Lock()
        self.handle.content = fixed_height(" ", MESSAGE_HEIGHT_PX)

    def say(self, text: str) -> None:
        """A message of the page: shown now, for ``hold_s`` of playing."""
        with self._lock:
            self.page = (text, time.perf_counter())
        self.show()

    def show(self, loop_text: str = "", loop_s: float = -math.inf, playing: bool | None = None) -> None:
        """Show the newer message (``loop_text``, set at perf_counter ``loop_s``, if newer);
        ``playing``: whether the run plays now (None: as last said)."""
        with self._lock:
            now = time.perf_counter()
            if loop_text and (loop_text, loop_s) != self._loop_given:
                self._loop_given = (loop_text, loop_s)
                self.loop = (loop_text, loop_s)
            if playing is False and self._paused_at is None:
                self._paused_at = now
            elif playing and self._paused_at is not None:  # the pause did not age them
                paused_at, self._paused_at = self._paused_at, None
                self.page, self.loop = ((text, since + now - max(paused_at, since)) for text, since in (self.page, self.loop))
            text, since = max(self.page, self.loop, key=lambda m: m[1])
            if (self._paused_at if self._paused_at is not None else now) - since > self.hold_s:
                text = ""
            content = fixed_height(f"**{literal(text)}**" if text else " ", MESSAGE_HEIGHT_PX)
            if content != self.handle.content:
                self.handle.content = content
