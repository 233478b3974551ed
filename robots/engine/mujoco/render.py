"""Camera frames in MuJoCo: :class:`CameraRenderer`, MuJoCo's offscreen renderer (``mujoco.Renderer``;
headless it needs EGL or OSMesa, :mod:`._gl`) with the camera put exactly where the caller
asks (eye, target, up, vertical field of view, near and far planes), and the visual-only meshes
of :meth:`robots.engine.mujoco.world.MuJoCoWorld.draw_mesh` added to the scene as triangles."""

from __future__ import annotations

import math

import mujoco
import numpy as np

NO_GL_MESSAGE = ("the onboard camera in MuJoCo needs an offscreen OpenGL (MUJOCO_GL=egl or osmesa, "
                 "with EGL or OSMesa installed) or the pybullet engine")


class CameraRenderer:
    """An offscreen renderer of one size for one model."""

    def __init__(self, model: mujoco.MjModel, size_px: tuple[int, int]):
        self.size_px = size_px
        width, height = size_px
        try:
            self._renderer = mujoco.Renderer(model, height=height, width=width, max_geom=20000)
        except Exception as exc:  # no GL context: say what is needed, in one line
            raise RuntimeError(f"{NO_GL_MESSAGE} ({type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else ''})") from exc

    def frame(self, data: mujoco.MjData, eye_m, target_m, up, fov_deg: float,
              near_far_m: tuple[float, float], meshes: dict) -> np.ndarray:
        """One RGB frame (height, width, 3) uint8."""
        r = self._renderer
        r.update_scene(data)
        scene = r.scene
        for vertices, indices, rgba in meshes.values():
            _add_triangles(scene, vertices, indices, rgba)
        eye, target = np.asarray(eye_m, float), np.asarray(target_m, float)
        forward = target - eye
        forward /= np.linalg.norm(forward)
        upv = np.asarray(up, float) - np.dot(up, forward) * forward
        upv /= np.linalg.norm(upv)
        near, far = near_far_m
        width, height = self.size_px
        top = near * math.tan(math.radians(fov_deg) / 2)
        for cam in scene.camera:
            cam.pos[:] = eye
            cam.forward[:] = forward
            cam.up[:] = upv
            cam.frustum_center = 0.0
            cam.frustum_width = top * width / height
            cam.frustum_bottom, cam.frustum_top = -top, top
            cam.frustum_near, cam.frustum_far = near, far
            cam.orthographic = 0
        return r.render().copy()

    def close(self) -> None:
        try:
            self._renderer.close()
        except Exception:
            pass


def _add_triangles(scene: mujoco.MjvScene, vertices: np.ndarray, indices: np.ndarray, rgba) -> None:
    """Triangles (a, b, c) as MuJoCo's decor triangles: a unit right triangle mapped by the geom's
    frame, pos = a and columns b - a, c - a and the unit normal."""
    tris = np.asarray(indices).reshape(-1, 3)
    for a_i, b_i, c_i in tris:
        if scene.ngeom >= scene.maxgeom:
            return
        a, b, c = vertices[a_i], vertices[b_i], vertices[c_i]
        e1, e2 = b - a, c - a
        n = np.cross(e1, e2)
        norm = np.linalg.norm(n)
        if norm == 0:
            continue
        mat = np.column_stack([e1, e2, n / norm])
        geom = scene.geoms[scene.ngeom]
        mujoco.mjv_initGeom(geom, mujoco.mjtGeom.mjGEOM_TRIANGLE, np.array([1.0, 1.0, 1.0]), a,
                            mat.ravel(), np.asarray(rgba, np.float32))
        scene.ngeom += 1
