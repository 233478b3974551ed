"""RK4: its order, the compiled kernel against the numpy reference, blow-ups, streaming."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from cpg.paper.constants import GAIT_NAMES, initial_state
from cpg.model.integrate import (
    integrate_steps,
    NonFiniteStateError,
    check_dt,
    integrate,
    integrate_reference,
    rk4_step,
    simulate,
)
from cpg.model.network import gait_params
from cpg.model.stream import Stepper


def _run_reference(gait, dt, span):
    s = initial_state()[None]
    p = gait_params(gait)
    for k in range(int(round(span / dt))):
        s = rk4_step(s, p, k * dt, dt)
    return s


@pytest.mark.parametrize("gait", ["walk", "pronk"])
def test_rk4_is_fourth_order(gait):
    """Halving dt divides the error by about 2^4 = 16 (error against a dt/8 solution)."""
    span = 0.05
    exact = _run_reference(gait, 1e-4 / 8, span)
    errors = [np.abs(_run_reference(gait, dt, span) - exact).max() for dt in (4e-4, 2e-4, 1e-4)]
    ratios = [errors[0] / errors[1], errors[1] / errors[2]]
    assert all(12.0 < r < 20.0 for r in ratios), (errors, ratios)


@settings(max_examples=10, deadline=None)
@given(st.sampled_from(GAIT_NAMES), st.integers(1, 4), st.floats(0.0, 5.0), st.integers(0, 2**31))
def test_compiled_kernel_matches_numpy_reference(gait, n_trials, t0, seed):
    rng = np.random.default_rng(seed)
    s0 = initial_state()[None] * (1 + 0.1 * rng.random((n_trials, 3, 8)))
    p = gait_params(gait, n_trials, clock_origin_s=rng.random(n_trials))
    fast, rec_fast = integrate(s0, p, t0, 1e-4, 60, record_every=3)
    ref, rec_ref = integrate_reference(s0, p, t0, 1e-4, 60, record_every=3)
    assert rec_fast.shape == rec_ref.shape == (20, n_trials, 8)
    assert np.allclose(fast, ref, rtol=1e-11, atol=1e-12)
    assert np.allclose(rec_fast, rec_ref, rtol=1e-11, atol=1e-12)


def test_kernel_matches_reference_through_a_power_pair_pulse():
    p = gait_params("bound", 2)
    p = p.with_(
        pulse_start_s=np.array([0.0, 0.005]),
        pulse_duration_s=np.array([0.02, 0.01]),
        pulse_rise_fraction=np.array([0.1, 0.4]),
        pulse_fall_fraction=np.array([0.1, 0.4]),
        pulse_peak_drive=p.drive * 2.2,
        pulse_end_drive=np.full_like(p.drive, 40.0),
        pulse_mask=np.array([[1, 0, 1, 0, 0, 0, 0, 0], [1, 1, 0, 0, 0, 0, 0, 0]], float),
    )
    s0 = initial_state()
    fast, _ = integrate(s0, p, 0.0, 1e-4, 300)
    ref, _ = integrate_reference(s0, p, 0.0, 1e-4, 300)
    assert np.allclose(fast, ref, rtol=1e-11, atol=1e-12)
    plain, _ = integrate(s0, gait_params("bound", 2), 0.0, 1e-4, 300)
    assert not np.allclose(fast, plain)  # the pulse did something


def test_parallel_and_serial_kernels_agree():
    p = gait_params("trot", 3)
    a, _ = integrate(initial_state(), p, 0.0, 1e-4, 500, parallel=True)
    b, _ = integrate(initial_state(), p, 0.0, 1e-4, 500, parallel=False)
    assert np.array_equal(a, b)


def test_blow_up_names_time_and_neuron_and_never_returns_nan():
    p = gait_params("walk", 2)
    p.rate_per_s[1, 3] = 1e300  # neuron 4 of trial 1
    with pytest.raises(NonFiniteStateError) as info:
        integrate(initial_state(), p, 0.0, 1e-4, 100)
    assert info.value.neuron == 4 and info.value.trial == 1
    assert "t = 0.0001 s" in str(info.value) and "neuron 4" in str(info.value)
    with pytest.raises(NonFiniteStateError):
        rk4_step(np.repeat(initial_state()[None], 2, axis=0), p, 0.0, 1e-4)


@pytest.mark.parametrize("dt", [0.0, -1e-4, 2e-3, float("nan"), float("inf")])
def test_bad_dt_is_rejected_with_range(dt):
    with pytest.raises(ValueError, match=r"allowed range is \(0, 0.001\]"):
        check_dt(dt)


def test_simulate_starts_at_initial_state_and_samples_every_step():
    tr = simulate(gait_params("walk"), 0.01, 1e-4)
    assert tr.x.shape == (101, 1, 8) and tr.t_s[0] == 0.0 and tr.t_s[-1] == pytest.approx(0.01)
    assert np.array_equal(tr.x[0, 0], initial_state()[0])
    with pytest.raises(ValueError, match="duration"):
        simulate(gait_params("walk"), -1.0)
    with pytest.raises(ValueError, match=r"duration = 1e-05 s: must be at least one step, dt = 0.001 s"):
        simulate(gait_params("walk"), 1e-5, 1e-3)


def test_records_that_cannot_fit_and_bad_record_every_are_value_errors():
    p = gait_params("walk")
    with pytest.raises(ValueError, match=r"n_steps = 1e\+15 .* do not fit in memory"):
        integrate(initial_state(), p, 0.0, 1e-4, 10**15, record_every=1)
    for bad in (-1, 2.5, float("nan")):
        with pytest.raises(ValueError, match="record_every"):
            integrate(initial_state(), p, 0.0, 1e-4, 10, record_every=bad)


def test_stepper_spans_equal_one_long_run():
    stepper = Stepper("pace")
    pieces = [stepper.advance(span)[1] for span in (0.0123, 0.05, 0.0377)]
    _, rec = integrate(initial_state(), gait_params("pace"), 0.0, 1e-4, 1000, record_every=1)
    assert np.array_equal(np.concatenate(pieces), rec[:, 0, :])
    assert stepper.t_s == pytest.approx(0.1) and stepper.step_index == 1000
    with pytest.raises(ValueError, match="span = nan s"):
        stepper.advance(float("nan"))


def test_stepper_clock_restart_moves_the_sinusoid_origin():
    stepper = Stepper("walk")
    stepper.advance(0.5)
    stepper.set_params(gait_params("trot"), restart_clock=True)
    assert stepper.params.clock_origin_s[0] == pytest.approx(0.5)


@settings(max_examples=25, deadline=None)
@given(st.integers(0, 40), st.lists(st.integers(0, 23), min_size=1, max_size=5), st.integers(1, 7), st.integers(0, 6))
def test_integrate_steps_keeps_one_grid_across_pieces(first, pieces, every, origin):
    """A run cut into pieces samples and ends exactly as one run does (cpg.model.integrate.integrate_steps)."""
    p = gait_params("trot", 1)
    whole_n = sum(pieces)
    s_whole, steps_whole, rec_whole = integrate_steps(initial_state(), p, 1e-4, first, whole_n, every, origin)
    s, step, got_steps, got = initial_state(), first, [], []
    for n in pieces:
        s, st_, rec = integrate_steps(s, p, 1e-4, step, n, every, origin)
        got_steps.append(st_)
        got.append(rec)
        step += n
    assert np.array_equal(np.concatenate(got_steps), steps_whole)
    assert all((k - origin) % every == 0 and first < k <= first + whole_n for k in steps_whole)
    assert np.allclose(np.concatenate(got, axis=0), rec_whole, rtol=0, atol=1e-12)
    assert np.allclose(s, s_whole, rtol=0, atol=1e-12)
