"""What the threads share: the commands the page sends (:mod:`.commands`, :mod:`.feature_commands`),
the settings (:mod:`.settings`), the validators of what the page sends (:mod:`.checks`), the readout
the loop hands the view (:mod:`.readout`) and user text shown literally (:mod:`.text`). Any thread."""

from __future__ import annotations

from .settings import Settings

__all__ = ["Settings"]
