"""Pictures in PyBullet: a camera's RGB frame (TinyRenderer, no window) and visual-only meshes
(a track's line on the floor), for :class:`robots.engine.pybullet.world.PyBulletWorld`."""

from __future__ import annotations

import numpy as np

from ._quiet import pybullet as p


def render_rgb(client: int, eye_m: np.ndarray, target_m: np.ndarray, up: np.ndarray, fov_deg: float,
               near_far_m: tuple[float, float], size_px: tuple[int, int]) -> np.ndarray:
    """One RGB frame (height, width, 3) uint8 of client's world (getCameraImage, ER_TINY_RENDERER)."""
    width, height = size_px
    view = p.computeViewMatrix(np.asarray(eye_m).tolist(), np.asarray(target_m).tolist(), np.asarray(up).tolist())
    proj = p.computeProjectionMatrixFOV(fov_deg, width / height, *near_far_m)
    img = p.getCameraImage(width, height, view, proj, renderer=p.ER_TINY_RENDERER,
                           flags=p.ER_NO_SEGMENTATION_MASK, physicsClientId=client)
    return np.reshape(np.asarray(img[2], dtype=np.uint8), (height, width, 4))[..., :3]


def draw_mesh(client: int, vertices_m: np.ndarray, indices: np.ndarray, rgba) -> int:
    """A visual-only mesh body (no collision shape: the physics does not see it); its body id."""
    shape = p.createVisualShape(p.GEOM_MESH, vertices=np.asarray(vertices_m).tolist(),
                                indices=np.asarray(indices).tolist(), rgbaColor=list(rgba), physicsClientId=client)
    return p.createMultiBody(0, -1, shape, physicsClientId=client)
