"""The physics-engine seam (robots.engine): the factory, the protocol, the PyBullet world through it."""

import re

import numpy as np
import pytest

from conftest import require

require("robots.engine.pybullet")

from robots.engine import ENGINES, PhysicsWorld, WorldConfig, open_world  # noqa: E402
from robots.model.constants import DEFAULT_GAINS  # noqa: E402
from robots.model.frames import rotation_matrix_xyzw  # noqa: E402
from robots.sim import Go1Simulation, SimConfig  # noqa: E402


def test_a_bad_engine_is_one_line_naming_the_allowed_ones():
    needle = "engine 'mujocco': allowed are " + ", ".join(ENGINES)
    with pytest.raises(ValueError, match=f"^{re.escape(needle)}$"):
        open_world("mujocco", WorldConfig(0.001, DEFAULT_GAINS))
    with pytest.raises(ValueError, match=f"^{re.escape(needle)}$"):
        SimConfig(engine="mujocco")


def test_the_pybullet_world_is_a_physics_world_and_closes_once():
    world = open_world("pybullet", WorldConfig(0.001, DEFAULT_GAINS, terrain="steps", seed=1))
    try:
        assert isinstance(world, PhysicsWorld) and not world.closed
        assert (world.terrain, world.terrain_seed) == ("steps", 1)
        assert world.draw_mesh("triangle", np.array([[0, 0, 0.001], [1, 0, 0.001], [0, 1, 0.001]]),
                               np.array([0, 1, 2]), (0, 0, 0, 1))
        assert not world.draw_mesh("triangle", np.zeros((3, 3)), np.array([0, 1, 2]), (0, 0, 0, 1))  # once a name
        frame = world.render_rgb(np.array([0.0, 0, 1]), np.array([1.0, 0, 0]), np.array([0.0, 0, 1]), 60.0,
                                 (0.05, 5.0), (16, 12))
        assert frame.shape == (12, 16, 3) and frame.dtype == np.uint8
    finally:
        world.close()
    world.close()  # idempotent
    assert world.closed


def test_snapshots_of_another_world_are_refused():
    with Go1Simulation("stand") as a, Go1Simulation("stand") as b:
        snap = a.snapshot()
        with pytest.raises(ValueError, match="another simulation"):
            b.restore(snap)
        b.drop(snap)  # nothing: not b's
        a.advance(0.1)
        a.restore(snap)
        assert a.t_s == 0.0
        a.drop(snap)


def test_the_rotation_matrix_is_pybullets_bit_for_bit():
    from robots.engine.pybullet import p

    rng = np.random.default_rng(5)
    for q in rng.normal(size=(2000, 4)):
        expected = np.array(p.getMatrixFromQuaternion(q.tolist())).reshape(3, 3)
        assert rotation_matrix_xyzw(q).tobytes() == expected.tobytes()
