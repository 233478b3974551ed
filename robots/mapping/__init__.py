"""From the eight neurons to the eight driven joints: the mapping protocol and the linear mapping
(:mod:`.mappings`), the designed foot paths (:mod:`.trajectories`), the mapping-function library
and the fitted mapping (:mod:`.library`), the top-layer mapping (:mod:`.top_layer`) and the joint
targets with the standing pose, soft start and velocity limit (:mod:`.control`)."""

from __future__ import annotations

from .library import gait_library

__all__ = ["gait_library"]
