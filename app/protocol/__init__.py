"""Any thread: what the threads share: the commands the page sends (:mod:`.commands`, :mod:`.feature_commands`),
the settings (:mod:`.settings`), the validators of what the page sends (:mod:`.checks`), the readout
the loop hands the view (:mod:`.readout`), the live map's progress (:mod:`.live_map`) and text for
the page (:mod:`.text`). It imports no other room."""

from __future__ import annotations

from .live_map import MapProgress, MapRequest
from .settings import Settings

__all__ = ["MapProgress", "MapRequest", "Settings"]
