"""Issue 13 on the dashboard without a browser: the feature commands' validation, and the loop
(real PyBullet) steering, walking backward, rebuilding the world on a terrain, the reflex's
switches in the probe log, and the track follower; measured from the loop's own snapshots."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from cpg.paper.constants import NETWORK_SETTINGS
from robots.model.constants import FALL_HEIGHT_M
from robots.model.frames import roll_pitch_yaw_xyzw
from robots.experiments.guided import CONTROL_PERIOD_S, Guidance, GuidedLoop, make_simulation
from robots.model.terrain import SLOPE

from app.protocol import commands as cmd
from app.protocol.settings import Settings
from app.protocol import feature_commands as fc
from app.simulation.loop import SimulationLoop
from app.protocol.readout import probe_table


@pytest.fixture()
def trot_loop():
    loop = SimulationLoop(Settings(gait="trot", mapping="fitted").with_gait_defaults("trot"), cmd.Commands())
    yield loop
    loop.stop()


def run(loop: SimulationLoop, span_s: float) -> None:
    """Advance the loop by span_s of simulated time (10 ms chunks, commands applied between)."""
    for _ in range(int(round(span_s / 0.1))):
        loop.advance_for_wall(0.1)


def put(loop: SimulationLoop, *commands) -> None:
    for c in commands:
        loop.commands.put(c)
    loop.apply_commands()


def yaw_of(loop: SimulationLoop) -> float:
    """The base's heading in the last robot state the loop handed over (its snapshot)."""
    return roll_pitch_yaw_xyzw(loop.handover.state.base_quat_xyzw)[2]


@pytest.mark.parametrize("make, needle", [
    (lambda: fc.SetTurn(1.5), "turn = 1.5: allowed range is [-1.0, 1.0]"),
    (lambda: fc.SetTurn(float("nan")), "turn = nan: allowed range"),
    (lambda: fc.SetTurn(True), "turn = True: allowed range"),
    (lambda: fc.SetTurn("left"), "turn = 'left': allowed range"),
    (lambda: fc.SetHeadingHold("yes"), "heading hold = 'yes': allowed are true, false"),
    (lambda: fc.SetTerrain("lava"), "terrain = 'lava': allowed are flat, slope, steps, rough"),
    (lambda: fc.SetReflex("strong"), "reflex = 'strong': allowed are authors, measured"),
    (lambda: fc.SetTrack("circle"), "track = 'circle': allowed are figure8"),
    (lambda: fc.SetTrack("figure8", "lidar"), "follow = 'lidar': allowed are pose, camera"),
])
def test_bad_feature_values_are_one_line_naming_the_range(make, needle):
    with pytest.raises(ValueError) as info:
        make()
    assert needle in str(info.value) and "\n" not in str(info.value)


@settings(max_examples=60, deadline=None)
@given(st.floats(allow_nan=True, allow_infinity=True))
def test_a_turn_is_taken_exactly_when_it_lies_in_the_range(turn):
    inside = math.isfinite(turn) and -1.0 <= turn <= 1.0
    if inside:
        assert fc.SetTurn(turn).turn == turn
    else:
        with pytest.raises(ValueError, match="allowed range is"):
            fc.SetTurn(turn)


def test_the_queue_admits_the_feature_commands():
    q = cmd.Commands()
    for c in (fc.SetTurn(0.5), fc.SetHeadingHold(True), fc.SetTerrain("steps"), fc.SetReflex(None), fc.SetTrack("figure8")):
        q.put(c)
    assert [type(c) for _, c in q.drain()] == list(fc.FEATURE_COMMANDS)


def test_the_steering_command_turns_the_robot_left_then_right(trot_loop):
    """SetTurn(+1) turns left, SetTurn(-1) right: heading changes measured from the loop's snapshots
    (the fitted trot turns about 19 deg/s at full turn, docs/robots-reproduction.md)."""
    loop = trot_loop
    run(loop, 2.0)
    yaw0 = yaw_of(loop)
    put(loop, fc.SetTurn(1.0))
    run(loop, 4.0)
    yaw1 = yaw_of(loop)
    put(loop, fc.SetTurn(-1.0))
    run(loop, 5.0)
    yaw2 = yaw_of(loop)
    left, right = math.remainder(yaw1 - yaw0, 2 * math.pi), math.remainder(yaw2 - yaw1, 2 * math.pi)
    assert math.degrees(left) > 30.0 and math.degrees(right) < -30.0, (math.degrees(left), math.degrees(right))
    assert not loop.sim.fallen() and loop.readout.message == ""
    assert loop._update_readout().features.steering == "turn -1.00 (right)"


def test_heading_hold_overrides_the_slider_and_says_so(trot_loop):
    loop = trot_loop
    put(loop, fc.SetHeadingHold(True), fc.SetTurn(1.0))
    assert "kept for later: the heading hold steers now" in loop.readout.message
    run(loop, 5.0)
    assert abs(math.remainder(yaw_of(loop), 2 * math.pi)) < math.radians(5.0)  # the start heading, held
    put(loop, fc.SetHeadingHold(False))  # the slider's turn takes over
    assert loop.features.guided.hold is None and loop.sim.steering.turn == 1.0


def test_a_track_suspends_the_heading_hold_which_then_holds_the_new_heading(trot_loop):
    """One steering source at a time (robots.experiments.guided.Guidance): with the hold on, following the
    track puts the hold aside; leaving the track, the hold holds the heading of that moment."""
    loop = trot_loop
    put(loop, fc.SetHeadingHold(True), fc.SetTrack("figure8"))
    g = loop.features.guided
    assert g.follower is not None and g.hold is None and loop.features.hold_heading
    assert loop._update_readout().features.steering == "track follower"
    run(loop, 3.0)
    put(loop, fc.SetTrack(None))
    assert loop.features.guided.follower is None and loop.features.guided.hold is not None
    yaw_left = yaw_of(loop)
    run(loop, 3.0)
    assert abs(math.remainder(yaw_of(loop) - yaw_left, 2 * math.pi)) < math.radians(10.0)


def test_backward_moves_the_base_backward():
    """The named setting "backward" through the sliders' command (SetCouplings): the linear walk
    goes backward (measured -1.17 m/s over 10 s; docs/robots-reproduction.md)."""
    loop = SimulationLoop(Settings(gait="walk", mapping="linear"), cmd.Commands())
    try:
        put(loop, cmd.SetCouplings(NETWORK_SETTINGS["backward"]))
        assert loop.sim.network.couplings.gamma == -0.1 and loop.sim.network.couplings.delta == -0.6
        run(loop, 2.0)
        x0 = loop.handover.state.base_position_m[0]
        run(loop, 3.0)
        speed = (loop.handover.state.base_position_m[0] - x0) / 3.0
        assert speed < -0.3 and not loop.sim.fallen(), speed
    finally:
        loop.stop()


@pytest.mark.parametrize("terrain", ["slope", "steps", "rough"])
def test_the_terrain_command_rebuilds_the_world_and_the_robot_stands_on_it(trot_loop, terrain):
    loop = trot_loop
    run(loop, 0.5)
    old = loop.sim
    put(loop, fc.SetTurn(0.5), fc.SetTerrain(terrain))
    sim = loop.sim
    assert sim is not old and old.world.closed  # a new world; the old one is closed
    assert sim.world.terrain == terrain and sim.t_s < 0.05 and sim.network is old.network
    assert loop.features.sim is sim and sim.steering is not None and sim.steering.turn == 0.5  # features carried over
    assert f"terrain: {terrain}" in loop.readout.message
    run(loop, 2.0)
    state = loop.handover.state
    height = state.base_position_m[2] - sim.world.ground_height_m(*state.base_position_m[:2])
    # on the surface (neither through it nor fallen): the trunk at trotting height above the terrain
    assert FALL_HEIGHT_M + 0.03 < height < 0.4 and not sim.fallen(), height
    assert loop._update_readout().features.terrain == terrain


def test_reflex_switches_enter_the_probe_log_with_the_reflex_as_origin(trot_loop):
    """On the slope with heading hold and the measured reflex, as `python -m robots run --terrain
    slope --steer hold --reflex` (trot -> walk at 3.55 s on the way up, walk -> trot at 8.60 s on
    the plateau): each switch is a probe row (origin "reflex"), an F(x1) mark and the marks' probe."""
    loop = trot_loop
    put(loop, fc.SetTerrain("slope"), fc.SetHeadingHold(True), fc.SetReflex("measured"))
    before = len(loop.probes.rows())
    xs = []
    for _ in range(100):
        run(loop, 0.1)
        xs.append((loop.sim.t_s, loop.handover.state.base_position_m[0]))
    rows = [r for r in loop.probes.rows()[before:] if r["origin"] == "reflex"]
    assert [(r["source"], r["target"]) for r in rows[:2]] == [("trot", "walk"), ("walk", "trot")], rows
    t = np.array(xs)

    def x_at(t_s):
        return float(np.interp(t_s, t[:, 0], t[:, 1]))

    up, plateau = SLOPE.parts_m["up"], SLOPE.parts_m["plateau"]
    assert up[0] - 0.3 <= x_at(rows[0]["command_time_s"]) <= up[1], x_at(rows[0]["command_time_s"])
    assert plateau[0] <= x_at(rows[1]["command_time_s"]) <= plateau[1]
    assert rows[0]["execution_time_s"] is not None and rows[0]["f_at_command"] is not None
    reflex_marks = [s for kind, s in loop.recording.events if kind == "reflex"]
    assert reflex_marks == pytest.approx([r["command_time_s"] for r in rows])
    assert loop.marks.probe_key == rows[-1]["key"]
    assert "(reflex)" in probe_table(tuple(loop.probes.last()))
    r = loop._update_readout()
    assert r.features.reflex == "measured" and r.features.reflex_switches == len(rows)
    assert "reflex: walk -> trot" in loop.readout.message or "reflex: trot -> walk" in loop.readout.message
    feed = loop.handover.reflex
    assert feed is not None and feed.uphill_nm == 5.8 and len(feed.signals.last(2.0)) > 500
    assert not loop.sim.fallen()
    put(loop, fc.SetReflex(None))
    assert loop.sim.torque_log is None and loop._update_readout() and loop.handover.reflex is None


def test_track_following_starts_over_and_follows_the_figure_eight(trot_loop):
    loop = trot_loop
    run(loop, 1.0)
    put(loop, fc.SetTrack("figure8"))
    assert loop.sim.t_s == 0.0
    run(loop, 6.0)
    f = loop._update_readout().features
    assert f.steering == "track follower" and f.track == "figure8"
    assert f.track_progress * loop.features.guided.follower.track.length_m > 2.0 and f.mean_path_error_m < 0.1, f
    put(loop, fc.SetTrack(None))
    assert loop.features.guided.follower is None and loop._update_readout().features.steering != "track follower"


def test_the_camera_follows_the_figure_eight_from_the_page_and_its_line_is_drawn_once(trot_loop):
    """SetTrack(follow="camera") from the page: the onboard camera steers (robots.features.camera), along
    the track within 0.15 m on average over the first 8 s; the dark line is drawn into the
    world once, however many followers the laps and resets make; off again, nothing follows."""
    from robots.engine.pybullet import p
    from robots.features.camera import CameraFollower

    loop = trot_loop
    put(loop, fc.SetTrack("figure8", "camera"))
    assert isinstance(loop.features.guided.follower, CameraFollower)
    bodies = p.getNumBodies(physicsClientId=loop.sim.world.client_id)
    run(loop, 8.0)
    f = loop._update_readout().features
    assert f.steering == "camera follower" and (f.track, f.follow) == ("figure8", "camera")
    assert f.track_progress * loop.features.guided.follower.track.length_m > 2.5 and f.mean_path_error_m < 0.15, f
    put(loop, cmd.Reset())  # a new follower on the same world
    loop.features.restart(loop.sim)
    assert p.getNumBodies(physicsClientId=loop.sim.world.client_id) == bodies
    put(loop, fc.SetTrack(None))
    assert loop.features.guided.follower is None


def test_controllers_update_at_the_same_steps_however_the_spans_are_cut():
    """The loop advances GuidedLoop in 10 ms spans, the CLI in 50 ms ones: the controllers are
    updated at the same physics steps, every CONTROL_PERIOD_S (the track follower's history)."""
    times = []
    for span_s, n in ((0.01, 100), (0.05, 20), (0.03, 33)):
        sim = make_simulation("trot", "fitted", Guidance(track="figure8"))
        guided = GuidedLoop(sim, Guidance(track="figure8"))
        for _ in range(n):
            guided.advance(span_s)
        times.append(guided.follower.history.snapshot()[:, 0])
        sim.close()
    expected = CONTROL_PERIOD_S * np.arange(20)
    for t in times:
        assert t[:20] == pytest.approx(expected, abs=1e-9)


def test_the_drive_tab_shows_the_readout_and_restores_a_rejected_value(urdf, server):
    """What the page shows from a readout (widgets, the terrain mesh and the track, the cube's
    coupling labels), what its callbacks put, and a bad value: one line, the old value kept."""
    import time

    from viser import _messages

    from app.page.drive import follow_of
    from app.protocol.features import FeatureReadout
    from app.page.gui import DashboardView
    from app.protocol.readout import Readout

    commands = cmd.Commands()
    view = DashboardView(server, commands, Settings(), urdf)
    drive, tab = view.drive, view.drive.tab
    features = FeatureReadout(turn=0.5, terrain="steps", track="figure8", follow="camera", reflex="measured",
                              steering="camera follower")
    view.show_readout(Readout(couplings=NETWORK_SETTINGS["backward"], features=features, taken_s=time.perf_counter()))
    assert (tab.turn.value, tab.backward.value, tab.terrain.value, tab.reflex.value, tab.track.value,
            tab.follow.value) == (-0.5, True, "steps", "measured", True, "the onboard camera")
    assert "figure8 (camera)" in tab.status.content
    assert view.scene.network.coupling_labels["gamma"].text == "γ \u22120.10"
    buffer = server._websock_server.get_message_buffer()
    names = {getattr(m, "name", None) for m in list(buffer.message_from_id.values())}
    assert {"/terrain/surface", "/terrain/track"} <= names
    assert "camera follower" in tab.status.content

    tab.terrain.value = "lava"  # as a client could send it
    assert not drive.send("terrain", lambda v: fc.SetTerrain(v))
    assert view.message.page[0] == "Input rejected: terrain = 'lava': allowed are flat, slope, steps, rough"
    assert tab.terrain.value == "steps" and len(commands) == 0
    tab.follow.value = "sonar"  # the follower choice: the same one line, the old value back
    assert not drive.send("follow", lambda v: fc.SetTrack("figure8", follow_of(v)))
    assert view.message.page[0] == "Input rejected: follower = 'sonar': allowed are the pose, the onboard camera"
    assert tab.follow.value == "the onboard camera" and len(commands) == 0

    drive.steer_by(0.25)  # the right arrow: steering -0.5 -> -0.25, the turn input +0.25 (left)
    tab.backward.value = False
    drive.send_backward()  # the sliders' command with the forward setting; the gamma slider moves at once
    sent = [c for _, c in commands.drain()]
    assert sent == [fc.SetTurn(0.25), cmd.SetCouplings(NETWORK_SETTINGS["forward"])]
    assert tab.turn.value == -0.25 and view.network_tab.coupling_sliders["gamma"].value == -0.6
