"""Planar two-link leg: forward and inverse kinematics in the sagittal plane.

Coordinates in the hip-flexion frame: x forward, z up, origin at the thigh axis.
Go1 conventions (measured): a positive thigh angle swings the foot backward,
the calf angle is negative (the knee bends backward), left and right share signs.
Foot = -(l1 [sin q1, cos q1] + l2 [sin(q1+q2), cos(q1+q2)]) in (x, z).
"""

from __future__ import annotations

import numpy as np

from .constants import CALF_LENGTH_M, THIGH_LENGTH_M


def forward(thigh_rad, calf_rad, l1_m: float = THIGH_LENGTH_M, l2_m: float = CALF_LENGTH_M) -> np.ndarray:
    """Foot (x, z) in metres for thigh and calf angles (broadcasting). Returns shape (..., 2)."""
    q1 = np.asarray(thigh_rad, float)
    q12 = q1 + np.asarray(calf_rad, float)
    x = -l1_m * np.sin(q1) - l2_m * np.sin(q12)
    z = -l1_m * np.cos(q1) - l2_m * np.cos(q12)
    return np.stack([x, z], axis=-1)


class UnreachableError(ValueError):
    """A foot target outside the leg's reach."""


def inverse(foot_xz, l1_m: float = THIGH_LENGTH_M, l2_m: float = CALF_LENGTH_M) -> tuple[np.ndarray, np.ndarray]:
    """(thigh, calf) angles in rad that place the foot at (x, z), knee bent backward (calf < 0).

    ``foot_xz`` has shape (..., 2). Raises :class:`UnreachableError` for points
    outside the annulus |l1 - l2| <= r <= l1 + l2.
    """
    p = np.asarray(foot_xz, float)
    u, v = -p[..., 0], -p[..., 1]  # u = l1 sin q1 + l2 sin q12, v = l1 cos q1 + l2 cos q12
    r2 = u * u + v * v
    cos_q2 = (r2 - l1_m**2 - l2_m**2) / (2.0 * l1_m * l2_m)
    if np.any(np.abs(cos_q2) > 1.0 + 1e-12) or not np.all(np.isfinite(cos_q2)):
        bad = np.sqrt(np.max(r2))
        raise UnreachableError(
            f"foot distance {bad:.4f} m from the hip: reachable range is "
            f"[{abs(l1_m - l2_m):.3f}, {l1_m + l2_m:.3f}] m"
        )
    q2 = -np.arccos(np.clip(cos_q2, -1.0, 1.0))
    q1 = np.arctan2(u, v) - np.arctan2(l2_m * np.sin(q2), l1_m + l2_m * np.cos(q2))
    return q1, q2
