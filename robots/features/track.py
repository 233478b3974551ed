"""Line following on a figure-eight track (issue 13): the track, and the follower that steers from the pose.

The authors' released implementation follows a dark figure-eight line with the onboard camera
(their example 5); that follower is :class:`robots.features.camera.CameraFollower`. The one here reads
the base pose instead (the reference: what a perfect line sensor would allow).

:class:`Figure8Track`: two tangent circles of radius ``radius_m`` meeting at the origin, where
the robot starts facing +x: first the left loop (counter-clockwise, centre (0, R)), then the
right loop (clockwise, centre (0, -R)); length 4 pi R. :class:`PathFollower` is what every
follower shares: it records the path error (distance from the base to the track) at every
update and tracks the progress along the track, both from the base pose, whatever steers; the
track is completed when the progress reaches its length. :class:`TrackFollower` steers toward a
point ``lookahead_m`` ahead on the track (pure pursuit on the heading error).
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from typing import TYPE_CHECKING
import numpy as np

from cpg.paper import check_choice

from ..model.frames import roll_pitch_yaw_xyzw
from ..ring import RingBuffer
from ..sim.steering import TURN_LIMIT

if TYPE_CHECKING:
    from ..sim.simulation import Go1Simulation

TRACK_NAMES = ("figure8",)
FIGURE8_RADIUS_M = 1.5
"""Radius of each loop (our choice): the fitted trot at full turn input turns on a 1 m radius."""
TRACK_POINT_SPACING_M = 0.01
LOOKAHEAD_M = 0.6
"""Pure pursuit: the follower aims at the track point this far ahead of its nearest point."""
TRACK_GAIN_PER_RAD = 3.0
"""Turn input per radian between the heading and the direction to the aim point."""
SEARCH_AHEAD_M = 1.0
"""The nearest point is searched this far ahead of (and a little behind) the progress so far,
so the crossing at the origin does not make the progress jump to the other loop."""


def check_track(name: str) -> str:
    """``name`` if it is one of TRACK_NAMES, else a one-line ValueError."""
    return check_choice(name, TRACK_NAMES, "track")


class Figure8Track:
    """The figure-eight as a dense polyline: ``points_m`` (n, 2), arc length ``s_m`` (n,)."""

    def __init__(self, radius_m: float = FIGURE8_RADIUS_M, spacing_m: float = TRACK_POINT_SPACING_M):
        if not (math.isfinite(radius_m) and radius_m > 0):
            raise ValueError(f"track radius {radius_m!r} m: must be a finite number > 0")
        self.radius_m = float(radius_m)
        self.length_m = 4.0 * math.pi * self.radius_m
        n_loop = max(8, int(math.ceil(2 * math.pi * self.radius_m / spacing_m)))
        angle = 2 * math.pi * np.arange(n_loop) / n_loop
        r = self.radius_m
        # Left loop: theta = -pi/2 + angle about (0, R); right loop: theta = pi/2 - angle about (0, -R).
        left = np.column_stack([r * np.cos(angle - math.pi / 2), r + r * np.sin(angle - math.pi / 2)])
        right = np.column_stack([r * np.cos(math.pi / 2 - angle), -r + r * np.sin(math.pi / 2 - angle)])
        self.points_m = np.vstack([left, right, [[0.0, 0.0]]])
        self.s_m = np.arange(self.points_m.shape[0]) * (self.length_m / (2 * n_loop))

    def point_at(self, s_m: float) -> np.ndarray:
        """The track point at arc length s (clipped to [0, length])."""
        i = int(np.clip(np.searchsorted(self.s_m, s_m), 0, self.s_m.size - 1))
        return self.points_m[i]

    def nearest(self, xy_m: np.ndarray, s_from_m: float = 0.0, ahead_m: float | None = None) -> tuple[float, float]:
        """(arc length, distance) of the track point nearest to xy among s in
        [s_from - 0.1 m, s_from + ahead_m] (the whole track if ahead_m is None)."""
        if ahead_m is None:
            lo, hi = 0, self.s_m.size
        else:
            lo = int(np.searchsorted(self.s_m, s_from_m - 0.1))
            hi = int(np.searchsorted(self.s_m, s_from_m + ahead_m)) + 1
        d = np.hypot(*(self.points_m[lo:hi] - np.asarray(xy_m, float)).T)
        k = int(np.argmin(d))
        return float(self.s_m[lo + k]), float(d[k])

    def path_error_m(self, xy_m: np.ndarray) -> np.ndarray:
        """Distance of each point xy (m, 2) to the nearest point of the whole track."""
        xy = np.atleast_2d(np.asarray(xy_m, float))
        return np.array([self.nearest(q)[1] for q in xy])


def make_track(name: str) -> Figure8Track:
    """The track called ``name`` (TRACK_NAMES)."""
    check_track(name)
    return Figure8Track()


FOLLOWER_COLUMNS = ("t_s", "progress_m", "path_error_m", "turn")
"""The follower's history, one row per update (a follower may add columns after these)."""
FOLLOW_MODES = ("pose", "camera")
"""What steers along the track: the base pose (:class:`TrackFollower`) or the onboard camera
(:class:`robots.features.camera.CameraFollower`); either way the pose measures the path error."""


def check_follow(name: str) -> str:
    """``name`` if it is one of FOLLOW_MODES, else a one-line ValueError."""
    return check_choice(name, FOLLOW_MODES, "follow")


class PathFollower(ABC):
    """What both followers share: progress along ``track`` and the path error, measured from the
    base pose at every :meth:`update`, and the history. A subclass says how it steers (:meth:`steer`)."""

    columns: tuple[str, ...] = FOLLOWER_COLUMNS

    def __init__(self, track: Figure8Track, end_margin_m: float = LOOKAHEAD_M / 2, history_rows: int = 60_000):
        self.track = track
        self.end_margin_m = float(end_margin_m)
        self.progress_m = 0.0
        self.history = RingBuffer(self.columns, history_rows)
        """The last ``history_rows`` updates (``columns``)."""
        self._error_sum_m, self._error_max_m, self._updates = 0.0, 0.0, 0

    def attach(self, sim: "Go1Simulation") -> None:
        """Prepare ``sim``'s world for this follower before its first update (nothing to do here)."""

    @property
    def completed(self) -> bool:
        """Whether the progress has reached the end of the track."""
        return self.progress_m >= self.track.length_m - self.end_margin_m

    def measure(self, xy_m: np.ndarray) -> float:
        """The path error (m) of a base at xy; advances the progress (searched ahead of it)."""
        s, error = self.track.nearest(xy_m, self.progress_m, SEARCH_AHEAD_M)
        self.progress_m = max(self.progress_m, s)
        return error

    @abstractmethod
    def steer(self, sim: "Go1Simulation", xy_m: np.ndarray, yaw_rad: float) -> tuple[float, ...]:
        """(turn input, further history columns...) for ``sim`` now, the progress already advanced."""

    def update(self, sim: "Go1Simulation") -> float:
        """Read the base pose of ``sim``, measure, set its steering, record; the turn input."""
        pos, quat = sim.world.base_pose()
        xy = np.array(pos[:2])
        error = self.measure(xy)
        row = self.steer(sim, xy, roll_pitch_yaw_xyzw(quat)[2])
        sim.set_steering(row[0])
        self.history.append((sim.t_s, self.progress_m, error, *row))
        self._error_sum_m += error
        self._error_max_m = max(self._error_max_m, error)
        self._updates += 1
        return row[0]

    @property
    def mean_path_error_m(self) -> float:
        """Mean of the path error over every update so far (NaN before the first)."""
        return self._error_sum_m / self._updates if self._updates else math.nan

    @property
    def max_path_error_m(self) -> float:
        return self._error_max_m if self._updates else math.nan


class TrackFollower(PathFollower):
    """Steers a simulation along ``track`` from its base pose (pure pursuit); call :meth:`update` between steps."""

    def __init__(self, track: Figure8Track, lookahead_m: float = LOOKAHEAD_M, gain_per_rad: float = TRACK_GAIN_PER_RAD,
                 history_rows: int = 60_000):
        if not (math.isfinite(lookahead_m) and lookahead_m > 0):
            raise ValueError(f"look-ahead {lookahead_m!r} m: must be a finite number > 0")
        if not (math.isfinite(gain_per_rad) and gain_per_rad > 0):
            raise ValueError(f"track gain {gain_per_rad!r} per rad: must be a finite number > 0")
        super().__init__(track, lookahead_m / 2, history_rows)
        self.lookahead_m = float(lookahead_m)
        self.gain_per_rad = float(gain_per_rad)

    def turn_for(self, xy_m: np.ndarray, yaw_rad: float) -> tuple[float, float]:
        """(turn input, path error m) for a base at xy heading yaw; advances the progress."""
        error = self.measure(xy_m)
        return self._pursuit(xy_m, yaw_rad), error

    def steer(self, sim: "Go1Simulation", xy_m: np.ndarray, yaw_rad: float) -> tuple[float]:
        return (self._pursuit(xy_m, yaw_rad),)

    def _pursuit(self, xy_m: np.ndarray, yaw_rad: float) -> float:
        """The turn toward the track point lookahead_m ahead of the progress: gain x heading error, clipped."""
        aim = self.track.point_at(self.progress_m + self.lookahead_m)
        bearing = math.atan2(aim[1] - xy_m[1], aim[0] - xy_m[0])
        heading_error = math.remainder(bearing - yaw_rad, 2 * math.pi)
        return max(-TURN_LIMIT, min(TURN_LIMIT, self.gain_per_rad * heading_error))
