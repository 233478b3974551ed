"""The figure-eight track and its follower (issue 13), on real PyBullet (p.DIRECT)."""

import math

import numpy as np
import pytest

from conftest import require

require("robots.engine.pybullet")

from robots.experiments.guided import CONTROL_PERIOD_S, Guidance, run_guided  # noqa: E402
from robots.experiments.cli import main  # noqa: E402
from test_cli import assert_one_line_exit_2  # noqa: E402
from test_robots_core import _cli  # noqa: E402  (python -m robots in a subprocess)
from robots.features.track import FIGURE8_RADIUS_M, Figure8Track, TrackFollower  # noqa: E402


def test_figure8_is_two_tangent_loops_through_the_origin():
    track = Figure8Track(radius_m=2.0)
    assert track.length_m == pytest.approx(8 * math.pi)
    steps = np.hypot(*np.diff(track.points_m, axis=0).T)
    assert steps.max() < 0.011 and np.allclose(np.diff(track.s_m), track.length_m / (track.s_m.size - 1))
    assert np.allclose(track.point_at(0.0), [0, 0]) and np.allclose(track.point_at(track.length_m / 2), [0, 0])
    assert np.allclose(track.point_at(track.length_m / 4), [0, 4.0], atol=0.01)  # top of the left loop
    assert np.allclose(track.point_at(3 * track.length_m / 4), [0, -4.0], atol=0.01)  # bottom of the right one
    # Starting at the origin facing +x, the first step is along +x.
    assert track.points_m[1, 0] > 0 and abs(track.points_m[1, 1]) < 1e-4
    s, d = track.nearest(np.array([0.0, 4.3]))
    assert d == pytest.approx(0.3, abs=1e-3) and s == pytest.approx(track.length_m / 4, abs=0.02)


def test_follower_aims_ahead_and_keeps_its_progress_at_the_crossing():
    follower = TrackFollower(Figure8Track(1.5), lookahead_m=0.5, gain_per_rad=2.0)
    turn, error = follower.turn_for(np.array([0.0, 0.0]), 0.0)
    assert error < 1e-12 and 0 < turn < 1  # the left loop bends left
    turn, _ = follower.turn_for(np.array([0.0, 0.0]), 1.0)  # heading too far left: turn right
    assert turn < 0
    # Halfway, back at the origin: the progress stays on the second loop, it does not fall back to 0.
    follower.progress_m = follower.track.length_m / 2 - 0.05
    follower.turn_for(np.array([0.0, 0.0]), 0.0)
    assert follower.progress_m == pytest.approx(follower.track.length_m / 2, abs=0.02)


def test_trot_completes_the_figure8_on_the_track():
    # Measured (docs/robots-reproduction.md, "Figure-eight track"): 39 s, mean path error 0.05 m.
    result, figures, samples = run_guided("trot", "fitted", 60.0, Guidance(track="figure8"), keep_samples=True)
    assert not result.summary["fallen"]
    assert figures.track_completed and figures.track_time_s < 50.0
    assert figures.mean_path_error_m < 0.1 and figures.max_path_error_m < 0.3
    # The base went round both loops: up to y = 2R and down to y = -2R.
    y = np.array(samples["base_y_m"])
    assert y.max() > 1.8 * FIGURE8_RADIUS_M and y.min() < -1.8 * FIGURE8_RADIUS_M
    assert len(samples["track"]["path_error_m"]) == pytest.approx(figures.track_time_s / CONTROL_PERIOD_S, abs=1.5)


BAD_FLAGS = [
    (["run", "--terrain", "moon"], "terrain 'moon': allowed are flat, slope, steps, rough"),
    (["run", "--steer", "2"], "turn 2.0: allowed range is [-1, 1]"),
    (["run", "--steer", "left"], "steer 'left': give a number in [-1, 1] or 'hold'"),
    (["run", "--reflex", "bogus"], "reflex 'bogus': allowed are authors, measured"),
    (["run", "--track", "circle"], "track 'circle': allowed are figure8"),
    (["run", "--track", "figure8", "--steer", "0.5"], "steering: give one of"),
    (["run", "--backward", "--from", "walk", "--to", "trot", "--command-time", "3"], "give --gait, not --from/--to"),
    (["run", "--reflex", "--gait", "stand"], "reflex: needs a walking gait"),
]


@pytest.mark.parametrize("args, needle", BAD_FLAGS, ids=[" ".join(a) for a, _ in BAD_FLAGS])
def test_feature_flags_bad_values_one_line_exit_2(capsys, args, needle):
    """robots.experiments.cli.main in this process (what ``python -m robots`` runs; a subprocess costs ~2 s)."""
    with pytest.raises(SystemExit) as info:
        main(args)
    out, err = capsys.readouterr()
    assert_one_line_exit_2(args, info.value.code, out, err, needle)


def test_a_bad_flag_in_a_real_process():
    out = _cli("run", "--terrain", "moon")
    assert out.returncode == 2 and out.stderr.strip() == "error: terrain 'moon': allowed are flat, slope, steps, rough"


def test_cli_guided_run_prints_heading_and_writes_json(tmp_path):
    import json

    path = tmp_path / "out.json"
    out = _cli("run", "--gait", "trot", "--mapping", "fitted", "--duration", "3", "--settle", "1",
               "--steer", "1", "--backward", "--terrain", "rough", "--json", str(path))
    assert out.returncode == 0, out.stderr
    assert "heading" in out.stdout and "network         backward   terrain rough" in out.stdout
    data = json.loads(path.read_text())
    assert data["guided"]["network"] == "backward" and data["guided"]["turn"] == 1.0
    assert len(data["samples"]["t_s"]) == 301
