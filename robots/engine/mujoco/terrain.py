"""A terrain's geoms in MuJoCo: the engine-neutral geometry of robots.model.terrain (heightfields,
boxes) as static geoms of the world body, with the ground's friction (:mod:`.model`)."""

from __future__ import annotations

import mujoco
import numpy as np

from ...model.terrain import Box, Heightfield, TerrainGeometry
from .model import add_static_geom

HFIELD_BASE_M = 0.1
"""Depth of a heightfield's solid below its lowest point."""


def _heightfield(spec: mujoco.MjSpec, field: Heightfield, name: str) -> None:
    """An hfield asset and its geom: MuJoCo spans x over the columns and y over the rows
    (data[row * ncol + col]) on [-size_x, size_x] x [-size_y, size_y] around the geom, heights
    pos_z + data * size_z with data in [0, 1]."""
    x, y, heights = field.x_m, field.y_m, np.asarray(field.heights_m, float)
    low, high = float(heights.min()), float(heights.max())
    span = max(high - low, 1e-9)
    data = ((heights - low) / span).T  # (ny, nx): rows along y
    spec.add_hfield(name=name, nrow=int(y.size), ncol=int(x.size),
                    size=[0.5 * float(x[-1] - x[0]), 0.5 * float(y[-1] - y[0]), span, HFIELD_BASE_M],
                    userdata=data.ravel().tolist())
    add_static_geom(spec, mujoco.mjtGeom.mjGEOM_HFIELD, [0.5 * (x[0] + x[-1]), 0.5 * (y[0] + y[-1]), low],
                    [0.0, 0.0, 0.0], name=f"{name} geom", hfieldname=name)


def _box(spec: mujoco.MjSpec, box: Box) -> None:
    add_static_geom(spec, mujoco.mjtGeom.mjGEOM_BOX, box.centre_m, box.half_extents_m)


def build_terrain(spec: mujoco.MjSpec, geometry: TerrainGeometry) -> None:
    """Add ``geometry`` to ``spec`` (heightfields, then boxes), static, with the ground's friction."""
    for k, field in enumerate(geometry.heightfields):
        _heightfield(spec, field, f"terrain hfield {k}")
    for box in geometry.boxes:
        _box(spec, box)
