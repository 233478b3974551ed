"""viser's threads (page callbacks): the page, widgets and their callbacks. Callbacks write commands into the
queue of :mod:`app.protocol`; nothing here touches the simulation's objects."""

from __future__ import annotations

