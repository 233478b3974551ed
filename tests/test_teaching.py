"""The pure parts of the dashboard's symmetry teaching (issue 11, part 3): every neuron's
phase against neuron 1 (the phase wheel, read as the classifier reads), Appendix B's relation
x_sigma(i)(t) = x_i(t + theta T) side by side (the lanes' overlay), D4 on both layers (the cube)."""
import numpy as np
import pytest

from cpg.analysis.automorphisms import EIGHT_GENERATORS, LAYER_SWAP_D4
from cpg.analysis.classify import circular_difference, classify
from cpg.analysis.phases import neuron_phases
from cpg.analysis.d4 import D4, D4_NAMES, on_both_layers
from cpg.model.integrate import simulate
from cpg.model.network import gait_params, stack_params
from cpg.analysis.symmetry import element_overlay, spatiotemporal_symmetries


@pytest.fixture(scope="module")
def walk_and_trot():
    run = simulate(stack_params([gait_params(g) for g in ("walk", "trot")]), 10.0, 1e-4, record_every=10)
    tail = run.t_s >= 8.0 - 1e-9
    return {g: (run.t_s[tail], run.x[tail, k, :]) for k, g in enumerate(("walk", "trot"))}


@pytest.mark.parametrize("gait", ["walk", "trot"])
def test_hip_phases_are_the_classifiers_lags(walk_and_trot, gait):
    t, x = walk_and_trot[gait]
    phases = neuron_phases(t, x)
    reading = classify(t, x[:, :4])
    assert len(phases.lags) == 8 and phases.lags[0] == 0.0
    assert phases.lags[1:4] == pytest.approx(reading.lags, abs=1e-12)
    assert phases.period_s == pytest.approx(reading.period_s, rel=1e-12)
    assert all(np.isfinite(phases.lags))
    # omega^2(1/2), kept by both gaits, acts on both layers (1 <-> 2 with 5 <-> 6, 3 <-> 4 with
    # 7 <-> 8): the knee ring keeps the hip ring's pairing
    knee_minus_hip = circular_difference(np.array(phases.lags[4:]), np.array(phases.lags[:4]))
    assert abs(knee_minus_hip[0] - knee_minus_hip[1]) < 0.01 and abs(knee_minus_hip[2] - knee_minus_hip[3]) < 0.01


def test_phases_of_an_ideal_eight_neuron_trace():
    lags = np.array([0.0, 0.5, 0.75, 0.25, 0.1, 0.6, 0.85, 0.35])
    period = 0.25
    t = np.arange(0.0, 3.0, 1e-3)
    x = np.exp(6.0 * (np.cos(2 * np.pi * (t[:, None] / period - lags[None, :])) - 1.0))
    phases = neuron_phases(t, x)
    assert np.abs(circular_difference(np.array(phases.lags), lags)).max() < 2e-3
    for i, crossings in enumerate(phases.crossings_s):  # one upward crossing a cycle, in the window
        assert len(crossings) >= 6 and np.diff(crossings) == pytest.approx(period, abs=2e-3)
        assert np.all((x[np.searchsorted(t, crossings), i] >= phases.levels[i] - 0.05))
    flat = neuron_phases(t, np.zeros_like(x))
    assert all(np.isnan(flat.lags)) and np.isnan(flat.period_s)


def test_walk_keeps_omega_at_a_quarter_and_breaks_elsewhere(walk_and_trot):
    t, x = walk_and_trot["walk"]
    report = spatiotemporal_symmetries(t, x[:, :4])
    period = classify(t, x[:, :4]).period_s
    for e in report.elements:  # every element of the measured H: both sides agree
        overlay = element_overlay(t, x[:, :4], e.permutation, e.shift, period)
        assert overlay.rms_error.max() < 0.1, (e.label, overlay.rms_error)
        assert np.allclose(overlay.permuted[:, 0], x[:len(overlay.t_s), e.permutation(1) - 1])
    held = element_overlay(t, x[:, :4], D4["omega"], 0.25, period)
    wrong_shift = element_overlay(t, x[:, :4], D4["omega"], 0.5, period)
    not_in_h = element_overlay(t, x[:, :4], D4["k"], 0.0, period)
    assert held.rms_error.max() < 0.1 < wrong_shift.rms_error.min()
    assert not_in_h.rms_error.max() > 0.3
    assert held.t_s[-1] + 0.25 * period <= t[-1] + 1e-12


def test_trot_keeps_only_omega_squared(walk_and_trot):
    """With these couplings trot keeps Z2(omega^2) (docs/reproduction.md): omega^2(1/2) holds,
    k(0) of Table "subgroup" does not."""
    t, x = walk_and_trot["trot"]
    period = classify(t, x[:, :4]).period_s
    assert element_overlay(t, x[:, :4], D4["omega^2"], 0.5, period).rms_error.max() < 0.1
    assert element_overlay(t, x[:, :4], D4["k"], 0.0, period).rms_error.max() > 0.1
    with pytest.raises(ValueError, match="degree 4"):
        element_overlay(t, x, D4["k"], 0.0, period)


def test_d4_on_both_layers_is_the_papers_eight_neuron_action():
    assert on_both_layers(D4["omega"]) == EIGHT_GENERATORS["omega"]
    assert on_both_layers(D4["k"]) == LAYER_SWAP_D4
    for a in D4_NAMES:  # a homomorphism: the lift of a product is the product of the lifts
        for b in D4_NAMES:
            assert on_both_layers(D4[a] * D4[b]) == on_both_layers(D4[a]) * on_both_layers(D4[b])
    with pytest.raises(ValueError, match="degree 8"):
        on_both_layers(EIGHT_GENERATORS["omega"])
