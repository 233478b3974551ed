"""Mappings from the eight neuron signals to the eight driven joint angles.

Every mapping takes x (8,) in neuron order (index i is neuron i+1) and returns
joint targets (8,) in rad in the same order: thighs of RL, RR, FR, FL, then calves.

A mapping has ``targets(x (8,), gait, t_s) -> (8,)`` and may have ``targets_batch(xs (m, 8),
gait, t_s (m,)) -> (m, 8)`` for consecutive samples (the simulation calls it once per
network chunk; :func:`mapping_targets` falls back to ``targets`` sample by sample).

- :class:`LinearMapping`: eq. (eq.mapping) of the paper.
- :class:`FittedMapping`: the mapping-function library of Fig. "control_architecture"
  (see :mod:`robots.library`).
- :class:`TopLayerMapping`: section "Top layer for foot trajectory control"
  (see :mod:`robots.library`).
"""

from __future__ import annotations

import numpy as np

from .constants import DRIVEN_JOINTS, JOINT_LIMITS, MAPPING_NAMES

VELOCITY_RAD_PER_S = np.array([JOINT_LIMITS[j].velocity_rad_per_s for j in DRIVEN_JOINTS])

# eq. (eq.mapping): theta_hip = 2.2 (x - 0.38) + 0.76 (neurons 1-4); theta_knee = 0.9 (x - 0.35) - 2.08 (5-8).
LINEAR_GAIN = np.array([2.2] * 4 + [0.9] * 4)
LINEAR_X0 = np.array([0.38] * 4 + [0.35] * 4)
LINEAR_OFFSET_RAD = np.array([0.76] * 4 + [-2.08] * 4)


class NonFiniteTargetError(FloatingPointError):
    """A mapping produced a joint target that is not a finite number."""


class LinearMapping:
    """eq. (eq.mapping): joint angle = gain (x - x0) + offset, per layer."""

    name = "linear"

    def reset(self) -> None:
        pass

    def targets(self, x: np.ndarray, gait: str, t_s: float) -> np.ndarray:
        return LINEAR_GAIN * (np.asarray(x, float) - LINEAR_X0) + LINEAR_OFFSET_RAD

    def targets_batch(self, xs: np.ndarray, gait: str, t_s: np.ndarray) -> np.ndarray:
        """Targets (m, 8) for samples xs (m, 8)."""
        return self.targets(xs, gait, 0.0)


def mapping_targets(mapper, xs: np.ndarray, gait: str, t_s: np.ndarray) -> np.ndarray:
    """Targets (m, 8) of consecutive samples xs (m, 8) at times t_s (m,): the mapper's
    ``targets_batch`` if it has one, else its ``targets(x, gait, t_s)`` sample by sample."""
    batch = getattr(mapper, "targets_batch", None)
    if batch is not None:
        return np.asarray(batch(xs, gait, t_s), float).reshape(xs.shape)
    return np.array([np.asarray(mapper.targets(x, gait, float(t)), float) for x, t in zip(xs, t_s)]).reshape(xs.shape)


def make_mapping(name: str, gait: str = "walk"):
    """The mapping called ``name`` (one of MAPPING_NAMES)."""
    if name == "linear":
        return LinearMapping()
    if name == "fitted":
        from .library import FittedMapping

        return FittedMapping()
    if name == "top_layer":
        from .library import TopLayerMapping

        return TopLayerMapping()
    raise ValueError(f"mapping {name!r}: allowed are {', '.join(MAPPING_NAMES)}")
