"""The Power Pair pulse (Appendix C): both edge curves, one implementation for both integrators."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from cpg.paper.constants import (
    GAITS,
    initial_state,
)
from cpg.paper.strategies import (
    AUTHORS_PULSE_RESOLUTION_S,
    DEFAULT_PULSE_CURVE,
    PAPER_TRANSITIONS,
    PULSE_CURVES,
    PowerPairPulse,
)
from cpg.model.integrate import integrate, integrate_reference
from cpg.model.network import effective_drive, gait_params, with_pulse
from cpg.model.pulse import curve_code, pulse_drive
from cpg.transitions.runner import TransitionRun, run_transitions
from cpg.transitions.plans import plan_for

# bound -> trot (Appendix C): [R_P, T_P, eta_R, eta_F] = [1.8, 0.4, 0.4, 0.4], bound f^h 50, trot f^h 41.
F0, PEAK, F1, T_P, ETA = 50.0, 90.0, 41.0, 0.4, 0.4
FALL_START = T_P * (1 - ETA)


def drive(tau, curve):
    return pulse_drive(np.asarray(tau, float), T_P, ETA, ETA, F0, PEAK, F1, curve_code(curve))


def test_authors_is_the_default_and_both_curves_are_named():
    assert DEFAULT_PULSE_CURVE == "authors" and set(PULSE_CURVES) == {"authors", "paper_text"}
    assert PowerPairPulse(2.0, 0.1, 0.1, 0.1, (1, 3)).curve == "authors"
    assert all(p.pulse.curve == "authors" for p in PAPER_TRANSITIONS.values() if p.pulse is not None)
    with pytest.raises(ValueError, match="pulse curve 'log'"):
        PowerPairPulse(2.0, 0.1, 0.1, 0.1, (1, 3), curve="log")


@pytest.mark.parametrize(
    "curve, rising, falling",
    [
        # f^h 1 / 10 / 40 ms into the rising and into the falling edge (issue 8's measurements)
        ("authors", (63.0, 75.0, 82.5), (74.0, 59.0, 50.0)),
        ("paper_text", (51.0, 58.0, 70.5), (89.0, 80.5, 65.0)),
    ],
)
def test_edge_values_of_bound_to_trot(curve, rising, falling):
    ms = np.array([1e-3, 10e-3, 40e-3])
    assert drive(ms, curve) == pytest.approx(rising, abs=0.5)
    assert drive(FALL_START + ms, curve) == pytest.approx(falling, abs=0.5)


def test_authors_curve_is_their_table_written_in_time():
    """Their table: log10(i), i = 1 .. N, N = eta_R T_P / dt + 1, scaled from f0 to the peak;
    at tau = (i - 1) r the curve takes the table's i-th value."""
    n = int(round(ETA * T_P / AUTHORS_PULSE_RESOLUTION_S)) + 1
    i = np.arange(1, n + 1)
    table = F0 + (PEAK - F0) * np.log10(i) / np.log10(n)
    tau = (i - 1) * AUTHORS_PULSE_RESOLUTION_S
    inside = tau < ETA * T_P
    assert np.allclose(drive(tau[inside], "authors"), table[inside], rtol=0, atol=1e-9)
    fall = PEAK - (PEAK - F1) * np.log10(i) / np.log10(n)
    assert np.allclose(drive(FALL_START + tau, "authors")[:-1], fall[:-1], rtol=0, atol=1e-9)


@pytest.mark.parametrize("curve", list(PULSE_CURVES))
def test_edges_are_continuous_and_end_at_the_target(curve):
    eps = 1e-12
    assert drive(0.0, curve) == pytest.approx(F0)
    assert drive(ETA * T_P - eps, curve) == pytest.approx(PEAK, abs=1e-6)  # rise meets the hold
    assert drive(ETA * T_P, curve) == pytest.approx(PEAK)
    assert drive(FALL_START - eps, curve) == pytest.approx(PEAK)
    assert drive(FALL_START + eps, curve) == pytest.approx(PEAK, abs=1e-6)  # hold meets the fall
    assert drive(T_P - eps, curve) == pytest.approx(F1, abs=1e-6)  # the fall ends at the target's f


@settings(max_examples=60, deadline=None)
@given(
    st.sampled_from(list(PULSE_CURVES)),
    st.floats(1.05, 3.0),
    st.floats(0.01, 0.5),
    st.floats(0.05, 0.5),
    st.floats(0.05, 0.5),
    st.floats(30.0, 70.0),
    st.floats(0.5, 1.0),
)
def test_rise_and_fall_are_monotone(curve, ratio, duration, eta_r, eta_f, f0, end_ratio):
    peak, end = ratio * f0, end_ratio * f0
    tau = np.linspace(0.0, duration * (1 - 1e-9), 2001)
    f = pulse_drive(tau, duration, eta_r, eta_f, f0, peak, end, curve_code(curve))
    rise = tau < eta_r * duration
    fall = tau >= duration * (1 - eta_f)
    assert np.all(np.diff(f[rise]) >= -1e-9) and np.all(np.diff(f[fall]) <= 1e-9)
    assert np.all((f >= min(f0, end) - 1e-9) & (f <= peak + 1e-9))


@pytest.mark.parametrize("curve", list(PULSE_CURVES))
def test_numpy_reference_and_kernel_agree_through_a_pulse(curve):
    pulse = PowerPairPulse(1.8, 0.02, 0.4, 0.4, (1, 3), curve=curve)
    p = with_pulse(gait_params("bound", 2), pulse, [0.001, 0.004], 0.02, GAITS["trot"].hip.drive)
    fast, _ = integrate(initial_state(), p, 0.0, 1e-4, 300)
    ref, _ = integrate_reference(initial_state(), p, 0.0, 1e-4, 300)
    assert np.allclose(fast, ref, rtol=1e-11, atol=1e-12)
    # and the numpy path uses the same ufunc: the drive it applies is the curve's
    tau = 0.003
    f = effective_drive(p, 0.001 + tau)
    assert f[0, 0] == pytest.approx(float(pulse_drive(tau, 0.02, 0.4, 0.4, 50.0, 90.0, 41.0, curve_code(curve))))


def test_the_two_curves_integrate_differently():
    runs = {}
    for curve in PULSE_CURVES:
        pulse = PowerPairPulse(1.8, 0.02, 0.4, 0.4, (1, 3), curve=curve)
        p = with_pulse(gait_params("bound", 1), pulse, 0.0, 0.02, GAITS["trot"].hip.drive)
        runs[curve], _ = integrate(initial_state(), p, 0.0, 1e-4, 200)
    assert not np.allclose(runs["authors"], runs["paper_text"])


def test_plan_for_sets_the_curve_only_where_there_is_a_pulse():
    assert plan_for("bound", "trot", pulse_curve="paper_text").pulse.curve == "paper_text"
    assert plan_for("bound", "trot").pulse.curve == "authors"
    assert plan_for("walk", "trot", pulse_curve="paper_text").pulse is None
    with pytest.raises(ValueError, match="pulse curve 'x'"):
        plan_for("bound", "trot", pulse_curve="x")


@pytest.mark.slow
def test_bound_to_trot_reaches_trot_with_the_authors_edges_and_stays_bound_with_the_texts():
    """Issue 8's 'done when': eight command times in 10.0-10.19 s from Table 'initial state'."""
    times = np.linspace(10.0, 10.19, 8)
    authors = run_transitions("bound", "trot", times, plan=plan_for("bound", "trot"),
                              run=TransitionRun(late_after_s=10.0))
    assert authors.outcome == ["trot"] * 8 and authors.late_outcome == ["trot"] * 8
    text = run_transitions("bound", "trot", [10.0], plan=plan_for("bound", "trot", pulse_curve="paper_text"))
    assert text.outcome == ["bound"]
    assert math.isclose(text.execution_time_s[0], 10.1644, abs_tol=1e-9)  # same state, same execution
