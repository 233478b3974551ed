"""Dashboard without a browser: fast joint update, mesh cache, command handling, export, bad input."""

from __future__ import annotations

import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import time
import urllib.request
from dataclasses import asdict
from pathlib import Path

import numpy as np
import pytest

from cpg.constants import GAITS, PERTURBATIONS, Couplings
from app import commands as cmd
from app.record import from_csv
from robots.ring import RingBuffer

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="module")
def urdf():
    from app.meshes import cached_urdf, load_urdf

    return load_urdf(cached_urdf())


@pytest.fixture(scope="module")
def server():
    import viser
    from app.server import free_port

    srv = viser.ViserServer(host="127.0.0.1", port=free_port(), verbose=False)
    yield srv
    srv.stop()


@pytest.fixture()
def loop():
    from app.loop import SimulationLoop

    sim_loop = SimulationLoop(cmd.Settings(), cmd.Commands())
    yield sim_loop
    sim_loop.stop()


# ----------------------------------------------------------------- joints

def test_fast_joint_update_equals_update_cfg(server, urdf):
    from app.scene import RobotView

    view = RobotView(server, urdf, root="/fast_test")
    rng = np.random.default_rng(3)
    for _ in range(3):
        q = rng.uniform(-1.2, 1.2, len(view.joint_names))
        view.set_joints(dict(zip(view.joint_names, q)))
        fast = [(np.array(h.wxyz), np.array(h.position)) for h in view.urdf._joint_frames]
        view.urdf.update_cfg(q)
        slow = [(np.array(h.wxyz), np.array(h.position)) for h in view.urdf._joint_frames]
        for (wf, pf), (ws, ps) in zip(fast, slow):
            assert min(np.abs(wf - ws).max(), np.abs(wf + ws).max()) < 1e-6  # q and -q: one rotation
            assert np.abs(pf - ps).max() < 1e-9
    moved = [h for h in view._handles if abs(np.array(h.wxyz)[0]) < 0.9999]
    assert len(moved) == 12  # every revolute frame really turned
    view.base.remove()


# ------------------------------------------------------------- mesh cache

def _small_urdf(tmp: Path) -> Path:
    from robots.assets import go1_urdf_path

    meshes = go1_urdf_path().parent.parent / "meshes"
    (tmp / "src").mkdir()
    shutil.copy(meshes / "hip.dae", tmp / "src" / "hip.dae")
    shutil.copy(meshes / "depthCamera.dae", tmp / "src" / "cam.dae")
    urdf = tmp / "src" / "two.urdf"
    urdf.write_text(
        """<?xml version="1.0"?>
<robot name="two">
  <material name="grey"><color rgba="0.5 0.5 0.5 1"/></material>
  <link name="base"><visual><geometry><mesh filename="hip.dae"/></geometry></visual></link>
  <link name="cam"><visual><geometry><mesh filename="cam.dae"/></geometry></visual></link>
  <joint name="j" type="revolute"><parent link="base"/><child link="cam"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>
"""
    )
    return urdf


def test_mesh_cache_simplifies_keeps_colour_and_rebuilds_on_change(tmp_path):
    import trimesh

    from app.meshes import cached_urdf, load_urdf

    source = _small_urdf(tmp_path)
    cache = tmp_path / "cache"
    path = cached_urdf(cache, source, max_faces=5000)
    glbs = sorted(path.parent.glob("meshes/*.glb"))
    assert [g.name for g in glbs] == ["cam.glb", "hip.glb"]
    hip = trimesh.load(path.parent / "meshes" / "hip.glb", force="mesh")
    original = trimesh.load(tmp_path / "src" / "hip.dae", force="mesh")
    assert len(original.faces) > 25_000 and 1000 < len(hip.faces) <= 7500
    assert abs(hip.area - original.area) < 0.1 * original.area  # the surface survives decimation
    assert tuple(hip.visual.material.baseColorFactor[:3]) == (114, 134, 171)  # the .dae's colour
    model = load_urdf(path)
    assert len(model.scene.geometry) == 2

    # Warm: same directory, nothing rewritten.
    stamp = glbs[1].stat().st_mtime_ns
    assert cached_urdf(cache, source, max_faces=5000) == path
    assert glbs[1].stat().st_mtime_ns == stamp

    # A changed source gives a new cache entry and the stale one goes.
    os.utime(tmp_path / "src" / "hip.dae", ns=(time.time_ns(), time.time_ns() + 10**9))
    new = cached_urdf(cache, source, max_faces=5000)
    assert new != path and new.is_file() and not path.exists()


def test_mesh_cache_of_go1_is_small():
    from app.meshes import cached_urdf

    path = cached_urdf()
    sizes = [g.stat().st_size for g in path.parent.glob("meshes/*.glb")]
    assert len(sizes) == 7
    assert sum(sizes) < 5_000_000  # the .dae sources are about 38 MB
    import trimesh

    from robots.assets import go1_urdf_path

    trunk = trimesh.load(path.parent / "meshes" / "trunk.glb", force="mesh")
    source = trimesh.load(go1_urdf_path().parent.parent / "meshes" / "trunk.dae", force="mesh")
    assert len(trunk.faces) < 40_000 and abs(trunk.area - source.area) < 0.1 * source.area


# ------------------------------------------------------- command handling

def test_commands_reach_the_network(loop):
    net = loop.sim.network
    q = loop.commands
    loop.advance_for_wall(0.2)
    t0 = loop.sim.t_s
    assert t0 == pytest.approx(0.2, abs=0.011)

    q.put(cmd.SetCouplings({**asdict(Couplings()), "gamma": -0.3}))
    q.put(cmd.SetLayers(asdict(GAITS["walk"].hip) | {"drive": 45.0}, asdict(GAITS["walk"].knee)))
    q.put(cmd.SetSpeed(2.0))
    q.put(cmd.SetMapping("fitted"))
    assert loop.apply_commands() == 4
    assert net.couplings.gamma == -0.3 and net.hip.drive == 45.0
    assert loop.speed == 2.0 and loop.sim.mapping == "fitted"
    logged = list(loop.applied_log)[-4:]
    assert [name for _, _, name in logged] == ["SetCouplings", "SetLayers", "SetSpeed", "SetMapping"]

    q.put(cmd.Pause())
    loop.apply_commands()
    loop.advance_for_wall(0.1)
    assert loop.sim.t_s == pytest.approx(t0, abs=1e-9)
    q.put(cmd.Step(0.02))
    loop.apply_commands()
    loop.advance_for_wall(0.1)
    assert loop.sim.t_s == pytest.approx(t0 + 0.02, abs=1e-9)

    x_before = np.array(net.x)
    q.put(cmd.Perturb("constant"))
    loop.apply_commands()
    assert np.allclose(np.array(net.x)[:4] - x_before[:4], PERTURBATIONS.constant)
    assert np.allclose(np.array(net.x)[4:], x_before[4:])

    q.put(cmd.Play())
    q.put(cmd.Transition("pronk", "switch"))
    loop.apply_commands()
    assert net.gait == "pronk" and loop.readout.gait_command == "pronk"
    assert net.hip == GAITS["pronk"].hip  # the switch took the target's Table 4 column

    # A Wait strategy for a pair without a paper window: refused with a message, no change.
    q.put(cmd.Transition("walk", "wait_switch"))
    loop.apply_commands()
    assert net.gait == "pronk" and "window" in loop.readout.message

    q.put(cmd.Reset("trot"))
    loop.apply_commands()
    assert loop.sim.t_s == 0.0 and net.gait == "trot" and len(loop.network_rows) == 0


def test_wait_transition_marks_command_and_execution(loop):
    loop.advance_for_wall(0.25)
    for _ in range(8):
        loop.advance_for_wall(0.25)
    loop.commands.put(cmd.Transition("trot"))  # walk -> trot: Wait & Switch, F(x1) in [1.52, 1.70]
    loop.apply_commands()
    assert loop.marks.window == (1.52, 1.70)
    for _ in range(4):
        loop.advance_for_wall(0.25)
    assert loop.marks.execute_s is not None and loop.marks.execute_s >= loop.marks.command_s
    assert loop.sim.network.gait == "trot"
    rows = loop.network_rows.snapshot()
    at = np.argmin(np.abs(rows[:, 0] - loop.marks.execute_s))
    assert 1.50 <= rows[at, 9] <= 1.72  # F(x1) recorded at the execution lies in the window


def test_transition_reports_its_early_and_late_outcome_and_the_pulse_curve_reaches_the_network():
    from app.loop import SimulationLoop

    loop = SimulationLoop(cmd.Settings(gait="bound", pulse_curve="paper_text").with_gait_defaults("bound"),
                          cmd.Commands())
    try:
        net = loop.sim.network
        assert net.pulse_curve == "paper_text"  # from the settings
        loop.commands.put(cmd.SetPulseCurve("authors"))
        loop.speed = 4.0
        for _ in range(4):
            loop.advance_for_wall(0.25)  # 4 s of bound
        loop.commands.put(cmd.Transition("trot"))  # bound -> trot: Wait & Power Pair
        loop.apply_commands()
        assert net.pulse_curve == "authors" and net.plan.pulse.curve == "authors"
        for _ in range(16):
            loop.advance_for_wall(0.25)
            if loop.marks.late is not None:
                break
        m = loop.marks
        assert m.switch_s == pytest.approx(net.switch_time_s) and m.switch_s > m.command_s
        assert (m.early, m.late) == ("trot", "trot")
        assert loop.sim.t_s >= m.switch_s + 10.0
        assert "at 4 s: trot, at 10 s: trot (success)" in loop._update_readout().transition
        assert cmd.Settings.from_json(loop.current_settings(cmd.Settings()).to_json()).pulse_curve == "authors"
        with pytest.raises(ValueError, match="pulse curve = 'log10': allowed are authors, paper_text"):
            cmd.SetPulseCurve("log10")
    finally:
        loop.stop()


def test_loop_survives_nonfinite_state_and_keeps_data():
    from app.loop import SimulationLoop

    loop = SimulationLoop(cmd.Settings(), cmd.Commands())
    loop.start()
    try:
        deadline = time.time() + 10
        while loop.sim.t_s < 0.5 and time.time() < deadline:
            time.sleep(0.05)
        loop.sim.network.stepper.state[0, 0, 2] = np.nan
        deadline = time.time() + 10
        while "error" not in loop.readout.message and time.time() < deadline:
            time.sleep(0.05)
        assert "error" in loop.readout.message and "robot reset" in loop.readout.message
        time.sleep(0.5)
        assert loop.alive and np.all(np.isfinite(loop.sim.network.x))
        assert loop.sim.t_s < 5.0
        header = loop.export_csv(5.0).splitlines()[0]
        assert header.startswith("t_s,x1")
        # The run that ended in the error is still there to export.
        columns, rows = from_csv(loop.export_csv(5.0, previous=True))
        assert columns[0] == "t_s" and len(rows) > 100 and rows[-1, 0] >= 0.45
        assert np.all(np.isfinite(rows[:-1, 1:9]))
    finally:
        loop.stop()
    assert not loop.alive


def test_fall_is_reported_and_reset_automatically(loop):
    import pybullet as p

    for _ in range(4):
        loop.advance_for_wall(0.25)
    # Tip the trunk onto its side (roll 90 degrees): the metrics call that a fall.
    p.resetBasePositionAndOrientation(loop.sim._robot, [0, 0, 0.15], [0.7071068, 0, 0, 0.7071068],
                                      physicsClientId=loop.sim.client_id)
    loop.advance_for_wall(0.1)
    loop._check_fall()
    assert loop.readout.fallen and "the robot fell at t = " in loop.readout.message
    assert loop.sim.t_s > 1.0
    loop._fall_seen_wall -= 2.0  # a second later the option (on by default) resets the robot
    loop._check_fall()
    assert loop.sim.t_s == 0.0 and not loop.sim.fallen() and "robot was reset" in loop.readout.message
    assert loop.previous_run is not None and loop.previous_run[0][-1, 0] > 1.0  # still exportable


# ------------------------------------------------------------------ export

def test_export_round_trip(loop, tmp_path):
    from app.__main__ import load_settings, parse_args

    for _ in range(6):
        loop.advance_for_wall(0.25)
    columns, rows = from_csv(loop.export_csv(1.0))
    assert columns[:10] == ("t_s",) + tuple(f"x{i}" for i in range(1, 9)) + ("F_x1",)
    assert "base_x_m" in columns and "contact4" in columns
    assert 450 <= len(rows) <= 502  # 1 s at 500 Hz
    assert np.all(np.diff(rows[:, 0]) > 0)
    assert np.allclose(rows[-1, 1:9], loop.sim.network.x, atol=1e-5)

    settings = cmd.Settings(gait="bound", speed=0.5, couplings={**asdict(Couplings()), "delta": -0.2},
                            strategy="power_pair", window=[0.5, 1.0],
                            pulse={"gain_ratio": 2.0, "duration_s": 0.1, "rise_fraction": 0.1,
                                   "fall_fraction": 0.1, "neurons": [1, 2]}).with_gait_defaults("bound")
    current = loop.current_settings(settings)
    assert current.gait == "walk" and current.couplings == asdict(loop.sim.network.couplings)
    path = tmp_path / "settings.json"
    path.write_text(settings.to_json())
    loaded = load_settings(parse_args(["--config", str(path)]))
    assert loaded == settings.validate()
    assert cmd.Settings.from_json(current.to_json()) == current


def test_settings_upload_from_the_page():
    """What "Load settings JSON" does with an uploaded file: validated, then applied."""
    from app.server import Dashboard, free_port

    settings = cmd.Settings(gait="bound", speed=0.5, couplings={**asdict(Couplings()), "delta": -0.2},
                            plot_window_s=6.0, follow_camera=False, mapping="linear").with_gait_defaults("bound")
    with Dashboard(port=free_port(), log=lambda line: None) as dashboard:
        view, loop = dashboard.view, dashboard.loop
        view.apply_settings_json(settings.to_json().encode())
        deadline = time.time() + 10
        while loop.sim.network.couplings.delta != -0.2 and time.time() < deadline:
            time.sleep(0.02)
        assert loop.sim.network.gait == "bound" and loop.sim.network.hip == GAITS["bound"].hip
        assert loop.sim.network.couplings.delta == -0.2 and loop.speed == 0.5 and loop.sim.mapping == "linear"
        assert view.plot_window_s == 6.0 and not view.follow_camera and view.speed.value == 0.5
        assert cmd.Settings.from_json(view.settings_json()).couplings["delta"] == -0.2
        for content, needle in ((b"{not json", "not valid JSON"), (b'{"speed": 40}', "speed = 40"),
                                (b"\xff\xfe", "not UTF-8"), (b" " * 70_000, "at most 65536")):
            with pytest.raises(ValueError, match=needle):
                view.apply_settings_json(content)
        assert loop.speed == 0.5  # a rejected file changes nothing
        # The publisher thread pushes poses, plots and readouts without a display error.
        deadline = time.time() + 10
        while min(loop.pose_pushes, loop.plot_pushes, loop.readout_pushes) == 0 and time.time() < deadline:
            time.sleep(0.05)
        assert loop.pose_pushes > 0 and loop.plot_pushes > 0 and loop.readout_pushes > 0
        assert "display error" not in loop.readout.message and loop.alive


def test_ring_buffer_is_bounded():
    buf = RingBuffer(("t_s", "v"), 100)
    for k in range(25):
        buf.append(np.column_stack([np.arange(10) + 10 * k, np.ones(10) * k]))
    data = buf.snapshot()
    assert len(buf) == 100 and data.shape == (100, 2)
    assert np.array_equal(data[:, 0], np.arange(150, 250))
    assert np.array_equal(buf.last(9.0)[:, 0], np.arange(240, 250))


# --------------------------------------------------------------- bad input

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
        (lambda: cmd.Settings(pulse_curve="text").validate(), "pulse_curve = 'text'"),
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
        (lambda: cmd.Settings.from_json('{"speed": 9}'), "speed = 9"),
        (lambda: cmd.Settings.from_json('{"sped": 1}'), "unknown key 'sped'"),
        (lambda: cmd.Settings.from_json("{not json"), "not valid JSON"),
        (lambda: cmd.Settings.from_json("[1, 2]"), "expected a JSON object"),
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


def test_export_span_is_validated(loop):
    with pytest.raises(ValueError, match=r"export span = 1000"):
        loop.export_csv(1000)


def _run_cli(*args, timeout=60):
    return subprocess.run([sys.executable, "-m", "app", *args], cwd=ROOT, capture_output=True, text=True,
                          timeout=timeout)


def test_cli_bad_input_exit_code_2(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"couplings": {"alpha": 5, "beta": 0, "gamma": 0, "delta": 0}}))
    for args, needle in (
        (["--config", str(bad)], "alpha = 5"),
        (["--config", str(tmp_path / "missing.json")], "cannot read"),
        (["--port", "70000"], "--port 70000"),
        (["--gait", "gallop"], "invalid choice"),
    ):
        result = _run_cli(*args)
        assert result.returncode == 2, result.stderr
        assert needle in result.stderr and "Traceback" not in result.stderr


def test_cli_busy_port_is_an_error():
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        sock.listen(1)
        port = sock.getsockname()[1]
        result = _run_cli("--port", str(port))
    assert result.returncode == 2
    assert f"port {port}" in result.stderr and "busy" in result.stderr and "Traceback" not in result.stderr


def test_cli_serves_warns_off_loopback_and_stops_on_ctrl_c():
    from app.server import free_port, is_loopback

    assert is_loopback("127.0.0.1") and is_loopback("::1") and is_loopback("localhost")
    assert not is_loopback("0.0.0.0") and not is_loopback("192.168.1.4")
    port = free_port()
    proc = subprocess.Popen([sys.executable, "-m", "app", "--host", "0.0.0.0", "--port", str(port)], cwd=ROOT,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        line = ""
        deadline = time.time() + 60
        while "serving" not in line and time.time() < deadline:
            line = proc.stdout.readline()
        assert f"http://0.0.0.0:{port}" in line
        with urllib.request.urlopen(f"http://127.0.0.1:{port}/", timeout=10) as page:
            assert page.status == 200
        proc.send_signal(signal.SIGINT)
        assert proc.wait(timeout=20) == 0
        err = proc.stderr.read()
        assert "anyone who can reach port" in err and "Traceback" not in err
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    with socket.socket() as sock:  # the port is free again
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        sock.bind(("127.0.0.1", port))


# --------------------------------------------------------------- lighting

def _scene_messages(server, kind):
    """Messages of one type that a browser connecting now would receive (viser's buffer)."""
    buffer = server._websock_server.get_message_buffer()
    deadline = time.time() + 10
    found = []
    while not found and time.time() < deadline:
        found = [m for m in list(buffer.message_from_id.values()) if isinstance(m, kind)]
        time.sleep(0.02)
    return found


def test_lighting_defaults_to_fill_light_and_follows_the_settings(urdf):
    """Environment map off by default (software WebGL draws about twice as fast without it,
    docs/app-performance.md) with a hemisphere fill light; on: the map, no fill light.
    The setting survives the settings JSON and a bad value is one line."""
    import viser
    from viser import _messages

    from app.gui import DashboardView
    from app.server import free_port

    for environment in (False, True):
        server = viser.ViserServer(host="127.0.0.1", port=free_port(), verbose=False)
        try:
            settings = cmd.Settings(environment_light=environment)
            view = DashboardView(server, cmd.Commands(), settings, urdf)
            maps = _scene_messages(server, _messages.EnvironmentMapMessage)
            assert maps and (maps[-1].hdri_data is not None) == environment
            fills = [m for m in _scene_messages(server, _messages.HemisphereLightMessage)
                     if m.name == "/lights/fill"]
            assert len(fills) == 1 and fills[0].props.intensity > 0
            visible = [m for m in _scene_messages(server, _messages.SetSceneNodeVisibilityMessage)
                       if m.name == "/lights/fill"]
            # viser sends a visibility message only for a node added hidden
            assert bool(visible and not visible[-1].visible) == environment
            assert view.environment.value == environment
            assert cmd.Settings.from_json(view.settings_json()).environment_light == environment
        finally:
            server.stop()
    with pytest.raises(ValueError, match="environment_light"):
        cmd.Settings(environment_light="yes").validate()


# ------------------------------------------------------------ network cube

def test_network_cube_follows_the_paper_figure():
    """Fig. "8neuron"(b): hip neurons on the top face, each knee neuron under its hip
    neuron, and both rings (alpha: 1 -> 3 -> 2 -> 4, beta: 5 -> 8 -> 6 -> 7) along the
    cube's edges, never across a face."""
    from cpg.constants import BOTTOM_RING, TOP_RING, VERTICAL_PAIRS
    from app.layout import neuron_label, neuron_positions

    size = 0.25
    pos = neuron_positions(size)
    assert np.allclose(pos[:4, 2], size) and np.allclose(pos[4:, 2], 0.0)
    for hip, knee in VERTICAL_PAIRS:
        assert np.allclose(pos[hip - 1, :2], pos[knee - 1, :2])
    assert len({tuple(p) for p in np.round(pos, 9)}) == 8  # eight distinct corners
    for ring in (TOP_RING, BOTTOM_RING):
        for a, b in zip(ring, ring[1:] + ring[:1]):
            assert np.linalg.norm(pos[a - 1] - pos[b - 1]) == pytest.approx(size), (a, b)
    assert neuron_label(1) == "1 LH" and neuron_label(7) == "7 RF"
    with pytest.raises(ValueError, match="neuron = 9: allowed are 1-8"):
        neuron_label(9)


def test_csv_keeps_every_sample_time_of_a_long_run():
    """500 Hz samples after 20 minutes of simulated time stay distinct in the CSV."""
    from app.record import to_csv

    t = 1200.0 + 0.002 * np.arange(10)
    rows = np.column_stack([t, np.full(10, 0.123456789)])
    columns, back = from_csv(to_csv(("t_s", "x1"), rows))
    assert columns == ("t_s", "x1") or list(columns) == ["t_s", "x1"]
    assert len(np.unique(back[:, 0])) == 10 and np.allclose(back[:, 0], t, atol=1e-6)
    assert np.allclose(back[:, 1], 0.123457, atol=1e-6)
    _, speeds = from_csv(to_csv(("t_s", "forward_speed_m_per_s"), np.array([[1.0, 1.2e-8]])))
    assert speeds[0, 1] == pytest.approx(1.2e-8)  # 6 significant digits, not 6 decimals


# ------------------------------------------------------------ page messages

def test_page_messages_stay_until_replaced_or_old_and_bad_choices_are_rejected(urdf):
    """A rejected input stays on the page (the loop's 4 Hz readout used to wipe it within
    0.25 s); a newer loop message replaces it; after MESSAGE_HOLD_S it clears. A strategy
    string the widget does not offer (a client can send any) is one line, not a crash.
    Edited Power Pair values survive the network's parameter changes."""
    import viser

    from app.gui import DashboardView
    from app.loop import MESSAGE_HOLD_S, Readout
    from app.server import free_port

    server = viser.ViserServer(host="127.0.0.1", port=free_port(), verbose=False)
    try:
        commands = cmd.Commands()
        view = DashboardView(server, commands, cmd.Settings(), urdf)
        view.strategy.value = "jump"
        view._put(lambda: view._transition_command("trot"))  # what a click on "trot" does
        assert "Input rejected: strategy = 'jump'" in view.message_md.content and len(commands) == 0
        view.show_readout(Readout())  # the loop's readout, no message of its own
        assert "strategy = 'jump'" in view.message_md.content
        view.show_readout(Readout(message="perturbation: random at t = 1.00 s", message_s=time.perf_counter()))
        assert "perturbation: random" in view.message_md.content
        view._loop_message = (view._loop_message[0], time.perf_counter() - MESSAGE_HOLD_S - 1.0)
        view._page_message = (view._page_message[0], time.perf_counter() - MESSAGE_HOLD_S - 1.0)
        view.show_readout(Readout())
        assert view.message_md.content.strip() == ""

        # Edited pulse values stay while "Use edited parameters" is ticked.
        view.use_edited.value = True
        view.pulse_inputs["gain_ratio"].value = 3.3
        view._fill_pair_defaults()
        assert view.pulse_inputs["gain_ratio"].value == 3.3
        view._fill_pair_defaults(force=True)  # another pair chosen for the fields
        assert view.pulse_inputs["gain_ratio"].value != 3.3
    finally:
        server.stop()


def test_symmetry_readout_uses_the_papers_symbols():
    """The page's H/K line (cpg.symmetry from the measured lags) in the paper's notation."""
    from types import SimpleNamespace

    from cpg.constants import GAIT_SYMMETRIES
    from app.loop import symmetry_text

    trot = SimpleNamespace(stable=True, lags=GAIT_SYMMETRIES["trot"].lags)
    assert symmetry_text(trot) == "H = D₂(k, ω²), K = Z₂(k), H/K = Z₂(ω²)"
    assert symmetry_text(SimpleNamespace(stable=False, lags=GAIT_SYMMETRIES["trot"].lags)) == "-"
