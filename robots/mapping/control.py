"""Joint targets of the eight driven joints from the neuron signals, before the PD loop tracks them.

A mapping (:mod:`robots.mapping.mappings`) turns the neurons into angles; here they start softly
from the standing pose (:data:`START_RAMP_S`), a non-finite target stops the chunk with a
message, and no target moves faster than the joint's velocity limit allows.
"""

from __future__ import annotations

import numpy as np

from ..model.constants import DRIVEN_JOINTS, STAND_POSE_RAD
from .mappings import JointMapping, mapping_targets

START_RAMP_S = 1.0
"""Joint targets blend from the standing pose to the mapped neuron signals over this time
(raised cosine), so the network's start-up transient (x_1 = 1 at t = 0, Table "initial
state") does not throw the robot over."""


def stand_targets() -> np.ndarray:
    """The standing pose of the driven joints (8,): four thighs, then four calves."""
    return np.array([STAND_POSE_RAD["thigh"]] * 4 + [STAND_POSE_RAD["calf"]] * 4)


def mapped_targets(
    mapper: JointMapping, xs: np.ndarray, gait: str, t_s: np.ndarray, start_ramp_s: float, standing: bool = False
) -> tuple[np.ndarray, str | None]:
    """Joint targets (k, 8) at times t_s (m,) of network states xs (m, 8), and an error message
    if row k (k < m) was not finite. ``standing``: the standing pose whatever the neurons."""
    m = xs.shape[0]
    stand = stand_targets()
    if standing:
        raw = np.broadcast_to(stand, (m, 8))
    else:
        raw = mapping_targets(mapper, xs, gait, t_s)
        ramp = t_s < start_ramp_s
        if ramp.any():  # soft start from the standing pose (raised cosine)
            w = 0.5 - 0.5 * np.cos(np.pi * t_s[ramp] / start_ramp_s)
            raw = raw.copy()
            raw[ramp] = stand + w[:, None] * (raw[ramp] - stand)
    error = None
    finite = np.isfinite(raw).all(axis=1)
    if not finite.all():
        k = int(np.argmin(finite))
        bad = [f"neuron {i + 1} ({DRIVEN_JOINTS[i]}) = {raw[k, i]!r}" for i in np.flatnonzero(~np.isfinite(raw[k]))]
        error = f"t = {t_s[k]:.4f} s: non-finite joint target: {', '.join(bad)}"
        raw = raw[:k]
    return raw, error


def rate_limited(raw: np.ndarray, previous: np.ndarray, max_step: np.ndarray) -> np.ndarray:
    """Targets (k, 8) with no jump beyond what the joint's velocity limit allows in one physics
    step: a target more than max_step (8,) from the previous one moves by max_step toward it."""
    prev = previous
    if raw.shape[0] == 0 or np.all(np.abs(np.diff(raw, axis=0, prepend=prev[None])) <= max_step):
        return np.array(raw)
    out = np.empty_like(raw)
    for k in range(raw.shape[0]):
        step = raw[k] - prev
        prev = np.where(np.abs(step) <= max_step, raw[k], prev + np.clip(step, -max_step, max_step))
        out[k] = prev
    return out
