"""The mapping-function library, the top-layer mapping and a transition run (real PyBullet)."""

import numpy as np
import pytest

from conftest import require

require("robots.engine.pybullet")

from cpg.paper.constants import GAIT_NAMES  # noqa: E402
from robots.model import kinematics  # noqa: E402
from robots.model.constants import DRIVEN_JOINTS, DRIVEN_LOWER_RAD, DRIVEN_UPPER_RAD, JOINT_LIMITS  # noqa: E402
from robots.mapping.library import gait_library, monotonized_phase  # noqa: E402
from robots.mapping.top_layer import TopLayerMapping  # noqa: E402
from robots.mapping.trajectories import TRAJECTORY_SHAPES, FootTrajectory  # noqa: E402
from robots.mapping.mappings import LinearMapping  # noqa: E402
from robots.sim.simulation import Go1Simulation  # noqa: E402

LOWER, UPPER = DRIVEN_LOWER_RAD, DRIVEN_UPPER_RAD


def test_linear_mapping_is_eq_mapping():
    x = np.array([0.38] * 4 + [0.35] * 4)
    assert np.allclose(LinearMapping().targets(x, "walk", 0.0), [0.76] * 4 + [-2.08] * 4)
    x2 = x + 0.1
    assert np.allclose(LinearMapping().targets(x2, "walk", 0.0), [0.76 + 0.22] * 4 + [-2.08 + 0.09] * 4)


def test_monotonized_phase_is_continuous_at_peak_and_trough():
    assert monotonized_phase(1.0, True, 0.0, 1.0) == pytest.approx(0.5)
    assert monotonized_phase(1.0, False, 0.0, 1.0) == pytest.approx(0.5)
    a, b = monotonized_phase(0.0, True, 0.0, 1.0), monotonized_phase(1e-9, False, 0.0, 1.0)
    assert min(abs(a - b), 1 - abs(a - b)) < 1e-6


@pytest.mark.parametrize("gait", GAIT_NAMES)
def test_fitted_maps_within_limits_and_reproduce_designed_foot_path(gait):
    lib = gait_library(gait)
    dense = np.linspace(0.0, 1.0, 2001)
    for i in range(8):
        values = lib.splines[i](dense)
        assert np.all(values >= LOWER[i] - 1e-9) and np.all(values <= UPPER[i] + 1e-9), DRIVEN_JOINTS[i]
    # The signals the maps were fitted on, at every 1e-4 s sample of the middle period.
    t, x = lib.t_s, lib.x
    n = int(round(lib.period_s / (t[1] - t[0])))
    rising = np.vstack([np.ones((1, 8), bool), np.diff(x, axis=0) > 0])
    phase = monotonized_phase(x, rising, lib.x_min, lib.x_max)
    ang = np.array([lib.splines[i](phase[:, i]) for i in range(8)]).T
    feet = kinematics.forward(ang[:, :4], ang[:, 4:])
    cycle = ((t[:, None] - lib.trough_t_s[None, :4]) / lib.period_s) % 1.0
    design = lib.trajectory.foot_xz(cycle)
    # Each leg's fitted stretch: one period from its hip trough. For the walk its first and
    # last 5 % are left out: the walk's period varies by about 1 % from cycle to cycle, so
    # there a neuron's phase has already passed a full turn and the map closes its period
    # across that gap (docs/robots-reproduction.md gives the error there).
    t0 = np.searchsorted(t, lib.trough_t_s[:4])
    edge = int(0.05 * n) if gait == "walk" else 0
    for leg in range(4):
        span = slice(t0[leg] + edge, t0[leg] + n - edge)
        err_m = np.linalg.norm(feet[span, leg] - design[span, leg], axis=-1)
        assert err_m.max() < 0.005, (gait, leg, err_m.max())


@pytest.mark.parametrize("shape", TRAJECTORY_SHAPES)
def test_trajectory_shapes_are_closed_reachable_paths(shape):
    path = FootTrajectory(shape=shape)
    u = np.linspace(0, 1, 401)
    xz = path.foot_xz(u)
    assert np.allclose(xz[0], xz[-1], atol=1e-9)
    assert np.all(xz[:, 1] >= -path.hip_height_m - 1e-12)
    assert np.ptp(xz[:, 0]) == pytest.approx(path.stride_m, rel=1e-3)
    q1, q2 = kinematics.inverse(xz)
    assert np.allclose(kinematics.forward(q1, q2), xz, atol=1e-9)
    assert np.all(np.abs(np.diff(xz, axis=0)) < 0.01)  # no jumps along the path


def test_top_layer_reads_only_hip_neurons():
    m = TopLayerMapping("ellipse")
    x = np.array([0.3, 0.2, 0.4, 0.25, 0.1, 0.2, 0.3, 0.4])
    a = m.targets(x, "walk", 0.0)
    m.reset()
    x2 = x.copy()
    x2[4:] = [0.5, 0.1, 0.12, 0.33]
    b = m.targets(x2, "walk", 0.0)
    assert np.array_equal(a, b)
    assert np.all(a >= LOWER) and np.all(a <= UPPER)


@pytest.mark.parametrize("mapping", ["fitted", "top_layer"])
def test_trot_moves_forward_with_each_mapping(mapping):
    with Go1Simulation("trot", mapping) as sim:
        sim.advance(4.0)
        assert not sim.fallen()
        assert sim.metrics.summary(2.0).mean_speed_m_per_s > 0.3


def test_transition_follows_running_gait_without_target_jumps():
    with Go1Simulation("trot", "fitted") as sim:
        sim.advance(2.0)
        sim.network.command("pace")  # Wait & Switch: executes when F(x1) enters its window
        previous = np.array(list(sim.joint_targets_rad.values()))
        worst = 0.0
        for _ in range(300):
            sim.advance(0.005)
            now = np.array(list(sim.joint_targets_rad.values()))
            worst = max(worst, float(np.max(np.abs(now - previous) / 0.005)))
            previous = now
        assert sim.network.gait == "pace"
        vmax = max(JOINT_LIMITS[j].velocity_rad_per_s for j in DRIVEN_JOINTS)
        assert worst <= vmax + 1e-6
        assert not sim.fallen()


class _MapsOfParametersInEffect:
    """The fitted mapping as it was before issue 3's fix: the network's gait's maps at once."""

    name = "fitted_at_parameter_change"

    def __init__(self):
        from robots.mapping.library import PhaseTracker

        self.tracker = PhaseTracker()

    def reset(self):
        self.tracker.reset()

    def targets(self, x, gait, t_s):
        return self.targets_batch(np.asarray(x, float)[None], gait, np.array([t_s]))[0]

    def targets_batch(self, xs, gait, t_s):
        lib = gait_library(gait)
        phase = monotonized_phase(xs, self.tracker.update_batch(xs), lib.x_min, lib.x_max)
        return np.clip(lib.joint_angles(phase), LOWER, UPPER)


def _pronk_to_pace(mapper=None, pulse_curve="paper_text", end_s=7.0):
    from robots.experiments.runs import drive

    with Go1Simulation("pronk", "fitted") as sim:
        sim.network.pulse_curve = pulse_curve
        if mapper is not None:
            sim.set_mapping(mapper)
        drive(sim, end_s, target="pace", command_time_s=4.0, stop_on_fall=True)
        return sim.fallen(), sim.network.gait, getattr(sim._mapper, "active", None)


@pytest.mark.parametrize("pulse_curve, end_s", [("paper_text", 7.0), ("authors", 9.0)])
def test_pronk_to_pace_with_fitted_mapping_does_not_fall(pulse_curve, end_s):
    # Table 6: switching the maps when the pace parameters take effect (neurons still
    # pronking) threw the robot over in 98 of 100 trials; the maps now follow the rhythm read.
    # With the authors' pulse edges the hip neurons read pace between 7 and 8 s (measured),
    # with the text's before 7 s.
    fallen, network_gait, mapped = _pronk_to_pace(pulse_curve=pulse_curve, end_s=end_s)
    assert network_gait == "pace" and mapped == "pace"
    assert not fallen
    # The same run with the mapping as it was before the fix (rebuilt above: the maps of the
    # gait whose parameters are in effect, at once) throws the robot over: what the fix changed.
    old_fallen, old_network_gait, old_mapped = _pronk_to_pace(_MapsOfParametersInEffect(), pulse_curve, end_s)
    assert old_network_gait == "pace" and old_mapped is None  # the same network; maps with no state of their own
    assert old_fallen, "the mapping of before the fix did not fall: this run does not show what the fix changed"
