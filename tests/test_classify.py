"""The gait classifier: the five gaits of the literal equations and synthetic signals."""
import math

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from cpg.analysis.classify import (
    ClassifierSettings,
    GaitReading,
    circular_difference,
    classify,
    classify_batch,
    nearest_template,
    partition_label,
)
from cpg.paper.constants import GAIT_NAMES, GAIT_SYMMETRIES, GAITS
from cpg.model.integrate import simulate
from cpg.model.network import gait_params
from cpg.model.network import stack_params

DURATION_S = 10.0
TAIL_S = 2.0


@pytest.fixture(scope="module")
def five_gaits():
    """Each gait of Table "gait parameter" for 10 s from the paper's initial state, last 2 s."""
    params = stack_params([gait_params(g) for g in GAIT_NAMES])
    run = simulate(params, DURATION_S, 1e-4, record_every=10)
    tail = run.t_s >= DURATION_S - TAIL_S - 1e-9
    t, x = run.t_s[tail], run.x[tail]
    readings = classify_batch(t, x)
    return {g: (t, x[:, k, :], readings[k]) for k, g in enumerate(GAIT_NAMES)}


def lag_error(lags, expected) -> float:
    return float(np.abs(circular_difference(lags, expected)).max())


@pytest.mark.parametrize("gait", ["walk", "trot", "pace", "bound"])
def test_table4_period_within_half_percent(five_gaits, gait):
    reading = five_gaits[gait][2]
    assert reading.stable
    assert reading.period_s == pytest.approx(GAITS[gait].paper_period_s, rel=0.005)


@pytest.mark.parametrize(
    "gait, period_s, lags",
    [
        ("walk", 0.2587, (0.5, 0.75, 0.25)),
        ("trot", 0.2244, (0.5, 0.95, 0.45)),  # off template by 0.05 cycle, within 0.125
        ("pace", 0.2327, (0.5, 0.60, 0.10)),  # off template by 0.10 cycle, within 0.125
        ("bound", 0.2130, (0.0, 0.5, 0.5)),
        ("pronk", 0.1047, (0.0, 0.0, 0.0)),
    ],
)
def test_measured_gaits_of_the_literal_equations(five_gaits, gait, period_s, lags):
    t, x, reading = five_gaits[gait]
    assert reading.label == gait and reading.is_gait(gait)
    assert reading.nearest == gait
    assert reading.distance <= 0.125
    assert reading.period_s == pytest.approx(period_s, rel=0.003)
    assert lag_error(reading.lags, lags) <= 0.01
    assert reading.n_cycles == 6
    # classify on one trial agrees with the batch
    single = classify(t, x)
    assert single.label == reading.label
    assert single.period_s == pytest.approx(reading.period_s, rel=1e-12)


def test_walk_and_bound_lags_match_table_subgroup(five_gaits):
    for gait in ("walk", "bound", "pronk"):
        assert lag_error(five_gaits[gait][2].lags, GAIT_SYMMETRIES[gait].lags) <= 0.005


def test_noise_around_the_mid_level_adds_no_crossings(five_gaits):
    t, x, reading = five_gaits["walk"]
    noisy = x + np.random.default_rng(7).uniform(-0.01, 0.01, x.shape)
    assert classify(t, noisy).label == "walk"
    assert classify(t, noisy, ClassifierSettings(hysteresis=0.0)).label == "unstable"  # without the trigger


def test_pronk_locked_one_to_one_to_the_mlr_sinusoid(five_gaits):
    # Documented discrepancy: the paper's Table 4 says 0.209 s, twice the measured period.
    reading = five_gaits["pronk"][2]
    k2 = GAITS["pronk"].hip.sine_rad_per_s
    assert reading.period_s == pytest.approx(2.0 * math.pi / k2, rel=2e-4)
    assert reading.period_s == pytest.approx(GAITS["pronk"].paper_period_s / 2.0, rel=0.01)


# ---------------------------------------------------------------------------
# Synthetic signals

def sinusoid(phase):
    return np.sin(2.0 * np.pi * phase)


def pulse_train(phase, sharpness=6.0):
    """Burst-like wave: a von Mises bump once per cycle, low most of the cycle."""
    return np.exp(sharpness * (np.cos(2.0 * np.pi * phase) - 1.0))


WAVES = {"sinusoid": sinusoid, "pulse": pulse_train}


def synthetic(lags, period_s, wave="sinusoid", offset=0.0, n_cycles=8.5, dt_s=1e-3, envelope=None):
    """x_i(t) = w(t / T - lag_i): neuron i lags neuron 1 by lag_i cycles. Columns 0-3 (+ 4 knees)."""
    t = np.arange(0.0, n_cycles * period_s, dt_s)
    phase = t / period_s + offset
    shifts = np.concatenate([[0.0], np.asarray(lags, float)])
    hips = WAVES[wave](phase[:, None] - shifts[None, :])
    if envelope is not None:
        hips = hips * envelope(t)[:, None]
    knees = np.zeros_like(hips)
    return t, np.concatenate([hips, knees], axis=1)


@settings(max_examples=60, deadline=None)
@given(
    gait=st.sampled_from(GAIT_NAMES),
    jitter=st.lists(st.floats(-0.1, 0.1), min_size=3, max_size=3),
    period_s=st.floats(0.08, 0.4),
    wave=st.sampled_from(sorted(WAVES)),
    offset=st.floats(0.0, 1.0),
)
# a lag of 1 - 1e-262 wraps to exactly 1.0: crossings within rounding of neuron 1's
@example(gait="pace", jitter=[0.0, 0.0, -4.3e-262], period_s=0.125, wave="pulse", offset=0.3671875)
def test_synthetic_lags_recovered_and_template_found(gait, jitter, period_s, wave, offset):
    lags = (np.array(GAIT_SYMMETRIES[gait].lags) + jitter) % 1.0
    t, x = synthetic(lags, period_s, wave, offset)
    reading = classify(t, x)
    assert reading.label == gait
    assert reading.stable
    assert lag_error(reading.lags, lags) <= 0.01
    assert reading.period_s == pytest.approx(period_s, rel=0.01)
    assert all(0.0 <= v < 1.0 for v in reading.lags)


@settings(max_examples=30, deadline=None)
@given(
    change_per_cycle=st.one_of(st.floats(0.08, 0.15), st.floats(-0.15, -0.08)),
    period_s=st.floats(0.1, 0.3),
    wave=st.sampled_from(sorted(WAVES)),
)
def test_drifting_amplitude_is_unstable(change_per_cycle, period_s, wave):
    """Swing growing or decaying around a fixed centre by 8-15 % per cycle.

    Much faster drift can leave the early cycles of the window below its mid-level
    (fewer crossings: "no rhythm"); a documented limit of the mid-level definition.
    """
    lags = GAIT_SYMMETRIES["trot"].lags
    t, x = synthetic(lags, period_s, wave)
    envelope = np.exp(change_per_cycle * t / period_s)[:, None]
    x[:, :4] = 0.5 + envelope * (x[:, :4] - 0.5)
    reading = classify(t, x)
    assert reading.label == "unstable"
    assert not reading.stable
    assert reading.amplitude_variation > 0.05
    assert reading.nearest == "trot"  # still reports lags and the nearest template


@settings(max_examples=30, deadline=None)
@given(ratio=st.one_of(st.floats(1.07, 1.3), st.floats(0.75, 0.93)), wave=st.sampled_from(sorted(WAVES)))
def test_drifting_period_is_unstable(ratio, wave):
    """Each cycle's period is the previous one times ratio (7-30 % drift per cycle)."""
    periods = 0.2 * ratio ** np.arange(10)
    starts = np.concatenate([[0.0], np.cumsum(periods)])
    t = np.arange(0.0, starts[-1], 1e-3)
    k = np.searchsorted(starts, t, side="right") - 1
    phase = k + (t - starts[k]) / periods[k]
    hips = WAVES[wave](phase[:, None] - np.array([0.0, 0.5, 0.0, 0.5]))
    reading = classify(t, hips)
    assert reading.label == "unstable"
    assert reading.period_variation > 0.05


def test_steady_rhythm_with_small_drift_is_stable():
    """4 % amplitude drift per cycle stays below the 5 % bound."""
    t, x = synthetic(GAIT_SYMMETRIES["pace"].lags, 0.2, "pulse")
    x[:, :4] = 0.5 + np.exp(0.03 * t / 0.2)[:, None] * (x[:, :4] - 0.5)
    reading = classify(t, x)
    assert reading.label == "pace" and reading.amplitude_variation < 0.05


def test_unlocked_neuron_is_unstable():
    t = np.arange(0.0, 2.0, 1e-3)
    x = np.stack([np.sin(2 * np.pi * 5 * t)] * 3 + [np.sin(2 * np.pi * 10 * t)], axis=1)
    reading = classify(t, x)
    assert reading.label == "unstable"
    assert math.isinf(reading.lag_variation)


def test_constant_and_flat_signals_have_no_rhythm():
    t = np.arange(0.0, 2.0, 1e-3)
    reading = classify(t, np.full((t.size, 8), 0.3))
    assert reading.label == "no rhythm"
    assert math.isnan(reading.period_s) and all(math.isnan(v) for v in reading.lags)
    # one hip neuron flat while the others oscillate
    _, x = synthetic((0.5, 0.0, 0.5), 0.2)
    x[:, 2] = 0.1
    assert classify(np.arange(x.shape[0]) * 1e-3, x).label == "no rhythm"
    # too few cycles
    t2, x2 = synthetic((0.5, 0.0, 0.5), 0.5, n_cycles=3.5)
    assert classify(t2, x2).label == "no rhythm"


def test_invalid_rhythm_in_partition_notation():
    t, x = synthetic((0.0, 0.0, 0.5), 0.2)
    reading = classify(t, x)
    assert reading.label == "(123)(4)"
    assert reading.stable and reading.distance > 0.125
    t, x = synthetic((0.25, 0.25, 0.5), 0.2, wave="pulse")
    assert classify(t, x).label == "(1)(23)(4)"


def test_partition_and_nearest_template_helpers():
    assert partition_label((0.5, 0.0, 0.5)) == "(13)(24)"
    assert partition_label((0.0, 0.5, 0.5)) == "(12)(34)"
    assert partition_label((0.5, 0.5, 0.0)) == "(14)(23)"
    assert partition_label((0.98, 0.03, 0.0)) == "(1234)"  # grouping wraps around the circle
    assert partition_label((0.5, 0.75, 0.25)) == "(1)(2)(3)(4)"
    for gait in GAIT_NAMES:
        assert nearest_template(GAIT_SYMMETRIES[gait].lags) == (gait, 0.0)
    # the tolerance is half the smallest gap between two templates
    gaps = [
        lag_error(GAIT_SYMMETRIES[a].lags, GAIT_SYMMETRIES[b].lags)
        for a in GAIT_NAMES
        for b in GAIT_NAMES
        if a < b
    ]
    assert min(gaps) / 2 == 0.125


def test_batch_matches_single_trial_readings():
    runs = [synthetic(GAIT_SYMMETRIES[g].lags, 0.2, "pulse") for g in GAIT_NAMES]
    t = runs[0][0]
    x = np.stack([r[1] for r in runs], axis=1)
    batch = classify_batch(t, x)
    assert [r.label for r in batch] == list(GAIT_NAMES)
    for k, reading in enumerate(batch):
        assert isinstance(reading, GaitReading)
        assert reading == classify(t, x[:, k, :])


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(n_cycles=1), "n_cycles = 1"),
        (dict(tolerance=0.0), "tolerance = 0.0"),
        (dict(tolerance=0.3), "tolerance = 0.3"),
        (dict(stability=1.5), "stability = 1.5"),
    ],
)
def test_bad_arguments_name_the_value(kwargs, message):
    t, x = synthetic((0.5, 0.0, 0.5), 0.2)
    with pytest.raises(ValueError, match=message.replace(".", r"\.")):
        classify(t, x, ClassifierSettings(**kwargs))


def test_bad_arrays_name_the_shape():
    t, x = synthetic((0.5, 0.0, 0.5), 0.2)
    with pytest.raises(ValueError, match="x of shape"):
        classify(t, x[:, :3])
    with pytest.raises(ValueError, match="x of shape"):
        classify_batch(t, x)
    with pytest.raises(ValueError, match="t_s"):
        classify(t[::-1], x)
    bad = x.copy()
    bad[10, 1] = np.nan
    with pytest.raises(ValueError, match="non-finite"):
        classify(t, bad)
