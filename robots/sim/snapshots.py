"""What a :class:`robots.sim.simulation.Go1Simulation` gives out at one instant: a reading of the robot and
the network (:class:`RobotState`, whose home is :mod:`robots.engine.protocol`) and a saved simulation
to go back to (:class:`SimSnapshot`: :func:`save`, :func:`restore`, :func:`drop`)."""

from __future__ import annotations

import copy
from dataclasses import dataclass
from typing import Sequence

from ..engine import PhysicsWorld, RobotState  # noqa: F401 (RobotState: re-exported, its home is robots.engine)


@dataclass
class SimSnapshot:
    """Everything a :class:`robots.sim.simulation.Go1Simulation` needs to go on from ``t_s`` exactly as it
    would have: the engine's in-memory state (``engine_state``, saved in ``world``), and copies of the
    network (state, clock, transition status), the mapping's phase tracker, the metrics and the trace."""

    t_s: float
    engine_state: object
    world: PhysicsWorld
    fields: dict


def save(world: PhysicsWorld, t_s: float, owner: object, field_names: Sequence[str]) -> SimSnapshot:
    """The engine's state of ``world`` and deep copies of owner's fields, at t_s."""
    state = world.save_state()
    fields = {name: copy.deepcopy(getattr(owner, name)) for name in field_names}
    return SimSnapshot(t_s, state, world, fields)


def restore(world: PhysicsWorld, snap: SimSnapshot, owner: object) -> None:
    """Back to snap in ``world``: the engine's state, and fresh deep copies of the fields into owner."""
    if snap.world is not world:
        raise ValueError("snapshot belongs to another simulation (physics world)")
    world.restore_state(snap.engine_state)
    for name, value in snap.fields.items():
        setattr(owner, name, copy.deepcopy(value))


def drop(world: PhysicsWorld, snap: SimSnapshot) -> None:
    """Free the engine's memory of a snapshot of ``world`` (nothing for another world's)."""
    if snap.world is world:
        world.drop_state(snap.engine_state)
