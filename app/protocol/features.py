"""Any thread: what the page shows of the features (steering, heading hold, terrain, reflex, track) and the
reflex's signal history: values the simulation thread hands the view. Any thread."""

from __future__ import annotations

import math
from dataclasses import dataclass

from robots.ring import RingBuffer


@dataclass(frozen=True)
class FeatureReadout:
    """What the page shows of the features (a value: safe to hand to another thread)."""

    turn: float = 0.0
    """The turn input of the page's slider (robots.sim.steering; positive: left)."""
    hold_heading: bool = False
    track: str | None = None
    follow: str = "pose"
    """What steers along the track (robots.features.track.FOLLOW_MODES)."""
    steering: str = "off"
    """What steers now: "off", "turn +0.50 (left)", "heading hold", "track follower"."""
    terrain: str = "flat"
    terrain_seed: int = 0
    """The seed the terrain was built with (robots.model.terrain, SimConfig.seed)."""
    reflex: str | None = None
    """The reflex's settings name (robots.features.reflex.REFLEX_SETTINGS), None: off."""
    reflex_gait: str | None = None
    """The gait the reflex's detections settled on."""
    reflex_switches: int = 0
    track_progress: float = math.nan
    """Fraction of the track covered in this lap."""
    mean_path_error_m: float = math.nan
    laps: int = 0


@dataclass(frozen=True)
class ReflexFeed:
    """The reflex's signal history (robots.features.reflex.SIGNAL_COLUMNS, a thread-safe ring) and its thresholds."""

    signals: RingBuffer
    uphill_nm: float
    downhill_nm: float
