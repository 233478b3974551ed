"""The PyBullet implementation of the engine (:class:`robots.engine.protocol.PhysicsWorld`): the
world of one Go1 (:mod:`.world`: :class:`PyBulletWorld`), a terrain's bodies (:mod:`.terrain`),
camera frames and visual meshes (:mod:`.render`). The only package that imports pybullet
(:mod:`._quiet`); ``p`` is re-exported for tests and benchmarks that inspect PyBullet itself."""

from __future__ import annotations

from ._quiet import pybullet as p
from .terrain import build_terrain
from .world import PyBulletWorld

__all__ = ["PyBulletWorld", "build_terrain", "p"]
