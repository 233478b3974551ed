"""The physics engine under the robot: what the robot code needs of one (:mod:`.protocol`:
:class:`PhysicsWorld`, :class:`WorldConfig`, :class:`RobotState`), the engines there are
(:data:`ENGINES`) and :func:`open_world`, which builds a world in one of them. Only this
subpackage calls a physics engine; each engine is a subpackage (:mod:`.pybullet`)."""

from __future__ import annotations

from cpg.paper import check_choice

from .protocol import PhysicsWorld, RobotState, WorldConfig

ENGINES = ("pybullet",)
"""The engines a world can be opened in (each a subpackage implementing PhysicsWorld)."""


def check_engine(name: str) -> str:
    """``name`` if it is one of ENGINES, else a one-line ValueError naming the allowed ones."""
    return check_choice(name, ENGINES, "engine")


def open_world(engine: str, config: WorldConfig) -> PhysicsWorld:
    """A new world of one Go1 in ``engine`` (one of ENGINES), built as ``config`` says."""
    check_engine(engine)
    from .pybullet import PyBulletWorld  # imported on first use: an engine is loaded only if opened

    return PyBulletWorld(config)


__all__ = ["ENGINES", "PhysicsWorld", "RobotState", "WorldConfig", "check_engine", "open_world"]
