"""The Go1 model, its constants, kinematics and the simulation loop (real PyBullet, p.DIRECT)."""

import math
import re
import subprocess
import sys
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from conftest import require

require("robots.engine.pybullet")

from robots.model import kinematics  # noqa: E402
from robots.mapping.mappings import PerSampleMapping  # noqa: E402
from robots.model.assets import go1_urdf_path, package_share_dir, resolve_package_uri  # noqa: E402
from robots.model.constants import (  # noqa: E402
    ABDUCTION_JOINTS,
    CALF_LENGTH_M,
    JOINT_LIMITS,
    JOINTS,
    NEURON_TO_JOINT,
    THIGH_LENGTH_M,
)
from robots.model.frames import wxyz_to_xyzw, xyzw_to_wxyz  # noqa: E402
from robots.mapping.mappings import NonFiniteTargetError  # noqa: E402
from robots.sim.simulation import Go1Simulation  # noqa: E402


def test_model_comes_from_installed_package():
    path = go1_urdf_path()
    assert path.is_file() and path.name == "go1.urdf"
    assert "example-robot-data" in str(package_share_dir())
    meshes = [m.get("filename") for m in ET.parse(path).getroot().iter("mesh")]
    assert meshes and all(m.startswith("package://example-robot-data/") for m in meshes)
    for uri in set(meshes):
        assert resolve_package_uri(uri).is_file(), uri
    with pytest.raises(ValueError, match="package://"):
        resolve_package_uri("package://other/thing.dae")


def test_joint_names_limits_and_neuron_assignment_match_urdf():
    root = ET.parse(go1_urdf_path()).getroot()
    revolute = {j.get("name"): j for j in root.iter("joint") if j.get("type") == "revolute"}
    assert set(JOINTS) == set(revolute)
    for name, joint in revolute.items():
        lim = joint.find("limit")
        assert JOINT_LIMITS[name].lower_rad == float(lim.get("lower"))
        assert JOINT_LIMITS[name].upper_rad == float(lim.get("upper"))
    assert JOINT_LIMITS["FR_thigh_joint"].effort_nm == 23.7
    assert JOINT_LIMITS["FR_calf_joint"].effort_nm == 35.55
    assert JOINT_LIMITS["RL_calf_joint"].upper_rad == -0.888
    # Paper: neurons 1-4 hip of LH, RH, RF, LF = Go1 RL, RR, FR, FL; 5-8 the knees.
    assert [NEURON_TO_JOINT[n] for n in range(1, 9)] == [
        "RL_thigh_joint", "RR_thigh_joint", "FR_thigh_joint", "FL_thigh_joint",
        "RL_calf_joint", "RR_calf_joint", "FR_calf_joint", "FL_calf_joint",
    ]
    # Leg lengths are the URDF's joint offsets.
    calf = revolute["FR_calf_joint"].find("origin").get("xyz").split()
    assert float(calf[2]) == -THIGH_LENGTH_M
    foot = [j for j in root.iter("joint") if j.get("name") == "FR_foot_fixed"][0]
    assert float(foot.find("origin").get("xyz").split()[2]) == -CALF_LENGTH_M


def test_pybullet_sees_the_same_joint_limits():
    with Go1Simulation("stand") as sim:
        from robots.engine.pybullet import p

        for name, index in sim.world.joint_index.items():
            info = p.getJointInfo(sim.world.robot, index, physicsClientId=sim.world.client_id)
            assert info[1].decode() == name
            assert info[8] == pytest.approx(JOINT_LIMITS[name].lower_rad)
            assert info[9] == pytest.approx(JOINT_LIMITS[name].upper_rad)


def test_quaternion_conventions_round_trip():
    q = np.array([0.1, -0.2, 0.3, 0.927])
    assert np.array_equal(xyzw_to_wxyz(q), [0.927, 0.1, -0.2, 0.3])
    assert np.array_equal(wxyz_to_xyzw(xyzw_to_wxyz(q)), q)


@settings(max_examples=200, deadline=None)
@given(st.floats(-0.6, 2.5), st.floats(-2.8, -0.9))
def test_kinematics_round_trip(thigh, calf):
    foot = kinematics.forward(thigh, calf)
    q1, q2 = kinematics.inverse(foot)
    assert np.allclose(kinematics.forward(q1, q2), foot, atol=1e-9)
    assert q2 == pytest.approx(calf, abs=1e-6)
    assert math.remainder(q1 - thigh, 2 * math.pi) == pytest.approx(0.0, abs=1e-6)


def test_kinematics_sign_conventions_and_reach():
    # Positive thigh swings the foot backward; straight leg at thigh 0 is straight down.
    assert kinematics.forward(0.3, -0.888)[0] < kinematics.forward(0.0, -0.888)[0]
    assert np.allclose(kinematics.forward(0.0, 0.0), [0.0, -0.426])
    with pytest.raises(kinematics.UnreachableError, match="reachable range"):
        kinematics.inverse([0.0, -0.5])


def test_stand_holds_height_and_abduction():
    with Go1Simulation("stand") as sim:
        sim.advance(0.5)
        h0 = sim.state().base_position_m[2]
        heights, abduction = [], []
        for _ in range(20):
            sim.advance(0.1)
            s = sim.state()
            heights.append(s.base_position_m[2])
            abduction += [s.joint_angles_rad[j] for j in ABDUCTION_JOINTS]
        assert max(abs(h - h0) for h in heights) < 0.01
        assert max(abs(a) for a in abduction) < math.radians(0.5)
        assert not sim.fallen()


def test_five_second_trot_moves_forward_without_falling():
    with Go1Simulation("trot", "linear") as sim:
        x0 = sim.state().base_position_m[0]
        worst_abduction = 0.0
        for _ in range(50):
            sim.advance(0.1)
            s = sim.state()
            worst_abduction = max(worst_abduction, max(abs(s.joint_angles_rad[j]) for j in ABDUCTION_JOINTS))
        assert sim.t_s == pytest.approx(5.0)
        assert sim.network.t_s == pytest.approx(5.0)  # clocks in step
        assert not sim.fallen()
        assert sim.state().base_position_m[0] - x0 > 0.5
        assert sim.metrics.summary(2.0).mean_speed_m_per_s > 0.1
        assert worst_abduction < math.radians(0.5)
        assert len(sim.metrics.t) == 501


@pytest.mark.parametrize("mapping", ["linear", "fitted", "top_layer"])
def test_two_identical_runs_are_bit_identical_and_independent(mapping):
    a = Go1Simulation("trot", mapping)
    b = Go1Simulation("trot", mapping)
    assert a.world.client_id != b.world.client_id
    a.advance(1.2)
    b.advance(0.3)
    b.advance(0.9)  # different span split, same result
    sa, sb = a.state(), b.state()
    assert np.array_equal(sa.base_position_m, sb.base_position_m)
    assert np.array_equal(sa.neuron_x, sb.neuron_x)
    assert sa.joint_angles_rad == sb.joint_angles_rad
    assert np.array_equal(a.metrics.forward_speed, b.metrics.forward_speed)
    a.reset()
    a.advance(1.2)
    assert np.array_equal(a.state().base_position_m, sb.base_position_m)
    a.close()
    b.close()


def test_foot_positions_agree_with_planar_kinematics():
    with Go1Simulation("stand") as sim:
        s = sim.state()
        q = s.joint_angles_rad
        # Base upright at start: the foot is below the hip by the planar leg's z.
        z = kinematics.forward(q["FR_thigh_joint"], q["FR_calf_joint"])[1]
        assert s.foot_positions_m.shape == (4, 3)
        assert np.all(np.abs(s.foot_positions_m[:, 2] - (s.foot_positions_m[:, 2].mean())) < 1e-6)
        assert s.foot_positions_m[0, 2] == pytest.approx(0.02 + 0.002, abs=1e-6)
        assert z < -0.15


class _NaNAfter(PerSampleMapping):
    name = "nan-after"

    def __init__(self, t_s):
        self.t_s = t_s

    def reset(self):
        pass

    def targets(self, x, gait, t_s):
        from robots.mapping.mappings import LinearMapping

        out = LinearMapping().targets(x, gait, t_s)
        if t_s >= self.t_s:
            out[5] = float("nan")
        return out


def test_non_finite_target_stops_the_run_and_keeps_samples():
    with Go1Simulation("walk") as sim:
        sim.set_mapping(_NaNAfter(0.25))
        with pytest.raises(NonFiniteTargetError, match="neuron 6"):
            sim.advance(1.0)
        assert sim.t_s == pytest.approx(0.25)
        assert len(sim.metrics.t) == 26 and sim.metrics.t[-1] == pytest.approx(0.25)
        assert "non-finite" in sim.error
        with pytest.raises(FloatingPointError):
            sim.advance(0.1)


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "robots", *args], capture_output=True, text=True, timeout=120)


@pytest.mark.parametrize(
    "args, needle",
    [
        (["run", "--gait", "gallop"], "gait 'gallop'"),
        (["run", "--mapping", "cubic"], "mapping 'cubic'"),
        (["run", "--duration", "-1"], "duration -1.0"),
        (["run", "--from", "walk", "--to", "walk", "--command-time", "1"], "transition walk -> walk"),
        (["run", "--from", "walk", "--to", "canter", "--command-time", "1"], "gait 'canter'"),
        (["run", "--from", "bound", "--to", "trot", "--command-time", "30", "--duration", "20"], "command time 30.0"),
        (["table", "--workers", "0"], "--workers: 0: must be >= 1"),
        (["table", "--trials", "0"], "--trials: 0: must be >= 1"),
        (["study", "--chunk", "0"], "--chunk: 0: must be >= 1"),
        (["speeds", "--workers", "0"], "--workers: 0: must be >= 1"),
        (["speeds", "--resume"], "--resume: needs --store FILE"),
        (["speeds", "--mappings", "linear,bogus"], "mapping 'bogus'"),
    ],
)
def test_bad_input_one_line_exit_2(args, needle):
    out = _cli(*args)
    assert out.returncode == 2, out
    lines = [ln for ln in out.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1, out.stderr
    assert needle in lines[0] and "Traceback" not in out.stderr


def test_cli_run_prints_and_writes_json(tmp_path):
    import json

    path = tmp_path / "out.json"
    out = _cli("run", "--gait", "trot", "--duration", "2", "--settle", "1", "--json", str(path))
    assert out.returncode == 0, out.stderr
    assert "forward speed" in out.stdout
    data = json.loads(path.read_text())
    assert data["result"]["summary"]["fallen"] is False
    assert len(data["samples"]["t_s"]) == 201


def test_table_command_times_and_layout():
    import argparse

    from cpg.edge.argtypes import OneLineParser, add_list, pair
    from robots.experiments.tables import format_table6, success_percent
    from robots.experiments.trials import command_times

    times = command_times(50)
    assert times[0] == 10.0 and times[-1] < 11.0 and np.allclose(np.diff(times), 0.02)
    parser = OneLineParser()
    add_list(parser, "--pairs", pair)
    assert parser.parse_args(["--pairs", "bound:trot,walk:pace"]).pairs == [("bound", "trot"), ("walk", "pace")]
    with pytest.raises(argparse.ArgumentTypeError, match="walk:walk"):
        pair("walk:walk")
    ours = success_percent([
        {"source": "bound", "target": "trot", "success": True},
        {"source": "bound", "target": "trot", "success": False},
    ])
    assert ours == {("bound", "trot"): 50.0}
    text = format_table6(ours)
    assert "50.0 / 100.0" in text and text.count("\n") == 6


def test_foot_contacts_come_from_pybullet():
    """Standing, all four lower legs touch the ground; in trot each leg also swings, and
    diagonal legs (RL with FR, RR with FL) are on the ground together most of the time."""
    with Go1Simulation("stand") as sim:
        sim.advance(1.0)
        assert sim.state().foot_contacts.tolist() == [True] * 4
    with Go1Simulation("trot", mapping="fitted") as sim:
        sim.advance(3.0)
        contacts = []
        for _ in range(200):
            sim.advance(0.01)
            contacts.append(sim.state().foot_contacts)
    c = np.array(contacts, float)  # legs RL, RR, FR, FL
    assert np.all((c.mean(axis=0) > 0.3) & (c.mean(axis=0) < 0.95)), c.mean(axis=0)
    same = lambda a, b: float(np.mean(c[:, a] == c[:, b]))  # noqa: E731
    assert same(0, 2) > same(0, 3) and same(1, 3) > same(1, 2)


def test_recent_forward_speed_is_the_mean_of_the_last_samples():
    from robots.sim.metrics import MetricsRecorder

    m = MetricsRecorder(0.01, capacity=50)
    assert math.isnan(m.recent_forward_speed(0.5))
    for k in range(100):  # speed = k, past the capacity: only the last 50 are kept
        m.record(0.01 * k, float(k), 0.3, 0.0, 0.0, 0.0, 0.0, 0.0)
    assert m.recent_forward_speed(0.045) == pytest.approx(np.mean([95, 96, 97, 98, 99]))
    assert m.recent_forward_speed(10.0) == pytest.approx(np.mean(range(50, 100)))


@pytest.mark.parametrize("kwargs, needle", [
    (dict(physics_hz=50.0), "physics_hz = 50.0: allowed range is [100, 20000]"),
    (dict(cpg_dt_s=3e-4), "cpg_dt_s = 0.0003: must divide the physics step"),
    (dict(trace_s=0.0), "trace_s = 0.0: must be a finite number > 0"),
])
def test_sim_config_names_the_bad_value(kwargs, needle):
    from robots.sim.simulation import SimConfig

    with pytest.raises(ValueError, match=re.escape(needle)):
        SimConfig(**kwargs)


def test_speeds_go_through_the_store_and_redraw_from_it(tmp_path):
    """robots speeds (Table 5) through the one batch layer: --store, then --from-store prints the
    same table without running anything."""
    store = tmp_path / "speeds.jsonl"
    ran = _cli("speeds", "--mappings", "linear", "--duration", "1.5", "--settle", "0.5", "--workers", "1",
               "--store", str(store))
    assert ran.returncode == 0, ran.stderr
    assert ran.stdout.count("linear ") == 5  # the five gaits
    again = _cli("speeds", "--from-store", str(store))
    assert again.returncode == 0, again.stderr
    assert again.stdout == ran.stdout


@pytest.mark.parametrize("kwargs, needle", [
    ({"settle_s": -1.0}, "settle -1.0 s: must be >= 0"),
    ({"physics_hz": 50.0}, "physics rate 50.0 Hz: allowed range is [100, 20000]"),
    ({"duration_s": None}, "duration None: allowed only for a transition"),
    ({"source": "trot", "target": "trot", "command_time_s": 1.0}, "transition trot -> trot"),
    ({"after_s": 5.0, "late_after_s": 4.0}, "late check 4.0 s"),
])
def test_a_run_spec_names_its_bad_value(kwargs, needle):
    """robots.experiments.runs.RunSpec: the one validation of a run, for the library and the command line."""
    from robots.experiments.runs import RunSpec

    with pytest.raises(ValueError, match=re.escape(needle)):
        RunSpec(**kwargs)
