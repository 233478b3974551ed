"""The designed foot trajectories of the mapping-function library and of the top layer.

Paper Fig. "control_architecture"(b) shows the five gaits' foot paths only as pictures;
:class:`FootTrajectory` is our design of them, in the hip frame, as a function of the
cycle fraction, and :data:`GAIT_TRAJECTORIES` the path of each gait.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from types import MappingProxyType
from typing import Mapping

import numpy as np

from cpg.paper import GAIT_NAMES, check_covers


TRAJECTORY_SHAPES = ("half_ellipse", "ellipse", "rectangle", "triangle")


@dataclass(frozen=True)
class FootTrajectory:
    """A closed foot path in the hip frame (x forward, z up), as a function of the cycle fraction.

    Stance (the first ``duty`` of the cycle) moves the foot backward along the ground
    line z = -hip_height_m from +stride/2 to -stride/2 around ``x_centre_m``; swing
    brings it forward, raised by up to ``clearance_m``, along the chosen shape.
    """

    stride_m: float = 0.14
    clearance_m: float = 0.05
    hip_height_m: float = 0.20
    """Paper Fig. "control_architecture"(b): the hip at (0, 20) above the ground line."""
    duty: float = 0.5
    x_centre_m: float = 0.0
    shape: str = "half_ellipse"

    def __post_init__(self) -> None:
        if self.shape not in TRAJECTORY_SHAPES:
            raise ValueError(f"shape {self.shape!r}: allowed are {', '.join(TRAJECTORY_SHAPES)}")
        checks = {
            "stride_m": (0.0, 0.3), "clearance_m": (0.0, 0.12), "hip_height_m": (0.12, 0.38),
            "duty": (0.05, 0.95), "x_centre_m": (-0.15, 0.15),
        }
        for name, (low, high) in checks.items():
            v = getattr(self, name)
            if not (math.isfinite(v) and low <= v <= high):
                raise ValueError(f"{name} = {v}: allowed range is [{low}, {high}]")

    def foot_xz(self, cycle) -> np.ndarray:
        """Foot (x, z) at cycle fraction(s) in [0, 1) (wrapped). Shape (..., 2)."""
        u = np.mod(np.asarray(cycle, float), 1.0)
        half = 0.5 * self.stride_m
        ground = -self.hip_height_m
        stance = u < self.duty
        a = np.where(stance, u / self.duty, (u - self.duty) / (1.0 - self.duty))  # 0..1 within the part
        x = np.empty_like(u)
        z = np.empty_like(u)
        if self.shape == "ellipse":
            # Stance: lower half of an ellipse (front to back), swing: its upper half.
            ang = np.where(stance, math.pi * a, math.pi + math.pi * a)  # 0..pi stance, pi..2pi swing
            x = self.x_centre_m + half * np.cos(ang)
            z = ground + 0.5 * self.clearance_m * (1.0 - np.sin(ang))
            return np.stack([x, z], axis=-1)
        # Stance: straight line backward on the ground (common to the other shapes).
        x_st = self.x_centre_m + half - self.stride_m * a
        if self.shape == "half_ellipse":
            ang = math.pi * a
            x_sw = self.x_centre_m - half * np.cos(ang)
            z_sw = ground + self.clearance_m * np.sin(ang)
        elif self.shape == "rectangle":
            # lift (first quarter), carry forward (middle half), lower (last quarter)
            lift = np.clip(a / 0.25, 0, 1)
            carry = np.clip((a - 0.25) / 0.5, 0, 1)
            lower = np.clip((a - 0.75) / 0.25, 0, 1)
            ease = lambda v: 0.5 - 0.5 * np.cos(math.pi * v)  # noqa: E731
            x_sw = self.x_centre_m - half + self.stride_m * ease(carry)
            z_sw = ground + self.clearance_m * (ease(lift) - ease(lower))
        else:  # triangle: straight up-forward to the apex at mid-stride, straight down-forward
            ease = 0.5 - 0.5 * np.cos(math.pi * a)
            x_sw = self.x_centre_m - half + self.stride_m * ease
            z_sw = ground + self.clearance_m * (1.0 - np.abs(2.0 * ease - 1.0))
        x = np.where(stance, x_st, x_sw)
        z = np.where(stance, ground, z_sw)
        return np.stack([x, z], axis=-1)


# Our design of the five gaits' foot trajectories (the paper shows them only as a figure).
# The same path for the four two-beat and one-beat gaits; the four-beat walk keeps three
# feet on the ground (duty 0.75) and takes a shorter step.
GAIT_TRAJECTORIES: Mapping[str, FootTrajectory] = MappingProxyType(check_covers(
    {
        "walk": FootTrajectory(stride_m=0.10, clearance_m=0.04, duty=0.75),
        "trot": FootTrajectory(),
        "pace": FootTrajectory(),
        "bound": FootTrajectory(),
        "pronk": FootTrajectory(),
    },
    GAIT_NAMES, "foot trajectories"))
