"""The PyBullet implementation of the engine: the world of one Go1 (:mod:`.world`)."""

from __future__ import annotations

