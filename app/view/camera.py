"""Publisher thread (pose pushes) and viser's threads (camera reports): the camera that follows the robot, one per connected page, keeping the orbit the user chose."""

from __future__ import annotations

import time
import warnings
from collections import deque

import numpy as np
import viser

# A page that closed since get_clients(): its camera is not moved, and viser's warning about it
# is not news (installed once here: warnings.catch_warnings on the publisher thread is not
# thread-safe, it swaps the process's filter list).
warnings.filterwarnings("ignore", message="Queued a .* on a closed connection")

CAMERA_TARGET_M = np.array([0.0, 0.0, 0.4])
"""Camera look-at relative to the robot's base (x, y) and the ground (z): between the
robot and the network cube above it (app.view.scene.NETWORK_OFFSET_M)."""
CAMERA_OFFSET_M = np.array([0.45, -1.75, 0.45])
"""Initial camera position relative to its look-at: from the robot's right side."""
CAMERA_SHIFT_FRACTION = 0.2
"""Look-at to the right of the robot by this fraction of the camera distance: the robot
shows left of the canvas centre, clear of the floating control panel on the right."""
CAMERA_DISTANCE_LIMITS_M = (0.2, 10.0)
"""A camera report from the page is taken as the user's orbit only within this distance."""
CAMERA_SETTLE_S = 1.0
"""After a reset, camera reports are ignored for this long (they predate the move)."""
SENT_POSITIONS_KEPT = 100
"""Camera positions sent to a page that are remembered: a report carrying one of them is the
page catching up (measured: the page reports the new look-at with the position of a move or
two before (more on a slow page: 100 is 10 s of moves), so taking such a report as the user's orbit let the camera drift ~0.7 m in 4 min)."""
MATCH_M = 1e-3
"""Two camera points closer than this are the same point (the page rounds nothing; JSON floats)."""


START_POSITION_M = CAMERA_TARGET_M + CAMERA_OFFSET_M
"""The page's initial camera (viser's ``initial_camera``): where a page puts its camera when it
resets it (seen: a report at viser's default initial position with the look-at sent, which
then became the orbit)."""


def orbit_from_report(look_at: np.ndarray, position: np.ndarray, sent) -> np.ndarray | None:
    """The user's orbit (camera minus look-at) from a camera report, or None when the report is
    not the user's. ``sent``: the (look-at, position) pairs sent to the page, oldest first. A slow
    page reports a look-at sent a second or more ago, so the report is matched to any look-at
    sent; it is the user's when its position is none of the positions sent (else the page is
    catching up) nor the page's initial camera (the page reset it), and it puts the camera
    within CAMERA_DISTANCE_LIMITS_M of the look-at."""
    if not len(sent):
        return None
    looks = np.array([pair[0] for pair in sent])
    known = np.array([*(pair[1] for pair in sent), START_POSITION_M])
    if np.min(np.linalg.norm(looks - look_at, axis=1)) >= MATCH_M:
        return None  # a look-at this page was never sent: not a view we can follow from
    if np.min(np.linalg.norm(known - position, axis=1)) < MATCH_M:
        return None
    offset = position - look_at
    if not CAMERA_DISTANCE_LIMITS_M[0] < np.linalg.norm(offset) < CAMERA_DISTANCE_LIMITS_M[1]:
        return None
    return offset


class FollowCamera:
    """Moves every client's camera with the robot (at most every 0.1 s of wall time)."""

    def __init__(self, server: viser.ViserServer):
        self.server = server
        self._follow_state: dict[int, dict] = {}  # client id -> last target and camera offset
        self._reset_seen = False  # a reset not yet passed to the cameras
        self._last_pose_t_s = -np.inf
        self._last_move = 0.0
        server.initial_camera.position = tuple(START_POSITION_M)
        server.initial_camera.look_at = tuple(CAMERA_TARGET_M)
        server.on_client_connect(self.place)
        server.on_client_disconnect(lambda client: self._follow_state.pop(client.client_id, None))

    def place(self, client: viser.ClientHandle) -> None:
        """A new page's camera: CAMERA_OFFSET_M from the start's look-at."""
        client.camera.look_at = tuple(CAMERA_TARGET_M)
        client.camera.position = tuple(START_POSITION_M)

    def orbit_of(self, client_id: int) -> np.ndarray:
        """The camera offset (camera minus look-at) kept for a page: its user's orbit."""
        follow = self._follow_state.get(client_id)
        return (CAMERA_OFFSET_M if follow is None else follow["offset"]).copy()

    def note_time(self, t_s: float) -> None:
        """Simulated time of the pose shown; going back means the robot was reset."""
        if t_s < self._last_pose_t_s:
            self._reset_seen = True
        self._last_pose_t_s = float(t_s)

    def follow(self, base_position_m) -> None:
        """Move the cameras to the robot's base (x, y), if 0.1 s passed since the last move."""
        now = time.perf_counter()
        if now - self._last_move <= 0.1:
            return
        self._last_move = now
        base = np.asarray(base_position_m, float)
        target = np.array([base[0] + CAMERA_TARGET_M[0], base[1] + CAMERA_TARGET_M[1], CAMERA_TARGET_M[2]])
        if not np.all(np.isfinite(target)):
            return
        reset, self._reset_seen = self._reset_seen, False
        clients = self.server.get_clients()
        for client in clients.values():
            self._follow_client(client, target, reset)
        for gone in set(self._follow_state) - set(clients):  # disconnected meanwhile
            self._follow_state.pop(gone, None)

    def _follow_client(self, client, target: np.ndarray, reset: bool = False) -> None:
        """Move one client's camera with the robot, keeping the orbit the user chose.

        The offset (camera minus look-at) is kept server side per client. A camera
        report from the page replaces it only when it is the user's orbit or zoom
        (:func:`orbit_from_report`); every report for CAMERA_SETTLE_S after a reset (simulated
        time went back) is ignored too, so the camera does not drift away. The look-at sits
        CAMERA_SHIFT_FRACTION of the camera distance to the right of the robot, so the robot
        shows left of the floating control panel.
        """
        camera = client.camera
        if camera.update_timestamp == 0.0:
            return
        now = time.perf_counter()
        follow = self._follow_state.setdefault(
            client.client_id, {"target": None, "offset": CAMERA_OFFSET_M.copy(), "settle_until": 0.0,
                               "sent": deque(maxlen=SENT_POSITIONS_KEPT)})
        if reset:
            follow["settle_until"] = now + CAMERA_SETTLE_S
        if now >= follow["settle_until"]:
            orbit = orbit_from_report(np.asarray(camera.look_at, float), np.asarray(camera.position, float),
                                      follow["sent"])
            if orbit is not None:
                follow["offset"] = orbit
        if follow["target"] is None or np.linalg.norm(target - follow["target"]) > 1e-3:
            offset = follow["offset"]
            right = np.cross(-offset, (0.0, 0.0, 1.0))
            norm = np.linalg.norm(right)
            shift = right / norm * CAMERA_SHIFT_FRACTION * np.linalg.norm(offset) if norm > 1e-9 else np.zeros(3)
            look = target + shift
            with client.atomic():
                camera.position = look + offset
                camera.look_at = look
            follow["target"] = target.copy()
            follow["sent"].append((look, look + offset))
