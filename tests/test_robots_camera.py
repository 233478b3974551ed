"""The onboard camera and the camera line follower (issue 13), on real PyBullet (p.DIRECT)."""

import math

import numpy as np
import pytest

from conftest import require

require("robots.engine.pybullet")

from robots.features.camera import (  # noqa: E402
    FORK_CLEAR_S, LOST_HOLD_S, CameraFollower, LineReading, camera_frame, choose_piece, line_mask, read_line,
)
from robots.experiments.cli import main  # noqa: E402
from robots.experiments.guided import CONTROL_PERIOD_S, Guidance, GuidedLoop, make_simulation, run_guided  # noqa: E402
from robots.model.frames import quat_xyzw_from_yaw  # noqa: E402
from robots.features.track import FIGURE8_RADIUS_M, Figure8Track  # noqa: E402
from test_cli import assert_one_line_exit_2  # noqa: E402
from test_robots_core import _cli  # noqa: E402

CAMERA = Guidance(track="figure8", follow="camera")


@pytest.fixture(scope="module")
def camera_loop():
    sim = make_simulation("trot", "fitted", CAMERA)
    yield GuidedLoop(sim, CAMERA)
    sim.close()


def _place(sim, x_m: float, y_m: float, yaw_rad: float) -> None:
    """The trunk at (x, y), standing height, heading yaw (the camera rides on it)."""
    pos, _ = sim.world.base_pose()
    sim.world.set_base_pose([x_m, y_m, pos[2]], quat_xyzw_from_yaw(yaw_rad))


def test_the_camera_sees_both_branches_at_the_start_and_nothing_without_the_line(camera_loop):
    frame = camera_frame(camera_loop.sim)
    assert frame.shape == (48, 64, 3) and frame.dtype == np.uint8
    mask = line_mask(frame)
    lower = mask[mask.shape[0] // 2:]
    # Facing +x at the origin: the left loop bends left, the right loop right; both in the lower half.
    assert lower[:, :32].sum() > 20 and lower[:, 32:].sum() > 20, lower.sum()
    reading = read_line(mask)
    assert len(reading.offsets) == 2 and reading.offsets[0] > 0.1 and reading.offsets[1] < -0.1, reading
    assert reading.offsets[0] == pytest.approx(-reading.offsets[1], abs=0.1)  # symmetric about the heading
    plain = make_simulation("trot", "fitted", Guidance())  # no line drawn: no dark pixel
    try:
        assert not line_mask(camera_frame(plain)).any()
    finally:
        plain.close()


@pytest.mark.parametrize("side_m, sign", [(0.2, 1), (-0.2, -1)], ids=["line on the left", "line on the right"])
def test_the_error_and_the_turn_have_the_side_of_the_line(camera_loop, side_m, sign):
    """At the top of the left loop the track runs along -x (the robot's left is -y there): the
    robot 0.2 m to the track's right sees it on the left (offset > 0, turn left) and vice versa."""
    sim = camera_loop.sim
    _place(sim, 0.0, 2 * FIGURE8_RADIUS_M + side_m, math.pi)
    reading = read_line(line_mask(camera_frame(sim)))
    assert len(reading.offsets) == 1 and sign * reading.offsets[0] > 0.2, reading
    follower = CameraFollower(Figure8Track())
    assert sign * follower.update(sim) > 0.2


def test_pieces_far_from_the_line_followed_are_not_a_fork_and_a_fork_follows_the_plan():
    assert choose_piece((0.2, -0.25), 0.0, 1) == (0.2, True)
    assert choose_piece((0.2, -0.25), 0.0, -1) == (-0.25, True)
    # The other loop coming into view at the side: ignored, the line followed goes on.
    assert choose_piece((0.3, -0.7), 0.3, -1) == (0.3, False)
    assert choose_piece((0.9,), -0.2, 1) == (0.9, False)  # only a far piece: the nearest


def test_the_fork_plan_moves_on_after_a_fork_and_a_lost_line_is_held_then_searched():
    follower = CameraFollower(Figure8Track())
    dt = CONTROL_PERIOD_S
    assert follower.side == 1
    for _ in range(10):
        follower.follow(LineReading((0.2, -0.2)), dt)
    assert follower.side == 1 and follower.last_offset == 0.2 and follower.turn > 0.5
    for _ in range(int(FORK_CLEAR_S / dt) + 1):
        follower.follow(LineReading((0.1,)), dt)
    assert (follower.forks_passed, follower.side) == (1, -1)
    follower.follow(LineReading((-0.3,)), dt)
    held = follower.turn
    held_frames = int(round(LOST_HOLD_S / dt)) - 1  # 0.95 s: within the hold
    for _ in range(held_frames):
        follower.follow(LineReading(()), dt)
        assert follower.turn == held and not follower.lost
    follower.follow(LineReading(()), dt)
    follower.follow(LineReading(()), dt)
    assert follower.lost and follower.turn == -1.0  # searching toward the side last seen
    assert follower.lost_s == pytest.approx((held_frames + 2) * dt)
    follower.follow(LineReading((-0.1,)), dt)
    assert not follower.lost and -1.0 < follower.turn < 0


def test_trot_completes_the_figure8_following_the_camera():
    # Measured (docs/robots-reproduction.md, "Figure-eight"): 40.4 s, mean path error 0.076 m,
    # max 0.208 m, the line lost 1.05 s at the junction (curvature reversal), 2 forks passed.
    result, figures, samples = run_guided("trot", "fitted", 60.0, CAMERA, keep_samples=True)
    assert not result.summary["fallen"]
    assert figures.follow == "camera" and figures.track_completed and figures.track_time_s < 50.0
    assert figures.mean_path_error_m < 0.12 and figures.max_path_error_m < 0.35
    assert figures.forks_passed == 2 and figures.line_lost_s < 3.0
    y = np.array(samples["base_y_m"])
    assert y.max() > 1.8 * FIGURE8_RADIUS_M and y.min() < -1.8 * FIGURE8_RADIUS_M
    track = samples["track"]
    assert len(track["line_offset"]) == pytest.approx(figures.track_time_s / CONTROL_PERIOD_S, abs=1.5)
    # The camera steered: the turn follows the offset read (same sign wherever the line was seen
    # and the turn was not saturated by the smoothing's lag).
    offset, turn = np.array(track["line_offset"]), np.array(track["turn"])
    seen = np.isfinite(offset) & (np.abs(offset) > 0.2)
    assert np.mean(np.sign(offset[seen]) == np.sign(turn[seen])) > 0.9


BAD_FLAGS = [
    (["run", "--track", "figure8", "--follow", "eyes"], "follow 'eyes': allowed are pose, camera"),
    (["run", "--follow", "camera"], "follow 'camera': needs a track (--track figure8)"),
]


@pytest.mark.parametrize("args, needle", BAD_FLAGS, ids=[" ".join(a) for a, _ in BAD_FLAGS])
def test_follow_flag_bad_values_one_line_exit_2(capsys, args, needle):
    with pytest.raises(SystemExit) as info:
        main(args)
    out, err = capsys.readouterr()
    assert_one_line_exit_2(args, info.value.code, out, err, needle)


def test_guidance_follow_is_checked():
    with pytest.raises(ValueError, match=r"^follow 'eyes': allowed are pose, camera$"):
        Guidance(track="figure8", follow="eyes")
    with pytest.raises(ValueError, match="needs a track"):
        Guidance(follow="camera")


def test_cli_camera_run_says_what_followed():
    out = _cli("run", "--gait", "trot", "--mapping", "fitted", "--duration", "3", "--settle", "1",
               "--track", "figure8", "--follow", "camera")
    assert out.returncode == 0, out.stderr
    assert "followed by the camera" in out.stdout and "camera          line not seen" in out.stdout, out.stdout
