"""Mappings from the eight neuron signals to the eight driven joint angles.

Every mapping takes x (8,) in neuron order (index i is neuron i+1) and returns
joint targets (8,) in rad in the same order: thighs of RL, RR, FR, FL, then calves.

A mapping is a :class:`JointMapping`: ``targets(x (8,), gait, t_s) -> (8,)`` and
``targets_batch(xs (m, 8), gait, t_s (m,)) -> (m, 8)`` for consecutive samples (the simulation
calls it once per network chunk). A mapping written sample by sample derives from
:class:`PerSampleMapping`, which supplies ``targets_batch``.

- :class:`LinearMapping`: eq. (eq.mapping) of the paper.
- :class:`FittedMapping`: the mapping-function library of Fig. "control_architecture"
  (see :mod:`robots.mapping.library`).
- :class:`TopLayerMapping`: section "Top layer for foot trajectory control"
  (see :mod:`robots.mapping.top_layer`).
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np

from ..model.constants import DRIVEN_JOINTS, JOINT_LIMITS, check_mapping

VELOCITY_RAD_PER_S = np.array([JOINT_LIMITS[j].velocity_rad_per_s for j in DRIVEN_JOINTS])

# eq. (eq.mapping): theta_hip = 2.2 (x - 0.38) + 0.76 (neurons 1-4); theta_knee = 0.9 (x - 0.35) - 2.08 (5-8).
LINEAR_GAIN = np.array([2.2] * 4 + [0.9] * 4)
LINEAR_X0 = np.array([0.38] * 4 + [0.35] * 4)
LINEAR_OFFSET_RAD = np.array([0.76] * 4 + [-2.08] * 4)


class NonFiniteTargetError(FloatingPointError):
    """A mapping produced a joint target that is not a finite number."""


@runtime_checkable
class JointMapping(Protocol):
    """What :class:`robots.sim.simulation.Go1Simulation` drives its joints with."""

    name: str

    def reset(self) -> None:
        """Forget any state (a new run starts)."""

    def targets(self, x: np.ndarray, gait: str, t_s: float) -> np.ndarray:
        """Joint targets (8,) rad for one network sample x (8,)."""

    def targets_batch(self, xs: np.ndarray, gait: str, t_s: np.ndarray) -> np.ndarray:
        """Targets (m, 8) for consecutive samples xs (m, 8) at times t_s (m,)."""


class PerSampleMapping:
    """Base of a mapping written sample by sample: ``targets_batch`` calls ``targets`` per row."""

    name = "custom"

    def reset(self) -> None:
        pass

    def targets(self, x: np.ndarray, gait: str, t_s: float) -> np.ndarray:
        raise NotImplementedError

    def targets_batch(self, xs: np.ndarray, gait: str, t_s: np.ndarray) -> np.ndarray:
        return np.array([np.asarray(self.targets(x, gait, float(t)), float) for x, t in zip(xs, t_s)]).reshape(xs.shape)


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


def mapping_targets(mapper: JointMapping, xs: np.ndarray, gait: str, t_s: np.ndarray) -> np.ndarray:
    """Targets (m, 8) of consecutive samples xs (m, 8) at times t_s (m,), as floats."""
    return np.asarray(mapper.targets_batch(xs, gait, t_s), float).reshape(xs.shape)


def make_mapping(name: str, gait: str = "walk") -> JointMapping:
    """The mapping called ``name`` (one of MAPPING_NAMES)."""
    check_mapping(name)
    if name == "linear":
        return LinearMapping()
    if name == "fitted":
        from .library import FittedMapping

        return FittedMapping()
    if name == "top_layer":
        from .top_layer import TopLayerMapping

        return TopLayerMapping()
    raise AssertionError(f"mapping {name!r} is in MAPPING_NAMES but has no class")  # pragma: no cover
