"""The MuJoCo implementation of the engine (:class:`robots.engine.protocol.PhysicsWorld`): the Go1
compiled from the same example-robot-data URDF (:mod:`.model`), a terrain's geoms
(:mod:`.terrain`), the world of one Go1 (:mod:`.world`: :class:`MuJoCoWorld`) and its camera
frames (:mod:`.render`). The only package that imports mujoco (:mod:`._gl` first: the offscreen
OpenGL backend is chosen before mujoco is imported)."""

from __future__ import annotations

from ._gl import BACKEND  # noqa: F401  (MUJOCO_GL before the first import of mujoco)
from .world import MuJoCoWorld

__all__ = ["MuJoCoWorld"]
