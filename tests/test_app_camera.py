"""app.view.camera: which camera reports from a page are the user's orbit (the rest is the page
catching up with the moves the server sent, and must not move the camera's offset)."""

import numpy as np
from hypothesis import given, settings, strategies as st

from app.view.camera import CAMERA_OFFSET_M, SENT_POSITIONS_KEPT, START_POSITION_M, orbit_from_report
from collections import deque


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(st.floats(-0.1, 0.1), st.floats(-0.1, 0.1)), min_size=2, max_size=60),
       st.integers(1, 3))
def test_a_page_that_reports_a_stale_position_leaves_the_orbit_alone(steps, lag):
    """The robot walks (look-at moves each step); the page reports the newest look-at with the
    position of ``lag`` moves before (as measured in Chromium): the offset stays as it was."""
    offset = CAMERA_OFFSET_M.copy()
    sent = deque(maxlen=SENT_POSITIONS_KEPT)
    look = np.array([0.0, 0.0, 0.4])
    positions = []
    for dx, dy in steps:
        look = look + (dx, dy, 0.0)
        positions.append(look + offset)
        sent.append((look, look + offset))
        stale = positions[max(0, len(positions) - 1 - lag)]
        orbit = orbit_from_report(look, stale, sent)
        if orbit is not None:
            offset = orbit
    np.testing.assert_array_equal(offset, CAMERA_OFFSET_M)


def test_an_orbit_or_zoom_of_the_user_is_taken_and_a_report_from_elsewhere_is_not():
    look = np.array([1.0, 2.0, 0.4])
    sent = deque([(look, look + CAMERA_OFFSET_M)], maxlen=SENT_POSITIONS_KEPT)
    zoomed = look + 0.5 * CAMERA_OFFSET_M
    np.testing.assert_allclose(orbit_from_report(look, zoomed, sent), 0.5 * CAMERA_OFFSET_M)
    # a slow page: the report's look-at is an older one sent, the user orbited from it
    sent.append((look + (0.3, 0, 0), look + (0.3, 0, 0) + CAMERA_OFFSET_M))
    np.testing.assert_allclose(orbit_from_report(look, zoomed, sent), 0.5 * CAMERA_OFFSET_M)
    assert orbit_from_report(look + (0.1, 0, 0), zoomed, sent) is None  # a look-at never sent
    assert orbit_from_report(look, zoomed, deque()) is None  # nothing sent yet
    assert orbit_from_report(look, START_POSITION_M, sent) is None  # the page reset its camera
    assert orbit_from_report(look, look + (0.0, 0.0, 0.05), sent) is None  # too close
    assert orbit_from_report(look, look + (20.0, 0.0, 0.0), sent) is None  # too far
