"""Steering, heading hold and the backward network (issue 13), on real PyBullet (p.DIRECT)."""

import math

import numpy as np
import pytest

from conftest import require

require("robots.engine.pybullet")

from cpg.paper.constants import BACKWARD_COUPLINGS, NETWORK_SETTINGS, Couplings, check_network_setting  # noqa: E402
from robots.experiments.guided import Guidance, make_simulation, run_guided  # noqa: E402
from robots.sim.steering import (  # noqa: E402
    INNER_RATIO_SPAN,
    OUTER_RATIO_SPAN,
    RATIO_RANGE,
    HeadingHold,
    Steering,
    check_turn,
    side_ratios,
)


def test_turn_sets_side_ratios_smoothed_over_the_window_and_clipped():
    assert side_ratios(0.0) == (1.0, 1.0)
    assert side_ratios(1.0) == pytest.approx((1 - INNER_RATIO_SPAN, 1 + OUTER_RATIO_SPAN))  # left shorter
    assert side_ratios(-0.5) == pytest.approx((1 + 0.5 * OUTER_RATIO_SPAN, 1 - 0.5 * INNER_RATIO_SPAN))
    steering = Steering(physics_dt_s=0.001, window_s=0.5)
    steering.set_turn(1.0)
    ratios = steering.advance(1000)
    # A step of the input is a linear ramp over the window's 500 steps, then holds.
    assert ratios[249] == pytest.approx([1 - INNER_RATIO_SPAN / 2, 1 + OUTER_RATIO_SPAN / 2])
    assert ratios[499] == pytest.approx(side_ratios(1.0)) and np.allclose(ratios[500:], ratios[499])
    assert np.all(np.diff(ratios[:500, 0]) < 0) and np.all(np.diff(ratios[:500, 1]) > 0)
    # The window does not depend on how the steps are split.
    a, b = Steering(0.001), Steering(0.001)
    a.set_turn(-0.3)
    b.set_turn(-0.3)
    whole = a.advance(730)
    parts = np.vstack([b.advance(n) for n in (1, 49, 500, 180)])
    assert np.allclose(whole, parts, rtol=0, atol=1e-12)
    steering.set_ratios(-3.0, 9.0)
    assert steering.commanded_ratios == RATIO_RANGE
    # Scaling about the standing pose: ratio 1 leaves targets as they are, 0.5 halves the excursion.
    stand = np.arange(8.0)
    half = Steering(0.001, window_s=0.001)
    half.set_ratios(0.5, 1.0)
    scaled = half.scaled(stand + 2.0 * np.ones((1, 8)), stand)[0]
    assert np.allclose(scaled - stand, [1.0, 2.0, 2.0, 1.0] * 2)  # neurons 1/5 LH and 4/8 LF are left


@pytest.mark.parametrize("bad", [1.5, -2, float("nan"), "left"])
def test_bad_turn_is_one_line(bad):
    with pytest.raises(ValueError, match=r"^turn .*") as info:
        check_turn(bad)
    assert "\n" not in str(info.value)


def test_a_turn_keeps_its_direction_when_the_mapping_changes():
    from robots.sim.simulation import Go1Simulation

    sim = Go1Simulation(gait="trot", mapping="fitted")
    try:
        sim.set_steering(1.0)
        fitted = sim.steering.commanded_ratios
        assert fitted == pytest.approx(side_ratios(1.0))  # left side shorter
        sim.steering.advance(1000)
        sim.set_mapping("linear")
        assert sim.steering.commanded_ratios == pytest.approx(fitted[::-1]) and sim.steering.turn == 1.0
        assert sim.steering.ratios == pytest.approx((1.0, 1.0))  # the window starts over, no wrong-way moment
        sim.set_mapping("top_layer")
        assert sim.steering.commanded_ratios == pytest.approx(fitted) and sim.steering.turn == 1.0
        with pytest.raises(ValueError, match="steering side 0: allowed are 1"):
            sim.steering.set_side(0)
    finally:
        sim.close()


def test_heading_hold_turns_toward_the_target_across_pi():
    hold = HeadingHold(target_yaw_rad=math.pi - 0.05, gain_per_rad=4.0)
    assert hold.turn_for(math.pi - 0.1) == pytest.approx(0.2)  # right of the target: turn left
    # Past +pi the yaw reads -pi + 0.05: unwrapped it is pi + 0.05, so turn right.
    assert hold.turn_for(-math.pi + 0.05) == pytest.approx(-0.4)
    assert hold.turn_for(-math.pi + 1.0) == -1.0  # saturated


@pytest.mark.parametrize("turn, mapping", [(1.0, "fitted"), (-1.0, "fitted"), (1.0, "linear")])
def test_turn_input_turns_the_trot_left_and_right(turn, mapping):
    # Issue 13: at least 45 degrees in 10 s without a fall; the fitted trot does it in 6 s. A left
    # turn is a left turn with the linear mapping too (robots.model.constants.STEERING_SIDE).
    result, figures, _ = run_guided("trot", mapping, 6.0, Guidance(turn=turn))
    assert not result.summary["fallen"]
    assert math.copysign(1.0, figures.heading_change_rad) == turn
    assert abs(math.degrees(figures.heading_change_rad)) >= 45.0


def test_heading_hold_keeps_the_walk_straight():
    # Open loop the fitted walk drifts 0.2-0.4 rad in 10 s (docs/robots-reproduction.md); with the
    # heading feedback its heading stays within 0.05 rad of the start (measured 0.0xx rad).
    result, figures, _ = run_guided("walk", "fitted", 10.0, Guidance(hold_heading=True))
    assert not result.summary["fallen"] and result.summary["mean_speed_m_per_s"] > 0.1
    assert abs(figures.heading_change_rad) < 0.05


def test_backward_setting_is_gamma_and_delta_exchanged():
    forward = Couplings()
    assert NETWORK_SETTINGS["forward"] == forward
    assert (BACKWARD_COUPLINGS.gamma, BACKWARD_COUPLINGS.delta) == (forward.delta, forward.gamma) == (-0.1, -0.6)
    assert (BACKWARD_COUPLINGS.alpha, BACKWARD_COUPLINGS.beta) == (forward.alpha, forward.beta)
    with pytest.raises(ValueError, match="network setting 'sideways': allowed are forward, backward"):
        check_network_setting("sideways")


@pytest.mark.parametrize("gait, mapping", [("walk", "linear"), ("bound", "fitted"), ("pronk", "fitted")])
def test_backward_network_walks_backward(gait, mapping):
    sim = make_simulation(gait, mapping, Guidance(network="backward"))
    assert sim.network.couplings == BACKWARD_COUPLINGS
    sim.advance(6.0)
    summary = sim.metrics.summary(settle_s=2.0)
    x = sim.metrics.array("base_x_m")
    sim.close()
    assert not summary.fallen
    assert summary.mean_speed_m_per_s < -0.1 and x[-1] - x[0] < -0.3
