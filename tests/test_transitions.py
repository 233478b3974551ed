"""The four transition strategies (section "Gait transition strategy", Appendix C): real runs, no mocks.

Outcomes are read 4 s after the target parameters take effect (classifier over the last
2 s): measured here, 3 s or less changes some labels to "unstable" or "no rhythm".
"""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from cpg.paper.constants import GAITS, initial_state
from cpg.paper.strategies import PAPER_TRANSITIONS, STRATEGY_NAMES, TRANSITION_PAIRS, PowerPairPulse
from cpg.model.integrate import integrate, integrate_reference
from cpg.model.network import effective_drive, gait_params, vector_field
from cpg.transitions.runner import TransitionRun, run_transitions
from cpg.transitions.plans import (
    DEFAULT_PULSE_SHAPE,
    command_grid,
    f_of_state,
    f_of_x1,
    in_phase_neurons,
    plan_for,
    transition_phases,
)
from cpg.transitions.outcomes import NEVER_REACHED
from cpg.transitions.trace import run_transition

SETTLE_S = 8.0


def one_cycle(source: str, n: int) -> np.ndarray:
    """n command times over one paper period of the source, after SETTLE_S."""
    return SETTLE_S + GAITS[source].paper_period_s * np.arange(n) / n


def assert_one_line(excinfo, *words):
    text = str(excinfo.value)
    assert "\n" not in text
    for word in words:
        assert word in text, (word, text)


# -- F(x1) ---------------------------------------------------------------------------


def test_f_of_x1_hand_cases():
    assert f_of_x1(0.3, 5.0) == 0.3
    assert f_of_x1(0.3, 0.0) == 0.3  # dx/dt >= 0 counts as rising
    assert f_of_x1(0.3, -1e-9) == pytest.approx(1.7)
    assert f_of_x1(1.0, -2.0) == 1.0
    got = f_of_x1(np.array([0.0, 0.2, 0.9, 0.9]), np.array([1.0, -1.0, 1.0, -3.0]))
    np.testing.assert_allclose(got, [0.0, 1.8, 0.9, 1.1])


@settings(max_examples=50, deadline=None)
@given(st.floats(0.0, 1.0), st.floats(-100.0, 100.0))
def test_f_of_x1_range_and_branch(x1, slope):
    f = f_of_x1(x1, slope)
    assert 0.0 <= f <= 2.0
    assert (f == x1) if slope >= 0 else (f == pytest.approx(2.0 - x1))


def test_f_of_state_uses_the_exact_vector_field():
    one = gait_params("trot")
    state, _ = integrate(initial_state(), one, 0.0, 1e-4, 10000)
    states, times = [], []
    for k in range(40):  # one trot cycle in steps of 5.6 ms
        state, _ = integrate(state, one, 1.0 + k * 0.0056, 1e-4, 56)
        states.append(state[0])
        times.append(1.0 + (k + 1) * 0.0056)
    states, times = np.array(states), np.array(times)
    rows = one.take(np.zeros(40, dtype=int)).with_(clock_origin_s=-times)
    got = f_of_state(states, rows, 0.0)
    for k in range(40):
        dx1 = vector_field(states[k][None], one, times[k])[0, 0, 0]
        x1 = states[k, 0, 0]
        assert got[k] == pytest.approx(x1 if dx1 >= 0 else 2.0 - x1, abs=1e-12)
    assert got.min() < 0.5 and got.max() > 1.5  # both branches exercised
    assert np.all((got >= 0) & (got <= 2))


# -- plans ---------------------------------------------------------------------------


def test_paper_plans_by_default_for_all_20_pairs():
    for pair in TRANSITION_PAIRS:
        assert plan_for(*pair) == PAPER_TRANSITIONS[pair]


def test_other_strategies_by_name():
    p = plan_for("walk", "trot", "switch")
    assert (p.strategy, p.pulse, p.window) == ("switch", None, None)
    # no paper pulse for walk->trot: the default shape on the neurons in phase in trot
    p = plan_for("walk", "trot", "power_pair")
    assert (p.pulse.gain_ratio, p.pulse.duration_s, p.pulse.rise_fraction, p.pulse.fall_fraction) == DEFAULT_PULSE_SHAPE
    assert p.pulse.neurons == (1, 3)
    assert in_phase_neurons("pace") == (1, 4)
    assert in_phase_neurons("bound") == (1, 2)
    assert in_phase_neurons("pronk") == (1, 2, 3, 4)
    assert in_phase_neurons("walk") == (1, 3)
    # the pair's paper pulse and window carry over to a related strategy
    p = plan_for("bound", "walk", "power_pair")
    assert p.pulse == PAPER_TRANSITIONS[("bound", "walk")].pulse and p.window is None
    p = plan_for("bound", "walk", "wait_switch")
    assert p.window == (0.56, 1.693) and p.pulse is None
    p = plan_for("walk", "bound", "wait_power_pair", pulse=[2.2, 0.2, 0.1, 0.1], window=(0.2, 0.4))
    assert p.pulse.neurons == (1, 2) and p.window == (0.2, 0.4)


def test_bad_plans_give_one_line_errors():
    with pytest.raises(ValueError) as e:
        plan_for("walk", "gallop")
    assert_one_line(e, "gallop", "walk, trot, pace, bound, pronk")
    with pytest.raises(ValueError) as e:
        plan_for("trot", "walk", "teleport")
    assert_one_line(e, "teleport", ", ".join(STRATEGY_NAMES))
    with pytest.raises(ValueError) as e:
        plan_for("walk", "bound", "wait_switch")  # no paper window for walk->bound
    assert_one_line(e, "window", "0 <= lo <= hi <= 2")
    with pytest.raises(ValueError) as e:
        plan_for("walk", "trot", window=(1.5, 2.5))
    assert_one_line(e, "2.5", "<= 2")
    with pytest.raises(ValueError) as e:
        plan_for("walk", "trot", window=(float("nan"), 1.0))
    assert_one_line(e, "nan")
    with pytest.raises(ValueError) as e:
        plan_for("walk", "trot", "power_pair", pulse=[0.5, 0.1, 0.1, 0.1])
    assert_one_line(e, "gain_ratio", "0.5")
    with pytest.raises(ValueError) as e:
        plan_for("walk", "walk")
    assert_one_line(e, "walk -> walk")
    with pytest.raises(ValueError) as e:
        run_transitions("walk", "trot", [8.0], run=TransitionRun(dt_s=0.01))
    assert_one_line(e, "0.01", "0.001")
    with pytest.raises(ValueError) as e:
        run_transitions("walk", "trot", [float("nan")])
    assert_one_line(e, "command time", "nan")


# -- schedules -----------------------------------------------------------------------


def test_switch_schedule_all_target_values_and_clock():
    plan = plan_for("walk", "bound")
    t_exec = np.array([3.0, 8.25])
    (phase,) = transition_phases(plan, t_exec)
    assert (phase.kind, phase.start_s, phase.end_s) == ("target", 0.0, None)
    target = phase.params
    ref = gait_params("bound", 2)
    for name in ("rate_per_s", "drive", "sine_gain", "sine_rad_per_s"):
        np.testing.assert_array_equal(getattr(target, name), getattr(ref, name))
    assert target.pulse_duration_s.max() == 0.0
    np.testing.assert_array_equal(target.clock_origin_s, [0.0, 0.0])  # restarts at execution
    (literal,) = transition_phases(plan, t_exec, clock_restart=False)
    np.testing.assert_array_equal(literal.params.clock_origin_s, -t_exec)  # local tau + t_exec = absolute t


def test_power_pair_curve_of_fig_driving_signals():
    """bound->walk with [R_P, T_P, eta_R, eta_F] = [2.2, 0.2, 0.1, 0.1] on neurons 1 and 3,
    with the edges of Appendix C's text (the authors' edges: tests/test_pulse.py)."""
    plan = plan_for("bound", "walk", "power_pair", pulse_curve="paper_text")
    assert plan.pulse == PowerPairPulse(2.2, 0.2, 0.1, 0.1, (1, 3), curve="paper_text")
    assert plan_for("bound", "walk", "power_pair").pulse == PowerPairPulse(2.2, 0.2, 0.1, 0.1, (1, 3))
    t_exec = 8.5
    pulse, target = transition_phases(plan, t_exec)
    assert (pulse.start_s, pulse.end_s, target.start_s) == (0.0, pytest.approx(0.2), pytest.approx(0.2))
    f_src, f_tgt = GAITS["bound"].hip.drive, GAITS["walk"].hip.drive  # 50, 40
    peak = 2.2 * f_src

    def f_at(tau):
        return effective_drive(pulse.params, tau)[0]

    stim, other = [0, 2], [1, 3]
    np.testing.assert_allclose(f_at(0.0)[stim], f_src)  # starts at the source f^h
    # rising edge: log10 over eta_R T_P = 0.02 s; at half of it, log10(1 + 9/2)
    np.testing.assert_allclose(f_at(0.01)[stim], f_src + (peak - f_src) * math.log10(5.5))
    np.testing.assert_allclose(f_at(0.005)[stim], f_src + (peak - f_src) * math.log10(3.25))
    np.testing.assert_allclose(f_at(0.02)[stim], peak)  # reaches 2.2 x
    np.testing.assert_allclose(f_at(0.1)[stim], peak)  # holds
    np.testing.assert_allclose(f_at(0.18)[stim], peak)  # falling edge starts at T_P - eta_F T_P
    # falling edge: log_0.1 over the last 0.02 s, to the TARGET f^h
    np.testing.assert_allclose(f_at(0.19)[stim], f_tgt + (peak - f_tgt) * -math.log10(0.55))
    np.testing.assert_allclose(f_at(0.2 - 1e-9)[stim], f_tgt, atol=1e-6)
    # during the pulse every other parameter keeps the source gait's value
    np.testing.assert_allclose(f_at(0.1)[other], f_src)
    np.testing.assert_allclose(f_at(0.1)[4:], GAITS["bound"].knee.drive)
    src = gait_params("bound")
    for name in ("rate_per_s", "sine_gain", "sine_rad_per_s"):
        np.testing.assert_array_equal(getattr(pulse.params, name), getattr(src, name))
    # the source sinusoid continues: local origin = -t_exec; the target's restarts at the pulse end
    np.testing.assert_allclose(pulse.params.clock_origin_s, [-t_exec])
    np.testing.assert_allclose(target.params.clock_origin_s, [0.2])
    np.testing.assert_allclose(transition_phases(plan, t_exec, clock_restart=False)[1].params.clock_origin_s, [-t_exec])
    # after the pulse: everything is the target's
    np.testing.assert_array_equal(target.params.drive, gait_params("walk").drive)
    assert target.params.pulse_duration_s[0] == 0.0


def test_compiled_kernel_applies_the_pulse_like_the_reference():
    plan = plan_for("bound", "walk", "power_pair")
    pulse, _ = transition_phases(plan, np.array([8.0, 8.1]))
    s0 = np.repeat(initial_state()[None], 2, axis=0)
    fast, _ = integrate(s0, pulse.params, 0.0, 1e-4, 400)
    slow, _ = integrate_reference(s0, pulse.params, 0.0, 1e-4, 400, 0)
    np.testing.assert_allclose(fast, slow, rtol=1e-9, atol=1e-12)
    # and the pulse did something: without it the state differs
    plain, _ = integrate(s0, pulse.params.with_(pulse_mask=np.zeros((2, 8))), 0.0, 1e-4, 400)
    assert np.abs(plain - fast).max() > 1e-3


# -- outcomes ------------------------------------------------------------------------
# Measured with the classifier of cpg.analysis.classify, 4 s after the switch, clock restart, source
# settled 8 s from Table "initial state" (Switch maps over one cycle, 200 command times):
#   walk->trot  trot for F in 1.510-1.712 (paper [1.52, 1.70]) and 0.122-0.288; pace for 0.364-1.463
#   walk->pace  pace for F in 0.296-1.443 (paper [0.30, 0.56]); trot for 1.463-1.689
#   trot->pace  pace for F in 0.513-1.477 and 1.806-1.842 (paper [1.81, 1.84]); trot for 1.499-1.761
#   pace->trot  trot for F in 1.493-1.617 (paper [1.498, 1.615]); pace for 0.131-1.441
# FAILURE_BANDS are inner parts of the failing intervals.

FAILURE_BANDS = {
    ("walk", "trot"): ((0.45, 1.40), "pace"),
    ("walk", "pace"): ((1.50, 1.65), "trot"),
    ("trot", "pace"): ((1.55, 1.72), "trot"),
    ("pace", "trot"): ((0.20, 1.40), "pace"),
}


@pytest.mark.parametrize("pair", list(FAILURE_BANDS))
def test_wait_and_switch_succeeds_and_switch_fails_outside_the_window(pair):
    source, target = pair
    plan = plan_for(*pair)
    assert plan.strategy == "wait_switch"
    waited = run_transitions(source, target, one_cycle(source, 4), plan=plan)
    assert waited.success.all(), waited.counts()
    lo, hi = plan.window
    assert np.all((waited.f_at_execution >= lo) & (waited.f_at_execution <= hi))
    assert np.all(waited.execution_time_s >= waited.command_time_s)
    assert np.all(waited.execution_time_s - waited.command_time_s <= GAITS[source].paper_period_s)
    # plain Switch over one cycle: inside the failure band it lands on the measured wrong gait
    switched = run_transitions(source, target, one_cycle(source, 12), plan=plan_for(source, target, "switch"))
    delay = switched.execution_time_s - switched.command_time_s
    assert np.all((delay > -1e-12) & (delay < 1e-4))  # the first step at or after the command
    (band_lo, band_hi), wrong = FAILURE_BANDS[pair]
    inside = (switched.f_at_command >= band_lo) & (switched.f_at_command <= band_hi)
    assert inside.any()
    assert all(switched.outcome[i] == wrong for i in np.flatnonzero(inside)), list(
        zip(switched.f_at_command.round(3), switched.outcome)
    )
    assert not switched.success.all()


def test_clock_restart_matters_for_pace_to_trot():
    """Read literally (absolute t), pace->trot by Wait & Switch stays in pace (measured 0/200)."""
    times = one_cycle("pace", 3)
    restarted = run_transitions("pace", "trot", times)
    literal = run_transitions("pace", "trot", times, run=TransitionRun(clock_restart=False))
    assert restarted.success.all(), restarted.counts()
    assert literal.outcome == ["pace"] * 3
    np.testing.assert_array_equal(restarted.execution_time_s, literal.execution_time_s)


def test_power_pair_pronk_to_walk_succeeds_at_any_moment():
    plan = plan_for("pronk", "walk")
    assert plan.strategy == "power_pair"
    batch = run_transitions("pronk", "walk", one_cycle("pronk", 4), plan=plan)
    assert batch.success.all(), batch.counts()
    delay = batch.execution_time_s - batch.command_time_s
    assert np.all((delay > -1e-12) & (delay < 1e-4))
    assert batch.pulse == plan.pulse


def test_window_never_reached_is_an_outcome():
    # walk's x1 never falls below its floor (about 0.12), so F(x1) never enters [0, 0].
    plan = plan_for("walk", "bound", "wait_switch", window=(0.0, 0.0))
    batch = run_transitions("walk", "bound", [SETTLE_S], plan=plan, run=TransitionRun(after_s=4.0))
    assert batch.outcome == [NEVER_REACHED]
    assert math.isnan(batch.execution_time_s[0]) and not batch.success[0]


def test_single_run_matches_the_batch_and_starts_at_the_initial_state():
    t_cmd = 8.13
    single = run_transition("walk", "trot", t_cmd, record_every=10)
    batch = run_transitions("walk", "trot", [t_cmd])
    assert single.execution_time_s == pytest.approx(batch.execution_time_s[0], abs=1e-12)
    assert single.f_at_execution == pytest.approx(batch.f_at_execution[0], abs=1e-9)
    assert single.outcome == batch.outcome[0] == "trot"
    assert single.t_s[0] == 0.0
    np.testing.assert_array_equal(single.x[0], initial_state()[0])
    assert single.t_s[-1] == pytest.approx(single.switch_time_s + 4.0, abs=1e-3)
    np.testing.assert_allclose(np.diff(single.t_s), 1e-3)
    assert command_grid(4, 8.0, 4 * 0.259).tolist() == pytest.approx([8.0 + k * 0.259 for k in range(4)])


def test_bound_to_walk_settles_late():
    """Wait & Power Pair bound->walk: often "unstable" 4 s after the pulse, walk by 6 s
    (measured: 32/100 walk early, 100/100 at 10 s; the paper's "unstable transition process")."""
    batch = run_transitions("bound", "walk", one_cycle("bound", 6), run=TransitionRun(late_after_s=6.0))
    assert "unstable" in batch.outcome
    assert batch.late_outcome == ["walk"] * 6 and batch.late_success.all()
    lo, hi = batch.plan.window
    assert np.all((batch.f_at_execution >= lo) & (batch.f_at_execution <= hi))


def test_a_run_from_a_live_snapshot_equals_the_run_from_the_start():
    """run_transitions(start=SourceStart(...)) from a LiveNetwork's state at 6 s gives, for the
    same absolute command times, what the run from Table "initial state" gives: the same
    execution times and outcomes, F values to rounding (the live run's RK steps carry their
    time from the start of each piece), Wait & Power Pair, bound -> trot."""
    from cpg.transitions.live import LiveNetwork
    from cpg.transitions.runner import SourceStart, TransitionRun, run_transitions

    net = LiveNetwork("bound")
    net.advance(6.0, record_every=1000)
    start = SourceStart(np.array(net.stepper.state[0]), net.stepper.params, net.stepper.step_index)
    times = 10.0 + 0.05 * np.arange(6)
    run = TransitionRun()
    a = run_transitions("bound", "trot", times, run=run)
    b = run_transitions("bound", "trot", times, run=run, start=start)
    assert np.array_equal(a.execution_time_s, b.execution_time_s)
    assert np.allclose(a.f_at_command, b.f_at_command, rtol=0, atol=1e-12)
    assert a.outcome == b.outcome
    with pytest.raises(ValueError, match="before the start"):
        run_transitions("bound", "trot", [5.0], run=run, start=start)


@settings(max_examples=40, deadline=None)
@given(step=st.integers(0, 2_000_000), grid_dt_s=st.sampled_from([2e-4, 5e-4, 1e-3]))
def test_a_start_moved_onto_a_coarser_grid_keeps_the_state_and_the_drive(step, grid_dt_s):
    """SourceStart.on_grid: the same state at the nearest grid step (at most half a grid step
    away), and the MLR clock origin moved with it, so the driving signal of eq. (driving
    signals) there is the one at the original time."""
    from cpg.transitions.live import LiveNetwork
    from cpg.model.network import driving_signal
    from cpg.transitions.runner import SourceStart

    net = LiveNetwork("walk")
    start = SourceStart(np.array(net.stepper.state[0]), net.stepper.params, step)
    moved = start.on_grid(1e-4, grid_dt_s)
    assert abs(moved.step * grid_dt_s - step * 1e-4) <= grid_dt_s / 2 + 1e-12
    assert np.array_equal(moved.state, start.state)
    s = start.state[None]
    np.testing.assert_allclose(driving_signal(s, moved.params, moved.step * grid_dt_s),
                               driving_signal(s, start.params, step * 1e-4), rtol=0, atol=1e-9)
    with pytest.raises(ValueError, match="dt"):
        start.on_grid(1e-4, -1.0)
