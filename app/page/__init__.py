"""The page: widgets and their callbacks (viser's threads). Callbacks write commands into the
queue of :mod:`app.protocol`; nothing here touches the simulation's objects."""

from __future__ import annotations

