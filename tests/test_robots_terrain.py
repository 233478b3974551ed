"""Terrains and the slope reflex (issue 13), on real PyBullet (p.DIRECT)."""

import numpy as np
import pytest

from conftest import require

require("robots.engine.pybullet")

from robots.experiments.guided import Guidance, GuidedLoop, run_guided  # noqa: E402
from robots.features.reflex import (  # noqa: E402
    AUTHORS_REFLEX,
    MEASURED_REFLEX,
    REFLEX_SAMPLE_HZ,
    ReflexSettings,
    SlopeReflex,
)
from robots.sim.simulation import Go1Simulation  # noqa: E402
from robots.model.terrain import (  # noqa: E402
    SLOPE,
    TERRAIN_NAMES,
    check_terrain,
    height_grid,
    terrain_geometry,
    terrain_height_m,
)
from robots.engine.pybullet import build_terrain, p  # noqa: E402  (the test inspects PyBullet's surface)


@pytest.mark.parametrize("name, tolerance_m", [("slope", 2e-4), ("steps", 1e-4), ("rough", 0.01)])
def test_terrain_surface_is_where_it_was_built(name, tolerance_m):
    client = p.connect(p.DIRECT)
    try:
        bodies = build_terrain(client, terrain_geometry(name, seed=3))
        assert bodies
        rng = np.random.default_rng(0)
        heights, errors = [], []
        for x, y in rng.uniform([-0.5, -1.9], [9.5, 1.9], (300, 2)):
            hit = p.rayTest([x, y, 2.0], [x, y, -1.0], physicsClientId=client)[0]
            z = hit[3][2] if hit[0] >= 0 else 0.0  # no hit: the ground plane at 0
            heights.append(z)
            errors.append(abs(z - terrain_height_m(name, x, y, seed=3)))
        # Rough: PyBullet's two triangles per cell against our bilinear reading.
        assert max(errors) < tolerance_m
        assert max(heights) > 0.01
    finally:
        p.disconnect(client)
    assert terrain_height_m(name, 0.5, 0.0, seed=3) == 0.0  # the robot starts on flat ground
    # The height map to draw agrees with the heights at its own grid points.
    x, y, z = height_grid(name, seed=3)
    for i, j in ((3, 2), (x.size // 2, y.size // 3), (x.size - 4, y.size - 2)):
        assert z[i, j] == pytest.approx(terrain_height_m(name, x[i], y[j], seed=3), abs=1e-9)
    # Seeded: another seed, another field (the slope has no randomness).
    if name != "slope":
        assert terrain_height_m(name, 3.05, 0.35, seed=3) != terrain_height_m(name, 3.05, 0.35, seed=4)


def test_slope_profile_and_names():
    parts = SLOPE.parts_m
    assert parts["up"][1] == parts["plateau"][0] and parts["plateau"][1] == parts["down"][0]
    x_mid_up = 0.5 * sum(parts["up"])
    assert terrain_height_m("slope", x_mid_up, 0.0) == pytest.approx(0.5 * SLOPE.rise_m)
    assert SLOPE.part_at(x_mid_up) == "up" and SLOPE.part_at(0.0) == "flat"
    assert check_terrain("rough") == "rough" and "flat" in TERRAIN_NAMES
    with pytest.raises(ValueError, match="terrain 'moon': allowed are flat, slope, steps, rough"):
        check_terrain("moon")


def test_flat_terrain_and_a_guided_loop_without_features_leave_the_run_as_it_was():
    runs = []
    for guided in (False, True):
        with Go1Simulation("trot", "fitted", terrain="flat") if guided else Go1Simulation("trot", "fitted") as sim:
            if guided:  # advanced in control periods, the controllers (none) updated between them
                GuidedLoop(sim, Guidance(hold_heading=False)).advance(1.5)
            else:
                sim.advance(1.5)
            runs.append(np.array(list(sim.world.joint_angles().values()) + list(sim.world.base_pose()[0])))
    assert np.array_equal(runs[0], runs[1])


def test_reflex_units_and_twenty_agreeing_detections():
    up, down, slope = SlopeReflex(AUTHORS_REFLEX).detect(np.array([10.0, 5.1, 3.0, -0.4, -0.6, -3.0]))
    assert up.tolist() == [True, True, False, False, False, False]
    assert down.tolist() == [False, False, False, False, True, True]
    assert slope.tolist() == [True, True, False, False, True, True]  # exclusive-or: walk
    with pytest.raises(ValueError, match="downhill 5.0 N m must lie below uphill 1.0 N m"):
        ReflexSettings(1.0, 5.0)
    # A real simulation, standing, whose torque log is filled with a flat, then a slope signal:
    # the reflex commands walk at the 20th agreeing sample after the window mean crosses.
    with Go1Simulation("trot", "fitted") as sim:
        reflex = SlopeReflex(ReflexSettings(6.0, 2.0, window_samples=10, agreeing_detections=20, start_s=0.0))
        reflex.attach(sim)
        every = int(sim.physics_hz / REFLEX_SAMPLE_HZ)
        flat = [[1.0] * 4 + [0.0] * 4] * (40 * every)  # sum of the thighs: 4 N m
        sim.torque_log = list(flat)
        assert reflex.detected_gait == "trot" and reflex.update(sim) is None and reflex.detected_gait == "trot"
        # 8 N m: the window mean crosses 6 at the 6th sample, the 20th agreeing detection is the 25th.
        sim.torque_log = [[2.0] * 4 + [0.0] * 4] * (24 * every)
        assert reflex.update(sim) is None
        sim.torque_log = [[2.0] * 4 + [0.0] * 4] * every
        assert reflex.update(sim) == "walk"
        assert sim.network.plan.source == "trot" and sim.network.plan.target == "walk"
        assert [(s.source, s.target) for s in reflex.switches] == [("trot", "walk")]
        history = reflex.signal_history()
        assert history["torque_sum_nm"][-1] == 8.0 and history["slope_detected"][-1] == 1.0


def test_slope_reflex_walks_up_and_trots_on_the_plateau():
    # Trot onto the 5 degree slope with heading hold: the measured thresholds switch to walk on
    # the way up and back to trot on the plateau, through LiveNetwork.command, without a fall.
    result, figures, samples = run_guided(
        "trot", "fitted", 16.0, Guidance(terrain="slope", reflex="measured", hold_heading=True), keep_samples=True)
    assert not result.summary["fallen"]
    t, x = np.array(samples["t_s"]), np.array(samples["base_x_m"])
    parts = [(s["source"], s["target"], SLOPE.part_at(float(np.interp(s["t_s"], t, x))))
             for s in figures.reflex_switches]
    assert parts[:2] == [("trot", "walk", "up"), ("walk", "trot", "plateau")], parts
    assert figures.reflex_switches[0]["t_s"] < figures.reflex_switches[1]["t_s"]
    assert [e["kind"] for e in result.events].count("command") >= 2  # the network's own transition log
    assert MEASURED_REFLEX.uphill_nm > AUTHORS_REFLEX.uphill_nm and MEASURED_REFLEX.downhill_nm > AUTHORS_REFLEX.downhill_nm
