"""The equations of the network against the paper's tables and a hand computation."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from cpg.paper.constants import (
    COUPLING_TABLE,
    GAITS,
    INITIAL_STATE_XYZ,
    Couplings,
    LayerDrive,
    initial_state,
)
from cpg.paper.strategies import (
    PAPER_TRANSITIONS,
    TRANSITION_PAIRS,
    PowerPairPulse,
)
from cpg.model.network import (
    coupling_structure,
    coupling_weights,
    effective_drive,
    gait_params,
    logistic,
    vector_field,
    with_pulse,
)


def test_coupling_matrix_built_from_cube_equals_table():
    assert np.array_equal(coupling_structure(), np.array(COUPLING_TABLE))


def test_who_hears_whom():
    # Issue 2: neuron 1 hears neuron 4 (alpha) and 5 (delta); neuron 5 hears 1 (gamma) and 7 (beta).
    w = coupling_weights(Couplings())
    assert set(np.flatnonzero(w[:, 0]) + 1) == {4, 5}
    assert w[3, 0] == -0.15 and w[4, 0] == -0.1
    assert set(np.flatnonzero(w[:, 4]) + 1) == {1, 7}
    assert w[0, 4] == -0.6 and w[6, 4] == -0.15
    # every neuron receives exactly two inputs: one from its own layer, one from the other
    assert np.all(coupling_structure().sum(axis=0) == 2)


def test_derivative_by_hand_for_neuron_1():
    """Eq. (stein model) and (driving signals) evaluated by hand for neuron 1 of trot."""
    s = initial_state()
    p = gait_params("trot")
    t = 0.013
    g = GAITS["trot"]
    x, y, z = s
    fc = g.hip.drive * (
        1 + g.hip.sine_gain * math.sin(g.hip.sine_rad_per_s * t) + (-0.15) * x[3] + (-0.1) * x[4]
    )
    b = -2000.0
    dx1 = g.hip.rate_per_s * (-x[0] + 1.0 / (1.0 + math.exp(-fc - b * y[0] + b * z[0])))
    d = vector_field(s[None], p, t)[0]
    assert d[0, 0] == pytest.approx(dx1, rel=1e-12)
    assert d[1, 0] == pytest.approx(x[0] - 10 * y[0], rel=1e-12)
    assert d[2, 0] == pytest.approx(x[0] - 30 * z[0], rel=1e-12)


def test_knee_neuron_uses_knee_layer_and_gamma_beta():
    s = initial_state()
    p = gait_params("bound")
    g = GAITS["bound"]
    x, y, z = s
    fc = g.knee.drive * (1 + (-0.6) * x[0] + (-0.15) * x[6])  # k1^k = 0 for bound
    dx5 = g.knee.rate_per_s * (-x[4] + 1.0 / (1.0 + math.exp(-fc + 2000 * y[4] - 2000 * z[4])))
    assert vector_field(s[None], p, 0.3)[0, 0, 4] == pytest.approx(dx5, rel=1e-12)


@given(st.floats(-1e6, 1e6))
def test_logistic_never_overflows_and_stays_in_unit_interval(u):
    with np.errstate(over="raise", invalid="raise"):
        v = float(logistic(np.array(u)))
    assert 0.0 <= v <= 1.0
    assert v == pytest.approx(1.0 / (1.0 + math.exp(-u)) if abs(u) < 700 else float(u > 0), abs=1e-12)


def test_tables_hold_what_the_paper_says():
    assert len(GAITS) == 5 and GAITS["bound"].hip.rate_per_s == 16 and GAITS["bound"].knee.drive == 45
    assert GAITS["pace"].knee.sine_gain == 0.01 and GAITS["trot"].hip.sine_gain == 0.085
    assert initial_state().shape == (3, 8) and tuple(initial_state()[:, 2]) == INITIAL_STATE_XYZ[2]
    assert set(PAPER_TRANSITIONS) == set(TRANSITION_PAIRS) and len(TRANSITION_PAIRS) == 20
    counts = {}
    for plan in PAPER_TRANSITIONS.values():
        counts[plan.strategy] = counts.get(plan.strategy, 0) + 1
    assert counts == {"switch": 9, "power_pair": 2, "wait_switch": 4, "wait_power_pair": 5}


@pytest.mark.parametrize(
    "make",
    [
        lambda: Couplings(gamma=float("nan")),
        lambda: Couplings(alpha=3.0),
        lambda: LayerDrive(-1.0, 40, 0, 0),
        lambda: PowerPairPulse(0.5, 0.1, 0.1, 0.1, (1, 3)),
        lambda: PowerPairPulse(2.0, 0.1, 0.6, 0.6, (1, 3)),
        lambda: PowerPairPulse(2.0, 0.1, 0.1, 0.1, (5,)),
        lambda: gait_params("gallop"),
    ],
)
def test_bad_parameters_name_the_value(make):
    with pytest.raises(ValueError) as info:
        make()
    message = str(info.value)
    assert "\n" not in message and ("allowed" in message or "must" in message)


def test_effective_drive_applies_pulse_only_to_masked_neurons_in_window():
    pulse = PowerPairPulse(2.2, 0.2, 0.1, 0.1, neurons=(1, 3))
    p = with_pulse(gait_params("bound", 2), pulse, start_s=[1.0, 5.0], duration_s=0.2, end_drive=40.0)
    assert np.array_equal(p.pulse_mask[0], [1, 0, 1, 0, 0, 0, 0, 0])
    f = effective_drive(p, 1.1)
    assert f[0, 0] == pytest.approx(110.0) and f[0, 2] == pytest.approx(110.0)
    assert f[0, 1] == 50.0 and f[0, 4] == 45.0  # unstimulated keep the source value
    assert np.array_equal(f[1], p.drive[1])  # other trial's pulse is later
    assert np.array_equal(effective_drive(p, 1.3), p.drive)  # after the pulse: params' own drive


@settings(max_examples=30, deadline=None)
@given(st.sampled_from(list(GAITS)), st.floats(0, 10), st.integers(0, 2**31))
def test_vector_field_is_batched_trial_by_trial(gait, t, seed):
    rng = np.random.default_rng(seed)
    states = initial_state()[None] + 0.05 * rng.standard_normal((4, 3, 8))
    p = gait_params(gait, 4)
    together = vector_field(states, p, t)
    for n in range(4):
        alone = vector_field(states[n : n + 1], p.take([n]), t)
        assert np.allclose(together[n], alone[0], rtol=1e-13, atol=1e-13)
