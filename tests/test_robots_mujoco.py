"""The Go1 in MuJoCo (robots.engine.mujoco), real MuJoCo: the model beside PyBullet's, snapshots
bit for bit, the five gaits and a transition walking, the engine flag's one-line error."""

import subprocess
import sys

import numpy as np
import pytest

from conftest import require

require("robots.engine.mujoco")  # before mujoco itself: it picks the offscreen GL backend

from robots.engine import PhysicsWorld, WorldConfig, engine_installed, open_world  # noqa: E402
from robots.experiments.runs import RunSpec, run  # noqa: E402
from robots.model.constants import DEFAULT_GAINS, JOINT_LIMITS, JOINTS  # noqa: E402
from robots.sim import Go1Simulation, SimConfig  # noqa: E402

from cpg.paper import GAIT_NAMES  # noqa: E402

LINKS = ("base", *(f"{leg}_{kind}" for leg in ("FR", "FL", "RR", "RL") for kind in ("hip", "thigh", "calf")))


def _mujoco_model():
    world = open_world("mujoco", WorldConfig(0.001, DEFAULT_GAINS))
    import mujoco

    m = world.model
    out = {}
    for name in LINKS:
        b = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, name)
        rot = np.empty(9)
        mujoco.mju_quat2Mat(rot, m.body_iquat[b])
        rot = rot.reshape(3, 3)
        out[name] = (float(m.body_mass[b]), rot @ np.diag(m.body_inertia[b]) @ rot.T, np.array(m.body_ipos[b]))
    limits = {}
    for name in JOINTS:
        j = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, name)
        limits[name] = tuple(float(v) for v in m.jnt_range[j])
    world.close()
    return out, limits


def _pybullet_model():
    world = open_world("pybullet", WorldConfig(0.001, DEFAULT_GAINS))
    from robots.engine.pybullet import p

    c, r = world.client_id, world.robot
    out, limits = {}, {}
    for link in range(-1, p.getNumJoints(r, physicsClientId=c)):
        name = "base" if link < 0 else p.getJointInfo(r, link, physicsClientId=c)[12].decode()
        mass, _, diag, pos, orn = p.getDynamicsInfo(r, link, physicsClientId=c)[:5]
        rot = np.array(p.getMatrixFromQuaternion(orn)).reshape(3, 3)
        out[name] = (float(mass), rot @ np.diag(diag) @ rot.T, np.array(pos))
    for name, j in world.joint_index.items():
        limits[name] = tuple(float(v) for v in p.getJointInfo(r, j, physicsClientId=c)[8:10])
    world.close()
    return out, limits


needs_pybullet = pytest.mark.skipif(not engine_installed("pybullet"), reason="pybullet not installed")


@needs_pybullet
def test_the_two_engines_have_the_same_links_masses_and_joint_limits():
    (mj, mj_limits), (pb, pb_limits) = _mujoco_model(), _pybullet_model()
    assert set(mj) == set(pb) == set(LINKS)
    for name in LINKS:
        assert mj[name][0] == pytest.approx(pb[name][0], abs=1e-6), name
    for name in JOINTS:
        lim = JOINT_LIMITS[name]
        assert mj_limits[name] == pytest.approx(pb_limits[name], abs=1e-6) == (lim.lower_rad, lim.upper_rad)


@needs_pybullet
@pytest.mark.xfail(strict=True, reason=(
    "measured: PyBullet's URDF_MERGE_FIXED_LINKS does not keep the URDF's centres of mass and inertias of "
    "merged links (its calf COM is at z -0.065 m, the URDF's calf + foot at -0.146 m; its base COM at the "
    "trunk frame's origin, the URDF's 0.021 m ahead); MuJoCo's fusestatic keeps them"))
def test_the_two_engines_have_the_same_inertias():
    (mj, _), (pb, _) = _mujoco_model(), _pybullet_model()
    for name in LINKS:
        np.testing.assert_allclose(mj[name][2], pb[name][2], atol=1e-6, err_msg=name)
        np.testing.assert_allclose(mj[name][1], pb[name][1], atol=1e-6, err_msg=name)


def test_the_mujoco_world_is_a_physics_world_and_renders_or_says_why():
    world = open_world("mujoco", WorldConfig(0.001, DEFAULT_GAINS, terrain="steps", seed=1))
    try:
        assert isinstance(world, PhysicsWorld) and not world.closed
        assert world.draw_mesh("triangle", np.array([[0, 0, 0.001], [1, 0, 0.001], [0, 1, 0.001]]),
                               np.array([0, 1, 2]), (0, 0, 0, 1))
        assert not world.draw_mesh("triangle", np.zeros((3, 3)), np.array([0, 1, 2]), (0, 0, 0, 1))
        try:
            frame = world.render_rgb(np.array([0.0, 0, 1]), np.array([1.0, 0, 0]), np.array([0.0, 0, 1]), 60.0,
                                     (0.05, 5.0), (16, 12))
        except RuntimeError as exc:  # no offscreen GL here: one line naming what is needed
            assert "offscreen OpenGL" in str(exc) and "\n" not in str(exc)
        else:
            assert frame.shape == (12, 16, 3) and frame.dtype == np.uint8
    finally:
        world.close()
    world.close()
    assert world.closed


def _state(sim):
    s = sim.state()
    return (np.array(sim.world.data.qpos).tobytes(), np.array(sim.world.data.qvel).tobytes(),
            s.foot_positions_m.tobytes(), s.foot_contacts.tobytes(), s.neuron_x.tobytes())


def test_restore_then_run_is_run_through_bit_for_bit_in_mujoco():
    with Go1Simulation("trot", "fitted", SimConfig(engine="mujoco")) as sim:
        sim.advance(1.0)
        snap = sim.snapshot()
        sim.advance(0.7)
        through = _state(sim)
        sim.restore(snap)
        sim.advance(0.7)
        assert _state(sim) == through
        sim.drop(snap)


def test_an_unknown_engine_is_one_line_and_exit_2():
    done = subprocess.run([sys.executable, "-m", "robots", "run", "--engine", "nonsense"],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 2
    assert done.stderr.strip().splitlines() == ["error: engine 'nonsense': allowed are pybullet, mujoco"]


@pytest.mark.parametrize("gait", GAIT_NAMES)
def test_the_five_gaits_walk_forward_in_mujoco_for_20_s(gait):
    result, _ = run(RunSpec(gait=gait, mapping="fitted", duration_s=20.0, engine="mujoco"))
    s = result.summary
    assert result.error is None and not s["fallen"] and result.duration_s == pytest.approx(20.0)
    assert s["mean_speed_m_per_s"] > 0.2 and s["distance_m"] > 3.0
    assert result.final_gait == gait


def test_bound_to_trot_at_10_s_reaches_trot_in_mujoco():
    result, _ = run(RunSpec(gait="bound", mapping="fitted", duration_s=None, source="bound", target="trot",
                            command_time_s=10.0, engine="mujoco"))
    assert result.error is None and not result.summary["fallen"]
    assert result.success and result.late_gait == "trot"
