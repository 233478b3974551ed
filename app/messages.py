"""The page's message line: the newer of the page's own message (a rejected input, an
export) and the loop's (a perturbation, a fall, an error), until it is MESSAGE_HOLD_S old.
Shown literally (app.text.literal): messages quote what the user typed or uploaded. The line
has a fixed height (app.layout.MESSAGE_HEIGHT_PX): a message never moves the buttons below it."""

from __future__ import annotations

import math
import threading
import time
import traceback

import viser

from .layout import MESSAGE_HEIGHT_PX, fixed_height
from .readout import MESSAGE_HOLD_S
from .text import literal


class MessageLine:
    """One markdown handle, written from viser's callback threads and the publisher thread."""

    def __init__(self, handle: viser.GuiMarkdownHandle):
        self.handle = handle
        self.page = ("", -math.inf)
        self.loop = ("", -math.inf)
        self._lock = threading.Lock()
        self.handle.content = fixed_height(" ", MESSAGE_HEIGHT_PX)

    def say(self, text: str) -> None:
        """A message of the page: shown now, for MESSAGE_HOLD_S."""
        with self._lock:
            self.page = (text, time.perf_counter())
        self.show()

    def show(self, loop_text: str = "", loop_s: float = -math.inf) -> None:
        """Show the newer message (``loop_text``, set at perf_counter ``loop_s``, if newer)."""
        with self._lock:
            if loop_text:
                self.loop = (loop_text, loop_s)
            text, since = max(self.page, self.loop, key=lambda m: m[1])
            if time.perf_counter() - since > MESSAGE_HOLD_S:
                text = ""
            content = fixed_height(f"**{literal(text)}**" if text else " ", MESSAGE_HEIGHT_PX)
            if content != self.handle.content:
                self.handle.content = content


def error_text(exc: BaseException) -> str:
    """An exception as one line for the message line: its type, its text and where it was raised."""
    text = f"{type(exc).__name__}: {exc}"
    where = traceback.extract_tb(exc.__traceback__)[-1] if exc.__traceback__ else None
    if where is not None:
        text += f" ({where.filename.rsplit('/', 1)[-1]}:{where.lineno})"
    return text
