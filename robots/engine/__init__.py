"""The physics engine under the robot: what the robot code needs of one (:mod:`.protocol`:
:class:`PhysicsWorld`, :class:`WorldConfig`, :class:`RobotState`), the engines there are
(:data:`ENGINES`, :data:`DEFAULT_ENGINE`) and :func:`open_world`, which builds a world in one of
them. Only this subpackage calls a physics engine; each engine is a subpackage (:mod:`.pybullet`,
:mod:`.mujoco`)."""

from __future__ import annotations

import functools
import importlib.util

from cpg.paper import check_choice

from .protocol import PhysicsWorld, RobotState, WorldConfig

ENGINES = ("pybullet", "mujoco")
"""The engines a world can be opened in (each a subpackage implementing PhysicsWorld)."""


@functools.lru_cache(maxsize=None)
def engine_installed(name: str) -> bool:
    """Whether the Python package of engine ``name`` (one of ENGINES) is installed (not imported)."""
    return importlib.util.find_spec(name) is not None


DEFAULT_ENGINE = "pybullet" if engine_installed("pybullet") else "mujoco"
"""PyBullet where it is installed, else MuJoCo."""


def check_engine(name: str) -> str:
    """``name`` if it is one of ENGINES and installed, else a one-line ValueError naming the allowed ones."""
    check_choice(name, ENGINES, "engine")
    if not engine_installed(name):
        installed = [e for e in ENGINES if engine_installed(e)]
        raise ValueError(f"engine {name!r} is not installed (pip install {name}); installed are "
                         f"{', '.join(installed) or 'none'} of {', '.join(ENGINES)}")
    return name


def open_world(engine: str, config: WorldConfig) -> PhysicsWorld:
    """A new world of one Go1 in ``engine`` (one of ENGINES), built as ``config`` says."""
    check_engine(engine)
    # imported on first use: an engine is loaded only if opened
    if engine == "mujoco":
        from .mujoco import MuJoCoWorld

        return MuJoCoWorld(config)
    from .pybullet import PyBulletWorld

    return PyBulletWorld(config)


__all__ = ["DEFAULT_ENGINE", "ENGINES", "PhysicsWorld", "RobotState", "WorldConfig", "check_engine",
           "engine_installed", "open_world"]
