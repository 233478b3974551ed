"""The Go1 and the network stepped together: :class:`Go1Simulation` (:mod:`.simulation`), the
run's samples, fall rule and summary (:mod:`.metrics`), readings and snapshots
(:mod:`.snapshots`) and the turn input (:mod:`.steering`)."""

from __future__ import annotations

from .simulation import Go1Simulation, SimConfig
from .snapshots import RobotState
from .steering import HeadingHold, TURN_LIMIT

__all__ = ["Go1Simulation", "HeadingHold", "RobotState", "SimConfig", "TURN_LIMIT"]
