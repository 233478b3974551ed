"""A terrain's bodies in PyBullet: the engine-neutral geometry of robots.model.terrain
(heightfields, boxes) built from PyBullet's own shapes, with the ground's friction."""

from __future__ import annotations

from ...model.constants import GROUND_FRICTION
from ...model.terrain import Box, Heightfield, TerrainGeometry
from ._quiet import pybullet as p

MAX_COMPOUND_SHAPES = 16
"""PyBullet keeps at most this many shapes of one createCollisionShapeArray (measured: the rest are dropped)."""


def _heightfield(client: int, field: Heightfield) -> int:
    """A static heightfield body of ``field``, in world place.

    PyBullet centres a heightfield on its grid in x and y and on (min + max) / 2 in z, and
    reads the data as ``data[i + j nx]``, i along x (measured with rayTest)."""
    x, y, heights = field.x_m, field.y_m, field.heights_m
    nx, ny = heights.shape
    shape = p.createCollisionShape(
        p.GEOM_HEIGHTFIELD, meshScale=[float(x[1] - x[0]), float(y[1] - y[0]), 1.0],
        heightfieldData=heights.T.ravel().tolist(), numHeightfieldRows=nx, numHeightfieldColumns=ny,
        physicsClientId=client,
    )
    centre = [0.5 * (x[0] + x[-1]), 0.5 * (y[0] + y[-1]), 0.5 * (heights.min() + heights.max())]
    return p.createMultiBody(0, shape, basePosition=centre, physicsClientId=client)


def _boxes(client: int, boxes: tuple[Box, ...]) -> list[int]:
    """Static bodies of the boxes, compound shapes of up to MAX_COMPOUND_SHAPES each (in order)."""
    bodies = []
    for start in range(0, len(boxes), MAX_COMPOUND_SHAPES):
        group = boxes[start:start + MAX_COMPOUND_SHAPES]
        shape = p.createCollisionShapeArray(
            [p.GEOM_BOX] * len(group),
            halfExtents=[list(box.half_extents_m) for box in group],
            collisionFramePositions=[list(box.centre_m) for box in group],
            physicsClientId=client,
        )
        bodies.append(p.createMultiBody(0, shape, basePosition=[0, 0, 0], physicsClientId=client))
    return bodies


def build_terrain(client: int, geometry: TerrainGeometry) -> list[int]:
    """Build ``geometry`` in PyBullet client ``client`` (heightfields, then boxes), each body with
    the ground's friction; the body ids (none for flat ground)."""
    bodies = [_heightfield(client, field) for field in geometry.heightfields] + _boxes(client, geometry.boxes)
    for body in bodies:
        p.changeDynamics(body, -1, lateralFriction=GROUND_FRICTION, physicsClientId=client)
    return bodies

