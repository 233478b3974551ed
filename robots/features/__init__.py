"""What a run can have on top of walking: the slope reflex (:mod:`.reflex`), the figure-eight
track and its pose follower (:mod:`.track`), the onboard camera and its follower (:mod:`.camera`)."""

from __future__ import annotations

from .camera import CAMERA_SIZE_PX, camera_frame, draw_track
from .reflex import (
    MEASURED_REFLEX, REFLEX_SAMPLE_HZ, REFLEX_SETTINGS, ReflexSwitch, SIGNAL_COLUMNS,
    SlopeReflex, check_reflex,
)
from .track import FOLLOW_MODES, Figure8Track, TRACK_NAMES, check_follow, make_track

__all__ = [
    "CAMERA_SIZE_PX", "FOLLOW_MODES", "Figure8Track", "MEASURED_REFLEX", "REFLEX_SAMPLE_HZ",
    "REFLEX_SETTINGS", "ReflexSwitch", "SIGNAL_COLUMNS", "SlopeReflex", "TRACK_NAMES",
    "camera_frame", "check_follow", "check_reflex", "draw_track", "make_track",
]
