"""Publisher thread (from the readout, DriveControls.follow): the terrain and the figure-eight track in the 3D scene (issue 13): the terrain as one mesh
over its height map (robots.model.terrain.height_grid), the track as line segments
(robots.features.track.Figure8Track). Drawn from the readout's names only (numpy; no PyBullet).
"""

from __future__ import annotations

import numpy as np
import viser

from robots.model import height_grid, terrain_height_m
from robots.features import make_track

TERRAIN_COLOUR = (196, 178, 140)
TERRAIN_LIFT_M = 0.002
"""The mesh sits this far above the true surface, so its flat parts do not flicker with the ground grid."""
TRACK_COLOUR = (30, 30, 30)
TRACK_LIFT_M = 0.006
TRACK_EVERY = 5
"""Every 5th point of the track's 1 cm polyline: 5 cm segments."""


def grid_mesh(x: np.ndarray, y: np.ndarray, heights: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Vertices (nx ny, 3) and faces (2 (nx-1)(ny-1), 3) of a height map on the grid x (nx,), y (ny,)."""
    nx, ny = heights.shape
    gx, gy = np.meshgrid(x, y, indexing="ij")
    vertices = np.column_stack([gx.ravel(), gy.ravel(), heights.ravel()]).astype(np.float32)
    i, j = np.meshgrid(np.arange(nx - 1), np.arange(ny - 1), indexing="ij")
    a = (i * ny + j).ravel()  # vertex (i, j); its cell's corners a, a + 1 (j + 1), a + ny (i + 1)
    faces = np.concatenate([np.column_stack([a, a + ny, a + ny + 1]), np.column_stack([a, a + ny + 1, a + 1])])
    return vertices, faces.astype(np.uint32)


def track_segments(track: str, terrain: str, seed: int) -> np.ndarray:
    """The track as (m, 2, 3) segments just above the terrain."""
    points = make_track(track).points_m[::TRACK_EVERY]
    z = np.array([terrain_height_m(terrain, px, py, seed) for px, py in points]) + TRACK_LIFT_M
    xyz = np.column_stack([points, z]).astype(np.float32)
    return np.stack([xyz[:-1], xyz[1:]], axis=1)


class TerrainView:
    """Redraws the terrain mesh and the track when the readout names another one."""

    def __init__(self, server: viser.ViserServer, root: str = "/terrain"):
        self.server = server
        self.root = root
        self.shown: tuple[str, int] = ("flat", 0)
        self.shown_track: tuple[str | None, str, int] = (None, "flat", 0)
        self._mesh = None
        self._track = None

    def show(self, terrain: str, seed: int, track: str | None) -> None:
        if (terrain, seed) != self.shown:
            if self._mesh is not None:
                self._mesh.remove()
                self._mesh = None
            x, y, heights = height_grid(terrain, seed)
            if heights.size:
                vertices, faces = grid_mesh(x, y, heights + TERRAIN_LIFT_M)
                self._mesh = self.server.scene.add_mesh_simple(
                    f"{self.root}/surface", vertices, faces, color=TERRAIN_COLOUR, flat_shading=terrain == "steps",
                    side="double", cast_shadow=False, receive_shadow=True)
            self.shown = (terrain, seed)
        if (track, terrain, seed) != self.shown_track:
            if self._track is not None:
                self._track.remove()
                self._track = None
            if track is not None:
                self._track = self.server.scene.add_line_segments(
                    f"{self.root}/track", track_segments(track, terrain, seed), TRACK_COLOUR,
                    thickness=4.0, thickness_units="screen")
            self.shown_track = (track, terrain, seed)
