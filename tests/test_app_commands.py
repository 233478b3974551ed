"""Commands and settings from the page: validation, one line per bad value, the queue, uploads."""

from __future__ import annotations

import time
from dataclasses import asdict

import numpy as np
import pytest

from cpg.paper.constants import GAITS, Couplings
from app.protocol import commands as cmd
from app.protocol.settings import Settings
from robots.ring import RingBuffer



def test_settings_upload_from_the_page():
    """What "Load settings JSON" does with an uploaded file: validated, then applied."""
    from app.server import Dashboard, free_port

    settings = Settings(gait="bound", speed=0.5, couplings={**asdict(Couplings()), "delta": -0.2},
                            plot_window_s=6.0, follow_camera=False, mapping="linear", terrain="slope",
                            reflex="measured", turn=0.5).with_gait_defaults("bound")
    with Dashboard(port=free_port(), log=lambda line: None, live_intervals=False) as dashboard:
        view, loop = dashboard.view, dashboard.loop
        view.apply_settings_json(settings.to_json().encode())
        deadline = time.time() + 10
        while (loop.sim.network.couplings.delta != -0.2 or loop.clock.speed != 0.5) and time.time() < deadline:
            time.sleep(0.02)
        assert loop.sim.network.gait == "bound" and loop.sim.network.hip == GAITS["bound"].hip
        assert loop.sim.network.couplings.delta == -0.2 and loop.clock.speed == 0.5 and loop.sim.mapping == "linear"
        assert view.plot_window_s == 6.0 and not view.scene.follow_camera and view.run_tab.speed.value == 0.5
        # the page's export reads the network's settings from the loop's readout snapshots
        while (view.last_readout is None or view.last_readout.couplings.delta != -0.2) and time.time() < deadline:
            time.sleep(0.02)
        assert Settings.from_json(view.settings_json()).couplings.delta == -0.2
        # The Drive tab's settings (issue 13) come with it and go back out in the download.
        while loop.sim.world.terrain != "slope" and time.time() < deadline + 20:
            time.sleep(0.05)
        f = loop.features
        assert loop.sim.world.terrain == "slope" and f.reflex_setting == "measured" and f.turn == 0.5
        while (view.last_readout is None or view.last_readout.features.terrain != "slope") and time.time() < deadline + 30:
            time.sleep(0.05)
        out = Settings.from_json(view.settings_json())
        assert (out.terrain, out.reflex, out.turn, out.heading_hold, out.track) == ("slope", "measured", 0.5, False, None)
        assert out.feature_commands(out) == ()  # uploading it again changes nothing of the Drive tab
        for content, needle in ((b"{not json", "not valid JSON"), (b'{"speed": 40}', "speed = 40"),
                                (b"\xff\xfe", "not UTF-8"), (b" " * 70_000, "at most 65536"),
                                (b'{"speed": 1' + b"0" * 400 + b"}", "speed = 1000"),
                                (b"[" * 30_000 + b"]" * 30_000, "nested too deeply")):
            with pytest.raises(ValueError, match=needle):
                view.apply_settings_json(content)
        assert loop.clock.speed == 0.5  # a rejected file changes nothing
        # The publisher thread pushes poses, plots and readouts without a display error.
        deadline = time.time() + 10
        while min(loop.publisher.pose_pushes, loop.publisher.plot_pushes, loop.publisher.readout_pushes) == 0 and time.time() < deadline:
            time.sleep(0.05)
        assert loop.publisher.pose_pushes > 0 and loop.publisher.plot_pushes > 0 and loop.publisher.readout_pushes > 0
        assert "display error" not in loop.readout.message and loop.alive


def test_drive_settings_of_a_config_are_in_force_from_the_start():
    """--config with the Drive tab's settings: the dashboard starts on that terrain with that turn."""
    from app.server import Dashboard, free_port

    settings = Settings(terrain="steps", turn=-0.25, heading_hold=True)
    assert [type(c).__name__ for c in settings.feature_commands()] == ["SetTerrain", "SetHeadingHold", "SetTurn"]
    with Dashboard(settings, port=free_port(), log=lambda line: None, live_intervals=False) as dashboard:
        loop = dashboard.loop
        deadline = time.time() + 30
        while loop.sim.world.terrain != "steps" and time.time() < deadline:
            time.sleep(0.05)
        assert loop.sim.world.terrain == "steps"
        assert loop.features.turn == -0.25 and loop.features.hold_heading
    for bad, needle in (({"terrain": "moon"}, "terrain = 'moon': allowed are flat"), ({"turn": 2}, "turn = 2"),
                        ({"reflex": "x"}, "reflex = 'x'"), ({"track": "circle"}, "track = 'circle'"),
                        ({"follow": "sonar"}, "follow = 'sonar': allowed are pose, camera")):
        with pytest.raises(ValueError, match=needle):
            Settings(**bad).validate()


def test_ring_buffer_is_bounded():
    buf = RingBuffer(("t_s", "v"), 100)
    for k in range(25):
        buf.append(np.column_stack([np.arange(10) + 10 * k, np.ones(10) * k]))
    data = buf.snapshot()
    assert len(buf) == 100 and data.shape == (100, 2)
    assert np.array_equal(data[:, 0], np.arange(150, 250))
    assert np.array_equal(buf.last(9.0)[:, 0], np.arange(240, 250))


@pytest.mark.parametrize(
    "make, needle",
    [
        (lambda: cmd.Transition("gallop"), "target gait = 'gallop'"),
        (lambda: cmd.Transition("trot", "jump"), "strategy = 'jump'"),
        (lambda: cmd.Transition("trot", "wait_switch", window=(1.8, 1.2)), "low <= high"),
        (lambda: cmd.Transition("trot", "wait_switch", window=(0.1, 2.5)), "window high = 2.5"),
        (lambda: cmd.Transition("walk", "power_pair", pulse={"gain_ratio": 20.0, "duration_s": 0.1,
                                "rise_fraction": 0.1, "fall_fraction": 0.1, "neurons": [1, 3]}), "pulse.gain_ratio = 20.0"),
        (lambda: cmd.Transition("walk", "power_pair", pulse={"gain_ratio": 2.0, "duration_s": 0.1,
                                "rise_fraction": 0.1, "fall_fraction": 0.1, "neurons": [5]}), "pulse.neurons"),
        (lambda: cmd.Transition("walk", "power_pair", pulse={"gain_ratio": 2.0, "duration_s": 0.1,
                                "rise_fraction": 0.1, "fall_fraction": 0.1, "neurons": [1],
                                "curve": "cubic"}), "pulse.curve = 'cubic': allowed are authors, paper_text"),
        (lambda: Settings(pulse_curve="text").validate(), "pulse_curve = 'text'"),
        (lambda: cmd.SetCouplings({"alpha": -0.15, "beta": -0.15, "gamma": float("nan"), "delta": -0.1}), "gamma = nan"),
        (lambda: cmd.SetCouplings({"alpha": 3.0, "beta": -0.15, "gamma": -0.6, "delta": -0.1}), "alpha = 3.0"),
        (lambda: cmd.SetLayers(asdict(GAITS["walk"].hip) | {"drive": -1.0}, asdict(GAITS["walk"].knee)), "hip.drive = -1.0"),
        (lambda: cmd.SetLayers({"a": 1}, asdict(GAITS["walk"].knee)), "hip = "),
        (lambda: cmd.SetSpeed(8.0), "speed = 8.0: allowed range is [0.25, 4.0]"),
        (lambda: cmd.SetSpeed("fast"), "speed = 'fast'"),
        (lambda: cmd.Step(5.0), "step = 5.0"),
        (lambda: cmd.Perturb("kick"), "perturbation = 'kick'"),
        (lambda: cmd.SetMapping("../../etc/passwd"), "mapping = '../../etc/passwd'"),
        (lambda: cmd.Reset("gallop"), "gait = 'gallop'"),
        (lambda: cmd.SetAutoReset("yes"), "auto reset on fall = 'yes'"),
        (lambda: Settings.from_json('{"speed": 9}'), "speed = 9"),
        (lambda: Settings.from_json('{"sped": 1}'), "unknown key 'sped'"),
        (lambda: Settings.from_json("{not json"), "not valid JSON"),
        (lambda: Settings.from_json("[1, 2]"), "expected a JSON object"),
    ],
)
def test_bad_input_is_one_clear_line(make, needle):
    with pytest.raises(ValueError) as info:
        make()
    message = str(info.value)
    assert needle in message and "\n" not in message


def test_commands_queue_rejects_foreign_objects():
    queue = cmd.Commands()
    with pytest.raises(TypeError):
        queue.put("import os")
    assert len(queue) == 0


def test_the_track_follower_is_a_setting_and_its_change_one_command():
    """Settings.follow (issue 13, the Drive tab's "Steered by") round-trips through the JSON, and
    a settings file that only changes the follower puts one SetTrack with it."""
    from app.protocol import feature_commands as fc

    s = Settings(track="figure8", follow="camera")
    assert Settings.from_json(s.to_json()) == s.validate()
    assert s.feature_commands(Settings(track="figure8")) == (fc.SetTrack("figure8", "camera"),)
    assert Settings().follow == "pose"
