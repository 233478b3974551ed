"""Terrains beside the flat ground (issue 13): a slope with an uphill and a downhill part, a
field of small steps, a rough heightfield, seeded by ``SimConfig.seed``; given to the physics
engine as geometry (:func:`terrain_geometry`: heightfields and boxes), which it builds.

The robot starts at the origin facing +x; every terrain leaves the ground flat for
x < :data:`START_CLEAR_M` and lies on the ground plane (its edges at height 0), so
a world (:class:`robots.engine.PhysicsWorld`) keeps its plane and adds the terrain's bodies.
:func:`terrain_height_m` is the height the terrain was built with (the slope's profile,
for tests and plots), :func:`height_grid` the whole terrain as a height map (to draw),
:func:`terrain_geometry` what an engine builds.

- ``slope``: :data:`SLOPE` -- flat run-up, uphill, plateau, downhill, flat (the authors'
  reflex demo also alternates slopes and flat boxes; the lengths and angle here are ours).
- ``steps``: a grid of square blocks, each of a seeded height in [0, STEP_MAX_HEIGHT_M].
- ``rough``: a heightfield of seeded heights in [0, ROUGH_MAX_HEIGHT_M] on a ROUGH_CELL_M grid.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from cpg.paper import check_choice

TERRAIN_NAMES = ("flat", "slope", "steps", "rough")
START_CLEAR_M = 1.0
"""Every terrain is flat ground for x below this (the robot stands and starts there)."""
TERRAIN_HALF_WIDTH_M = 2.0
"""Terrains span |y| <= this."""


def check_terrain(name: str) -> str:
    """``name`` if it is one of TERRAIN_NAMES, else a one-line ValueError."""
    return check_choice(name, TERRAIN_NAMES, "terrain")


@dataclass(frozen=True)
class SlopeProfile:
    """The slope terrain along x: flat until ``start_m``, up at ``angle_deg`` over ``ramp_m``
    (horizontal), a plateau of ``plateau_m``, down over ``ramp_m``, flat again; each of the four
    creases rounded over ``blend_m`` (the profile averaged over a window of that width)."""

    start_m: float = 1.5
    ramp_m: float = 1.5
    plateau_m: float = 3.0
    angle_deg: float = 6.5
    """Our fitted walk climbs 6.5 degrees at 0.2 m/s; at 7.5 it needs 25 s for 2 m, at 10 it stalls."""
    blend_m: float = 0.6
    """Sharp, the crest stalls our walk (measured: 13 s for 0.6 m past it)."""

    @property
    def rise_m(self) -> float:
        return self.ramp_m * math.tan(math.radians(self.angle_deg))

    @property
    def parts_m(self) -> dict[str, tuple[float, float]]:
        """The x range of each part: up, plateau, down."""
        up_end = self.start_m + self.ramp_m
        down_start = up_end + self.plateau_m
        return {"up": (self.start_m, up_end), "plateau": (up_end, down_start),
                "down": (down_start, down_start + self.ramp_m)}

    @property
    def span_m(self) -> tuple[float, float]:
        """The x range where the surface is not flat at 0."""
        return self.start_m - self.blend_m / 2, self.parts_m["down"][1] + self.blend_m / 2

    def height_m(self, x_m) -> np.ndarray:
        """Height of the surface at x (array): the piecewise linear profile, a sum of ramps
        s_k relu(x - x_k) at its four creases, averaged over a window of blend_m (each crease
        becomes a parabola over blend_m)."""
        parts = self.parts_m
        slope = math.tan(math.radians(self.angle_deg))
        creases = ((parts["up"][0], slope), (parts["up"][1], -slope), (parts["down"][0], -slope),
                   (parts["down"][1], slope))
        x = np.asarray(x_m, float)
        half = self.blend_m / 2
        height = np.zeros_like(x)
        for x_k, s_k in creases:
            u = x - x_k
            if half > 0:
                ramp = np.where(u <= -half, 0.0, np.where(u >= half, u, (u + half) ** 2 / (2 * self.blend_m)))
            else:
                ramp = np.maximum(u, 0.0)
            height += s_k * ramp
        return np.clip(height, 0.0, None)

    def part_at(self, x_m: float) -> str:
        """"flat", "up", "plateau" or "down" at x."""
        for name, (lo, hi) in self.parts_m.items():
            if lo <= x_m < hi:
                return name
        return "flat"


SLOPE = SlopeProfile()
SLOPE_CELL_M = 0.05
"""Heightfield spacing along x of the slope."""

STEP_SIZE_M = 0.3
"""Side of one block of the step field."""
STEP_MAX_HEIGHT_M = 0.03
STEP_FIELD_M = (START_CLEAR_M, 7.0)
"""x range of the step field."""

ROUGH_CELL_M = 0.1
ROUGH_MAX_HEIGHT_M = 0.03
ROUGH_FIELD_M = (START_CLEAR_M, 9.0)
"""x range of the rough heightfield."""


def _grid(x_range_m: tuple[float, float], cell_x_m: float, cell_y_m: float) -> tuple[np.ndarray, np.ndarray]:
    nx = int(round((x_range_m[1] - x_range_m[0]) / cell_x_m)) + 1
    ny = int(round(2 * TERRAIN_HALF_WIDTH_M / cell_y_m)) + 1
    return (x_range_m[0] + cell_x_m * np.arange(nx),
            -TERRAIN_HALF_WIDTH_M + cell_y_m * np.arange(ny))


def _slope_heights() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Grid x (nx,), y (ny,) and heights (nx, ny) of the slope: SLOPE's profile along x, every SLOPE_CELL_M."""
    x, y = _grid(SLOPE.span_m, SLOPE_CELL_M, TERRAIN_HALF_WIDTH_M / 4)
    return x, y, np.repeat(SLOPE.height_m(x)[:, None], y.size, axis=1)


@functools.lru_cache(maxsize=8)
def _rough_heights(seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Grid x (nx,), y (ny,) and heights (nx, ny) of the rough field: seeded uniform, 0 at its edges."""
    x, y = _grid(ROUGH_FIELD_M, ROUGH_CELL_M, ROUGH_CELL_M)
    heights = np.random.default_rng(seed).uniform(0.0, ROUGH_MAX_HEIGHT_M, (x.size, y.size))
    heights[[0, -1], :] = 0.0
    heights[:, [0, -1]] = 0.0
    for a in (x, y, heights):
        a.flags.writeable = False
    return x, y, heights


@functools.lru_cache(maxsize=8)
def _step_heights(seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Block centres x (nx,), y (ny,) and heights (nx, ny) of the step field, seeded uniform."""
    lo, hi = STEP_FIELD_M
    nx = int(round((hi - lo) / STEP_SIZE_M))
    ny = int(round(2 * TERRAIN_HALF_WIDTH_M / STEP_SIZE_M))
    x = lo + STEP_SIZE_M * (np.arange(nx) + 0.5)
    y = -TERRAIN_HALF_WIDTH_M + STEP_SIZE_M * (np.arange(ny) + 0.5)
    heights = np.random.default_rng(seed).uniform(0.0, STEP_MAX_HEIGHT_M, (nx, ny))
    for a in (x, y, heights):
        a.flags.writeable = False
    return x, y, heights


def terrain_height_m(name: str, x_m: float, y_m: float, seed: int = 0) -> float:
    """The height the terrain ``name`` was built with at (x, y): the slope's profile, the step
    block's top, or the rough field bilinear in its cell (PyBullet's triangles may differ
    inside a cell by up to the cell's height difference)."""
    check_terrain(name)
    if name == "flat" or abs(y_m) > TERRAIN_HALF_WIDTH_M:
        return 0.0
    if name == "slope":
        return float(SLOPE.height_m(x_m))
    if name == "steps":
        x, y, heights = _step_heights(seed)
        i = int(math.floor((x_m - STEP_FIELD_M[0]) / STEP_SIZE_M))
        j = int(math.floor((y_m + TERRAIN_HALF_WIDTH_M) / STEP_SIZE_M))
        inside = 0 <= i < x.size and 0 <= j < y.size
        return float(heights[i, j]) if inside else 0.0
    x, y, heights = _rough_heights(seed)
    if not x[0] <= x_m <= x[-1]:
        return 0.0
    fx = min((x_m - x[0]) / ROUGH_CELL_M, x.size - 1.000001)
    fy = min((y_m - y[0]) / ROUGH_CELL_M, y.size - 1.000001)
    i, j = int(fx), int(fy)
    u, v = fx - i, fy - j  # bilinear in the cell
    h = heights
    return float((1 - u) * (1 - v) * h[i, j] + u * (1 - v) * h[i + 1, j] + (1 - u) * v * h[i, j + 1] + u * v * h[i + 1, j + 1])


def height_grid(name: str, seed: int = 0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The terrain as a height map to draw: x (nx,), y (ny,), heights (nx, ny) in m, over the part
    that is not flat (empty arrays for flat). The slope and the rough field on the grids they were
    built on; the step field at a tenth of a block, so its edges show."""
    check_terrain(name)
    if name == "flat":
        return np.zeros(0), np.zeros(0), np.zeros((0, 0))
    if name == "slope":
        return _slope_heights()
    if name == "rough":
        x, y, heights = _rough_heights(seed)
        return x.copy(), y.copy(), heights.copy()
    _, _, blocks = _step_heights(seed)
    sub = 10
    x = STEP_FIELD_M[0] + STEP_SIZE_M * (np.arange(blocks.shape[0] * sub) + 0.5) / sub
    y = -TERRAIN_HALF_WIDTH_M + STEP_SIZE_M * (np.arange(blocks.shape[1] * sub) + 0.5) / sub
    return x, y, np.repeat(np.repeat(blocks, sub, axis=0), sub, axis=1)


@dataclass(frozen=True)
class Heightfield:
    """A heightfield in world place: heights ``heights_m`` (nx, ny) on the grid ``x_m`` (nx,),
    ``y_m`` (ny,), evenly spaced, heights[i, j] at (x[i], y[j])."""

    x_m: np.ndarray
    y_m: np.ndarray
    heights_m: np.ndarray


@dataclass(frozen=True)
class Box:
    """A static box in world place: its centre and half extents along x, y, z (m)."""

    centre_m: tuple[float, float, float]
    half_extents_m: tuple[float, float, float]


@dataclass(frozen=True)
class TerrainGeometry:
    """A terrain as an engine builds it on the ground plane: heightfields and boxes, in this order."""

    heightfields: tuple[Heightfield, ...] = ()
    boxes: tuple[Box, ...] = ()


def _step_boxes(seed: int) -> tuple[Box, ...]:
    """The blocks of the step field standing on the ground (those higher than 0.1 mm), x-major."""
    x, y, heights = _step_heights(seed)
    half = 0.5 * STEP_SIZE_M
    return tuple(
        Box((float(x[i]), float(y[j]), float(0.5 * heights[i, j])), (half, half, float(0.5 * heights[i, j])))
        for i in range(x.size) for j in range(y.size) if heights[i, j] > 1e-4
    )


def terrain_geometry(name: str, seed: int = 0) -> TerrainGeometry:
    """Terrain ``name`` (seeded) as geometry for an engine to build (robots.engine); none for flat."""
    check_terrain(name)
    if name == "flat":
        return TerrainGeometry()
    if name == "slope":
        return TerrainGeometry(heightfields=(Heightfield(*_slope_heights()),))
    if name == "rough":
        return TerrainGeometry(heightfields=(Heightfield(*_rough_heights(seed)),))
    return TerrainGeometry(boxes=_step_boxes(seed))
