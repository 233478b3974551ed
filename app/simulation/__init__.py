"""Simulation thread: the loop that owns the Go1 and the network (:mod:`.loop`), the handlers
of the page's commands (:mod:`.handlers`), the features, the probes, the recordings, the clock,
and the client of the live map's worker (:mod:`.intervals`)."""

from __future__ import annotations

from .intervals import LiveIntervals
from .loop import SimulationLoop

__all__ = ["LiveIntervals", "SimulationLoop"]
