"""The top-layer mapping (section "Top layer for foot trajectory control").

Only hip neurons 1-4 are read; each gives its leg's phase, a trajectory shape gives the
foot position, inverse kinematics the hip and knee angles.
"""

from __future__ import annotations

import numpy as np

from ..model import kinematics
from ..model.constants import DRIVEN_LOWER_RAD, DRIVEN_UPPER_RAD
from .library import PhaseTracker, gait_library, monotonized_phase
from .trajectories import GAIT_TRAJECTORIES, TRAJECTORY_SHAPES, FootTrajectory


class TopLayerMapping:
    """Hip neurons 1-4 give each leg's cycle fraction; the foot path and IK give both joints."""

    name = "top_layer"

    def __init__(self, shape: str = "half_ellipse", trajectory: FootTrajectory | None = None):
        if shape not in TRAJECTORY_SHAPES:
            raise ValueError(f"shape {shape!r}: allowed are {', '.join(TRAJECTORY_SHAPES)}")
        self.shape = shape
        self.trajectory = trajectory
        self.tracker = PhaseTracker()

    def reset(self) -> None:
        self.tracker.reset()

    def path(self, gait: str) -> FootTrajectory:
        base = self.trajectory if self.trajectory is not None else GAIT_TRAJECTORIES[gait]
        return FootTrajectory(base.stride_m, base.clearance_m, base.hip_height_m, base.duty, base.x_centre_m, self.shape)

    def targets(self, x: np.ndarray, gait: str, t_s: float) -> np.ndarray:
        return self.targets_batch(np.asarray(x, float)[None], gait, np.array([t_s]))[0]

    def targets_batch(self, xs: np.ndarray, gait: str, t_s: np.ndarray) -> np.ndarray:
        """Targets (m, 8) for consecutive samples xs (m, 8) of one gait."""
        lib = gait_library(gait)
        xs = np.asarray(xs, float)
        rising = self.tracker.update_batch(xs)
        phase = monotonized_phase(xs[:, :4], rising[:, :4], lib.x_min[:4], lib.x_max[:4])
        cycles = np.stack([lib.cycle_of(i, phase[:, i]) for i in range(4)], axis=1)  # (m, 4)
        q1, q2 = kinematics.inverse(self._path(gait).foot_xz(cycles))
        return np.clip(np.concatenate([q1, q2], axis=1), DRIVEN_LOWER_RAD, DRIVEN_UPPER_RAD)

    def _path(self, gait: str) -> FootTrajectory:
        cache = self.__dict__.setdefault("_paths", {})
        key = (gait, self.shape, self.trajectory)
        if key not in cache:
            cache[key] = self.path(gait)
        return cache[key]
