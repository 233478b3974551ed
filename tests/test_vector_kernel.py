"""The vector kernel (kernel="vector"): its exponential against np.exp, the kernel against the
numpy RK4 over states, parameters (gaits, couplings) and Power Pair pulses, and the options.

Tolerances, from the measured error (bench/bench_vector_kernel.py, recorded in
docs/reproduction.md): exp_vector is within 1 ulp of np.exp over [-708, 0] (4e6 points), so
it is held to 2 ulp (Horner's 14 roundings, damped by |r| <= ln 2 / 2, leave room for a
second); the kernel against rk4_step is held to the exact kernel's tolerance of
tests/test_integrate.py (rtol 1e-11, atol 1e-12 over 60-300 steps): with an exponential as
accurate as libm's, a step differs from the reference by a few ulp either way, far below it.
"""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from cpg.model import _kernel
from cpg.model.integrate import integrate, integrate_reference, integrate_steps
from cpg.model.network import gait_params
from cpg.paper.constants import COUPLING_LIMIT, GAIT_NAMES, Couplings, initial_state
from cpg.paper.strategies import PULSE_CURVES
from cpg.model.pulse import curve_code
from cpg.transitions.runner import TransitionRun, run_transitions


def exp_vector(x: np.ndarray) -> np.ndarray:
    out = np.empty_like(x)
    _kernel.exp_loop(np.ascontiguousarray(x, float), out)
    return out


@settings(max_examples=60, deadline=None)
@given(st.lists(st.floats(-708.0, 0.0), min_size=1, max_size=64))
def test_exp_vector_is_within_two_ulp_of_np_exp(values):
    x = np.array(values)
    ref = np.exp(x)
    assert np.all(np.abs(exp_vector(x) - ref) <= 2 * np.spacing(ref))


def test_exp_vector_dense_grid_and_its_floor():
    x = np.linspace(-708.0, 0.0, 400_001)
    ref = np.exp(x)
    assert np.max(np.abs(exp_vector(x) - ref) / np.spacing(ref)) <= 2
    assert exp_vector(np.array([0.0]))[0] == 1.0
    # below the floor the value is exp(-708): tiny, positive, finite (the logistic's e / (1 + e) ~ 0)
    low = exp_vector(np.array([-709.0, -1e4, -np.inf]))
    assert np.all(low == exp_vector(np.array([-708.0]))[0]) and 0.0 < low[0] < 1e-307


def test_logistic_vector_matches_the_exact_logistic():
    u = np.random.default_rng(1).uniform(-60.0, 60.0, 20_000)
    a, b = np.empty_like(u), np.empty_like(u)
    _kernel.logistic_loop(u, a)
    _kernel.logistic_loop_vector(u, b)
    assert np.max(np.abs(a - b) / a) < 1e-15


couplings = st.builds(Couplings, *[st.floats(-COUPLING_LIMIT / 2, COUPLING_LIMIT / 2)] * 4)


@settings(max_examples=12, deadline=None)
@given(st.sampled_from(GAIT_NAMES), couplings, st.integers(1, 11), st.floats(0.0, 5.0), st.floats(0.0, 0.3),
       st.integers(0, 2**31))
def test_vector_kernel_matches_numpy_reference(gait, coupling, n_trials, t0, spread, seed):
    """States spread around Table "initial state", any gait, couplings, clock origins."""
    rng = np.random.default_rng(seed)
    s0 = initial_state()[None] * (1 + spread * rng.standard_normal((n_trials, 3, 8)))
    p = gait_params(gait, n_trials, coupling, clock_origin_s=rng.random(n_trials))
    fast, rec_fast = integrate(s0, p, t0, 1e-4, 60, record_every=3, kernel="vector")
    ref, rec_ref = integrate_reference(s0, p, t0, 1e-4, 60, record_every=3)
    assert rec_fast.shape == rec_ref.shape == (20, n_trials, 8)
    assert np.allclose(fast, ref, rtol=1e-11, atol=1e-12)
    assert np.allclose(rec_fast, rec_ref, rtol=1e-11, atol=1e-12)


@settings(max_examples=10, deadline=None)
@given(st.sampled_from(GAIT_NAMES), st.integers(1, 9), st.floats(0.0, 0.015), st.floats(0.005, 0.02),
       st.floats(0.0, 0.5), st.floats(0.0, 0.5), st.floats(0.5, 3.0), st.sampled_from(sorted(PULSE_CURVES)),
       st.integers(0, 2**31))
def test_vector_kernel_matches_reference_through_pulses(gait, n_trials, start, duration, rise, fall, ratio, curve,
                                                         seed):
    rng = np.random.default_rng(seed)
    p = gait_params(gait, n_trials)
    p = p.with_(
        pulse_start_s=rng.uniform(0.0, start + 1e-9, n_trials),
        pulse_duration_s=np.full(n_trials, duration),
        pulse_rise_fraction=np.full(n_trials, rise),
        pulse_fall_fraction=np.full(n_trials, fall),
        pulse_peak_drive=p.drive * ratio,
        pulse_end_drive=p.drive * rng.uniform(0.5, 1.5, (n_trials, 8)),
        pulse_mask=(rng.random((n_trials, 8)) < 0.5).astype(float),
        pulse_curve=np.full(n_trials, curve_code(curve)),
    )
    fast, _ = integrate(initial_state(), p, 0.0, 1e-4, 300, kernel="vector")
    ref, _ = integrate_reference(initial_state(), p, 0.0, 1e-4, 300)
    assert np.allclose(fast, ref, rtol=1e-11, atol=1e-12)


def test_vector_kernel_serial_parallel_f_x1_and_steps_agree():
    p = gait_params("trot", 5, clock_origin_s=np.linspace(0.0, 0.3, 5))
    a, rec_a = integrate(initial_state(), p, 0.0, 1e-4, 400, 10, parallel=True, kernel="vector", record_f_x1=True)
    b, rec_b = integrate(initial_state(), p, 0.0, 1e-4, 400, 10, parallel=False, kernel="vector", record_f_x1=True)
    assert np.array_equal(a, b) and np.array_equal(rec_a, rec_b)
    ex, rec_ex = integrate(initial_state(), p, 0.0, 1e-4, 400, 10, kernel="exact", record_f_x1=True)
    assert np.allclose(rec_a, rec_ex, rtol=1e-11, atol=1e-12)
    c, _, _ = integrate_steps(initial_state(), p, 1e-4, 0, 400, 7, kernel="vector")
    assert np.array_equal(a, c)


def test_unknown_kernel_is_refused_in_one_line():
    with pytest.raises(ValueError, match="kernel = 'avx'"):
        integrate(initial_state(), gait_params("walk"), 0.0, 1e-4, 10, kernel="avx")
    with pytest.raises(ValueError, match="allowed are exact, vector"):
        TransitionRun(kernel="fast")


def test_batched_runner_gives_the_same_outcomes_with_either_kernel():
    """A small outcome map: labels and execution times of the vector kernel equal the exact one's."""
    times = np.linspace(2.0, 3.5, 12)
    exact = run_transitions("walk", "trot", times, run=TransitionRun(late_after_s=6.0))
    vector = run_transitions("walk", "trot", times, run=TransitionRun(late_after_s=6.0, kernel="vector"))
    assert exact.outcome == vector.outcome and exact.late_outcome == vector.late_outcome
    assert np.array_equal(exact.execution_time_s, vector.execution_time_s, equal_nan=True)
    assert not math.isnan(float(np.nanmax(vector.f_at_command)))
