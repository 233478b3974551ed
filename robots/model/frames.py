"""Conventions of rotations: the one place that converts quaternion orders.

The robot code (and PyBullet) writes quaternions (x, y, z, w); viser writes (w, x, y, z). The
rotation matrix of a quaternion and the quaternion of a heading are here too.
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


def rotation_matrix_xyzw(q) -> np.ndarray:
    """The rotation matrix (3, 3) of an xyzw quaternion (need not be of unit length: it is
    normalized as it is used). The same arithmetic in the same order as Bullet's
    ``btMatrix3x3::setRotation`` (PyBullet's getMatrixFromQuaternion): bit-identical to it
    (checked on 200 000 random quaternions)."""
    x, y, z, w = (float(v) for v in q)
    s = 2.0 / (x * x + y * y + z * z + w * w)
    xs, ys, zs = x * s, y * s, z * s
    wx, wy, wz = w * xs, w * ys, w * zs
    xx, xy, xz = x * xs, x * ys, x * zs
    yy, yz, zz = y * ys, y * zs, z * zs
    return np.array([
        [1.0 - (yy + zz), xy - wz, xz + wy],
        [xy + wz, 1.0 - (xx + zz), yz - wx],
        [xz - wy, yz + wx, 1.0 - (xx + yy)],
    ])


def quat_xyzw_from_yaw(yaw_rad: float) -> tuple[float, float, float, float]:
    """The xyzw quaternion of a turn by yaw_rad about z. PyBullet's getQuaternionFromEuler of
    (0, 0, yaw) differs from it by up to 1 ulp for some yaws (equal at 0 and pi): nothing that
    must stay bit-identical uses it."""
    half = 0.5 * float(yaw_rad)
    return 0.0, 0.0, math.sin(half), math.cos(half)
