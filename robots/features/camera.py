"""The onboard camera and the camera line follower (issue 13; the authors' example 5 follows a
dark figure-eight line with the camera).

* :func:`draw_track`: the track as a dark ribbon on the floor (:func:`track_ribbon`), one
  visual-only mesh the physics does not see (:meth:`robots.engine.PhysicsWorld.draw_mesh`).
* :func:`camera_frame`: one RGB frame (:meth:`robots.engine.PhysicsWorld.render_rgb`; PyBullet's
  TinyRenderer) from a camera fixed on the trunk's front (:data:`CAMERA_MOUNT_M`), looking ahead
  and down (:data:`CAMERA_LOOK`).
* :func:`line_mask` thresholds the dark line on the HSV value (max of R, G, B), as the authors'
  HSV threshold of a black line does; :func:`read_line` finds the line's pieces in the frame's
  lower rows (:data:`BAND_TOP_FRACTION`; the whole frame if they show none), each piece's
  column the mean of its lowest :data:`NEAR_ROWS` rows; :func:`choose_piece` picks the one to
  follow, and its offset from the frame's centre is the error (positive: the line is left).
* :class:`CameraFollower`: a :class:`robots.features.track.PathFollower` (the pose measures progress and
  path error, the camera steers): turn = clip(gain x offset), smoothed, then the steering's own
  window (robots.sim.steering). Line lost: the last turn is kept for :data:`LOST_HOLD_S`, then the
  follower searches with a full turn toward the side the line was last seen on, until it is
  seen again; the lost time is counted (``lost_s``, ``lost``).

The junction: the figure-eight's loops touch at the origin with the same tangent, so the
camera sees a fork (two pieces of line in the lower rows, one bending left, one right) and
nothing in the image says which is the figure-eight and which the same loop again. The
follower takes the branches in a plan (:data:`BRANCH_PLAN`: left, right, left...): of the
pieces near the one followed last (:data:`CONTINUITY`), two or more are a fork and it follows
the leftmost or rightmost, as the plan says; pieces farther away are another part of the track
coming into view (the other loop before the junction) and are ignored. A fork is passed when
no fork has been seen for :data:`FORK_CLEAR_S`, and the plan moves on.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from scipy import ndimage

from ..model.frames import rotation_matrix_xyzw
from ..sim.steering import TURN_LIMIT
from .track import FOLLOWER_COLUMNS, Figure8Track, PathFollower

if TYPE_CHECKING:
    from ..engine import PhysicsWorld
    from ..sim.simulation import Go1Simulation

CAMERA_SIZE_PX = (64, 48)
"""Width, height of the frame. Measured (bench/bench_features.py): a TinyRenderer frame costs
about 2 ms at 64x48 (1.3 ms at 32x24, 7.8 ms at 160x120)."""
CAMERA_FOV_DEG = 70.0
"""Vertical field of view."""
CAMERA_NEAR_FAR_M = (0.05, 5.0)
CAMERA_MOUNT_M = (0.28, 0.0, 0.05)
"""The camera's position in the trunk's frame (x forward, z up, from the trunk's centre of mass)."""
CAMERA_LOOK = (1.0, 0.0, -0.8)
"""Its viewing direction in the trunk's frame: ahead and 39 degrees down (the frame's lower
edge 74 degrees down: 0.07 m ahead of the camera on flat ground)."""
LINE_WIDTH_M = 0.05
LINE_RGBA = (0.05, 0.05, 0.05, 1.0)
LINE_SPACING_M = 0.02
"""The ribbon's vertices are this far apart along the track."""
LINE_VALUE_MAX = 80
"""A pixel is line if its HSV value (max of R, G, B, 0-255) is below this: the line renders at
7-11, the floor and the sky at 239 (measured)."""
BAND_TOP_FRACTION = 0.7
"""The error is read in the rows below this fraction of the frame's height: the lower 30 %, on
flat ground 0.07-0.18 m ahead of the camera (0.35-0.46 m ahead of the centre of mass), with the
trotting trunk at 0.2 m."""
NEAR_ROWS = 4
"""A piece's column is read in its lowest this many rows."""
MIN_PIECE_PX = 2
"""Pieces of line smaller than this (pixels) are ignored."""
CAMERA_GAIN = 3.0
"""Turn input per unit of offset (offset 1: the line at the frame's edge)."""
TURN_SMOOTHING = 0.5
"""Each update moves the turn input this fraction of the way to gain x offset."""
LOST_HOLD_S = 1.0
"""With the line lost, the last turn input is kept this long; then the follower searches: a full
turn toward the side the line was last seen on (the fitted trot's 1 m circle), until it is seen."""
FORK_CLEAR_S = 1.5
"""A fork is passed when the line has been seen this long with no fork in it."""
CONTINUITY = 0.4
"""Pieces farther than this (in offset units) from the piece followed last are another part of
the track coming into view (the other loop before the junction), not a fork."""
BRANCH_PLAN = (1, -1)
"""At each fork in turn: 1 the leftmost piece, -1 the rightmost (cycled): the figure-eight."""
CAMERA_COLUMNS = FOLLOWER_COLUMNS + ("line_offset", "pieces", "fork", "branch")
"""The camera follower's history: the pose follower's columns, the offset followed (NaN: not
seen), the pieces of line in the band, whether it was a fork (1) and the plan's side in force
(1 left, -1 right)."""


def track_ribbon(track: Figure8Track, width_m: float = LINE_WIDTH_M,
                 spacing_m: float = LINE_SPACING_M) -> tuple[np.ndarray, np.ndarray]:
    """The track as a ribbon ``width_m`` wide, 1 mm above the floor: vertices (2n, 3) every
    ``spacing_m`` along it (left and right edge in turn) and triangle indices (6 (n - 1),), two
    triangles a segment, facing up."""
    step = max(1, int(round(spacing_m / (track.s_m[1] - track.s_m[0]))))
    points = track.points_m[::step]
    if not np.allclose(points[-1], track.points_m[-1]):
        points = np.vstack([points, track.points_m[-1:]])
    tangent = np.gradient(points, axis=0)
    tangent /= np.linalg.norm(tangent, axis=1, keepdims=True)
    normal = np.column_stack([-tangent[:, 1], tangent[:, 0]]) * (width_m / 2)
    left, right = points + normal, points - normal
    n = points.shape[0]
    vertices = np.empty((2 * n, 3))
    vertices[0::2, :2], vertices[1::2, :2], vertices[:, 2] = left, right, 0.001
    i = 2 * np.arange(n - 1)[:, None]  # L_i = i, R_i = i + 1: two triangles per segment, facing up
    indices = np.hstack([i, i + 1, i + 3, i, i + 3, i + 2]).ravel()
    return vertices, indices


def draw_track(world: "PhysicsWorld", track: Figure8Track) -> bool:
    """Draw the track as a dark ribbon (:func:`track_ribbon`, LINE_RGBA) into ``world``, unless it
    is drawn there already (a follower made for each lap draws nothing new); whether it was drawn now."""
    vertices, indices = track_ribbon(track)
    return world.draw_mesh(f"track line, radius {track.radius_m!r} m", vertices, indices, LINE_RGBA)


def camera_frame(sim: "Go1Simulation", size_px: tuple[int, int] = CAMERA_SIZE_PX) -> np.ndarray:
    """One RGB frame (height, width, 3) uint8 from the camera on the trunk (CAMERA_MOUNT_M, CAMERA_LOOK)."""
    pos, quat = sim.world.base_pose()
    rot = rotation_matrix_xyzw(quat)
    eye = np.array(pos) + rot @ np.array(CAMERA_MOUNT_M)
    target = eye + rot @ np.array(CAMERA_LOOK)
    up = rot @ np.array([0.0, 0.0, 1.0])
    return sim.world.render_rgb(eye, target, up, CAMERA_FOV_DEG, CAMERA_NEAR_FAR_M, size_px)


def line_mask(rgb: np.ndarray, value_max: int = LINE_VALUE_MAX) -> np.ndarray:
    """Where the frame (h, w, 3) shows the line: HSV value (max of R, G, B) below value_max."""
    return rgb.max(axis=2) < value_max


@dataclass(frozen=True)
class LineReading:
    """What the frame's lower rows show of the line: its pieces."""

    offsets: tuple[float, ...]
    """Each piece's centroid column from the frame's centre, over half the width: in [-1, 1],
    positive left of the centre; leftmost first. Empty: no line seen."""

    @property
    def seen(self) -> bool:
        return bool(self.offsets)


def read_line(mask: np.ndarray, band_top_fraction: float = BAND_TOP_FRACTION) -> LineReading:
    """The pieces of line (8-connected, at least MIN_PIECE_PX) in the rows of ``mask`` (h, w)
    below ``band_top_fraction``, or in the whole frame if none is there (the line farther
    ahead). A piece's column is the mean of its pixels in its lowest NEAR_ROWS rows: the part
    nearest the robot, so another line joining a piece higher up (the other loop coming in at
    the junction) does not pull it."""
    height, width = mask.shape
    top = int(round(band_top_fraction * height))
    band = mask[top:] if mask[top:].any() else mask
    labels, n = ndimage.label(band, structure=np.ones((3, 3)))
    if n == 0:
        return LineReading(())
    rows, cols = np.nonzero(labels)
    piece = labels[rows, cols]
    centre = (width - 1) / 2
    offsets = []
    for k in range(1, n + 1):
        mine = piece == k
        if np.count_nonzero(mine) < MIN_PIECE_PX:
            continue
        r, c = rows[mine], cols[mine]
        near = r >= r.max() - (NEAR_ROWS - 1)
        offsets.append((centre - c[near].mean()) / (width / 2))
    return LineReading(tuple(float(v) for v in sorted(offsets, reverse=True)))


def choose_piece(offsets: tuple[float, ...], last_offset: float, side: int) -> tuple[float, bool]:
    """(offset followed, whether it was a fork) of the pieces ``offsets`` (leftmost first): the
    pieces within CONTINUITY of the last offset followed are candidates (none: the nearest);
    of two or more candidates (a fork) the leftmost if side is 1, the rightmost if -1."""
    near = [v for v in offsets if abs(v - last_offset) <= CONTINUITY]
    if not near:
        return min(offsets, key=lambda v: abs(v - last_offset)), False
    return (near[0] if side == 1 else near[-1]), len(near) > 1


class CameraFollower(PathFollower):
    """Steers along ``track`` from the onboard camera (see the module's docstring); the base
    pose measures progress and path error only. :meth:`attach` draws the line into the world."""

    columns = CAMERA_COLUMNS

    def __init__(self, track: Figure8Track, size_px: tuple[int, int] = CAMERA_SIZE_PX, gain: float = CAMERA_GAIN,
                 history_rows: int = 60_000):
        width, height = size_px
        if not (4 <= width <= 640 and 4 <= height <= 480):
            raise ValueError(f"camera size {width}x{height} px: allowed range is 4x4 to 640x480")
        if not (math.isfinite(gain) and gain > 0):
            raise ValueError(f"camera gain {gain!r}: must be a finite number > 0")
        super().__init__(track, history_rows=history_rows)
        self.size_px = (int(width), int(height))
        self.gain = float(gain)
        self.turn = 0.0
        """The turn input set at the last update."""
        self.last_offset = 0.0
        """The offset of the piece of line followed last (0 at the start: straight ahead)."""
        self.forks_passed = 0
        """Forks passed so far (the plan's index)."""
        self.lost_s = 0.0
        """Total time the line was not seen."""
        self._in_fork, self._clear_s, self._unseen_s = False, 0.0, 0.0
        self._last_t_s: float | None = None

    @property
    def side(self) -> int:
        """The plan's side at the next fork, or the one in force: 1 leftmost piece, -1 rightmost."""
        return BRANCH_PLAN[self.forks_passed % len(BRANCH_PLAN)]

    @property
    def lost(self) -> bool:
        """Whether the line has not been seen for longer than LOST_HOLD_S."""
        return self._unseen_s > LOST_HOLD_S

    def attach(self, sim: "Go1Simulation") -> None:
        """Draw the track into ``sim``'s world, unless a follower did already (:func:`draw_track`)."""
        draw_track(sim.world, self.track)

    def steer(self, sim: "Go1Simulation", xy_m: np.ndarray, yaw_rad: float) -> tuple[float, ...]:
        dt_s = 0.0 if self._last_t_s is None else max(0.0, sim.t_s - self._last_t_s)
        self._last_t_s = sim.t_s
        side = self.side
        reading = read_line(line_mask(camera_frame(sim, self.size_px)))
        offset, fork = self.follow(reading, dt_s)
        return self.turn, offset, len(reading.offsets), float(fork), side

    def follow(self, reading: LineReading, dt_s: float) -> tuple[float, bool]:
        """Take ``reading``, dt_s after the last one: the turn input (``turn``), the fork plan and
        the lost line advanced; (offset followed or NaN, whether it was a fork)."""
        if not reading.seen:
            self._unseen_s += dt_s
            self.lost_s += dt_s
            if self._unseen_s > LOST_HOLD_S:  # search: full turn toward the side it was last seen on
                self.turn = math.copysign(TURN_LIMIT, self.last_offset)
            return math.nan, False
        self._unseen_s = 0.0
        offset, fork = choose_piece(reading.offsets, self.last_offset, self.side)
        if fork:
            self._in_fork, self._clear_s = True, 0.0
        elif self._in_fork:
            self._clear_s += dt_s
            if self._clear_s >= FORK_CLEAR_S:
                self._in_fork = False
                self.forks_passed += 1
        self.last_offset = offset
        target = max(-TURN_LIMIT, min(TURN_LIMIT, self.gain * offset))
        self.turn += TURN_SMOOTHING * (target - self.turn)
        return offset, fork
