"""Conventions of rotations: the one place that converts quaternion orders.

PyBullet writes quaternions (x, y, z, w); viser writes (w, x, y, z).
"""

from __future__ import annotations

import math

import numpy as np


def xyzw_to_wxyz(q) -> np.ndarray:
    """PyBullet (x, y, z, w) -> viser (w, x, y, z). Accepts shape (4,) or (n, 4)."""
    q = np.asarray(q, dtype=float)
    return np.concatenate([q[..., 3:4], q[..., 0:3]], axis=-1)


def wxyz_to_xyzw(q) -> np.ndarray:
    """viser (w, x, y, z) -> PyBullet (x, y, z, w). Accepts shape (4,) or (n, 4)."""
    q = np.asarray(q, dtype=float)
    return np.concatenate([q[..., 1:4], q[..., 0:1]], axis=-1)


def roll_pitch_yaw_xyzw(q) -> tuple[float, float, float]:
    """Roll, pitch, yaw (rad, Z-Y-X intrinsic, as PyBullet's getEulerFromQuaternion) of an xyzw quaternion."""
    x, y, z, w = (float(v) for v in q)
    roll = math.atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
    sin_pitch = max(-1.0, min(1.0, 2.0 * (w * y - z * x)))
    pitch = math.asin(sin_pitch)
    yaw = math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
    return roll, pitch, yaw
