"""Sweeps: successful-interval finder, outcome maps, the table's bookkeeping, perturbations, gamma."""

import numpy as np
import pytest

from cpg.constants import GAMMA_SWEEP_CLAIM, PAPER_TRANSITIONS
from cpg.network import gait_params
from cpg.sweeps import (
    FInterval,
    best_window,
    gamma_sweep,
    outcome_map,
    perturbation_test,
    stack_params,
    success_table,
    successful_intervals,
)

RNG = np.random.default_rng(7)
F = RNG.uniform(0.0, 2.0, 800)


def _one(intervals):
    assert len(intervals) == 1, intervals
    return intervals[0]


def test_plain_interval_is_found_with_its_bounds():
    iv = _one(successful_intervals(F, (F > 1.5) & (F < 1.7)))
    assert not iv.wraps
    assert 1.5 < iv.low < 1.51 and 1.69 < iv.high < 1.7
    assert iv.success_fraction == 1.0 and iv.n_success == iv.n_samples == int(((F > 1.5) & (F < 1.7)).sum())


def test_interval_through_f_equals_two_wraps_around():
    ok = (F > 1.8) | (F < 0.1)
    iv = _one(successful_intervals(F, ok))
    assert iv.wraps
    assert 1.8 < iv.low < 1.81 and 0.09 < iv.high < 0.1
    assert iv.n_success == int(ok.sum()) and iv.success_fraction == 1.0
    assert iv.width == pytest.approx((iv.high - iv.low) % 2.0)
    # Cut at F = 0 for a plain window: the larger part is kept.
    assert iv.as_window() == (iv.low, 2.0)


def test_run_touching_zero_alone_does_not_wrap():
    iv = _one(successful_intervals(F, F < 0.5))
    assert not iv.wraps and iv.low == F.min() and iv.high < 0.5


def test_tiny_gaps_are_merged_and_lower_the_fraction():
    ok = (F > 1.5) & (F < 1.7)
    near = np.argsort(np.abs(F - 1.6))[:2]  # two failures next to each other in F
    ok[near] = False
    iv = _one(successful_intervals(F, ok, max_gap_failures=2))
    assert iv.n_success == int(ok.sum()) and iv.n_samples == iv.n_success + 2
    assert iv.success_fraction < 1.0
    # Not merged when gaps of two failures are not tiny.
    assert len(successful_intervals(F, ok, max_gap_failures=1, merge_gap=0.0)) == 2


def test_two_separate_intervals_ranked_by_successes():
    ok = ((F > 1.5) & (F < 1.7)) | ((F > 0.2) & (F < 0.3))
    ivs = successful_intervals(F, ok)
    assert len(ivs) == 2
    assert ivs[0].low > 1.5 and ivs[1].high < 0.3
    assert best_window(ivs) is ivs[0]


def test_gap_across_two_zero_merges_wrapping_runs():
    ok = (F > 1.6) | (F < 0.3)
    just_below_two = np.argsort(np.abs(F - 1.999))[:1]
    ok[just_below_two] = False
    iv = _one(successful_intervals(F, ok))
    assert iv.wraps and iv.n_samples == iv.n_success + 1


def test_degenerate_and_bad_inputs():
    assert successful_intervals(F, np.zeros(F.size, bool)) == []
    every = _one(successful_intervals(F, np.ones(F.size, bool)))
    assert every.success_fraction == 1.0 and every.n_success == F.size
    with pytest.raises(ValueError, match="allowed range is \\[0, 2\\]"):
        successful_intervals(np.array([0.5, 2.5]), np.array([True, True]))
    with pytest.raises(ValueError, match="shape"):
        successful_intervals(F, np.ones(3, bool))
    assert best_window([]) is None
    low = FInterval(0.1, 0.2, False, 0.5, 10, 20)
    assert best_window([low]) is low  # none reaches 0.9: highest fraction


def test_real_map_walk_to_trot_switch_finds_the_paper_window():
    """Fig. "difficulties-in-transitions"(e): Switch walk->trot succeeds near F in [1.52, 1.70]."""
    m = outcome_map("walk", "trot", "switch", n_commands=80, settle_s=5.0, after_s=3.0)
    assert m.n_trials == 80 and len(m.outcome) == 80
    assert 0.2 < m.success_rate < 0.7  # Switch alone fails often (trot, pace, invalid rhythms)
    assert "pace" in m.counts()
    np.testing.assert_allclose(m.f_at_command, m.f_at_execution)  # no waiting
    paper_lo, paper_hi = PAPER_TRANSITIONS[("walk", "trot")].window
    ivs = m.intervals()
    hits = [iv for iv in ivs if not iv.wraps and iv.low < paper_hi and iv.high > paper_lo]
    assert hits, ivs
    assert abs(hits[0].low - paper_lo) < 0.08 and abs(hits[0].high - paper_hi) < 0.08
    assert hits[0].success_fraction >= 0.9


def test_success_table_reuses_runs_and_finds_windows():
    pairs = [("trot", "walk"), ("walk", "pace")]
    table = success_table(n_trials=16, pairs=pairs, settle_s=5.0, after_s=3.0)
    assert len(table.entries) == 6
    switch_pair = table.entry("trot", "walk", "paper")
    assert switch_pair.strategy == "switch"
    assert table.entry("trot", "walk", "switch").n_success == switch_pair.n_success  # same run
    wait = table.entry("walk", "pace", "paper")
    assert wait.strategy == "wait_switch" and wait.window == PAPER_TRANSITIONS[("walk", "pace")].window
    found = table.entry("walk", "pace", "found")
    assert table.settings["found_windows"]["walk->pace"] is not None
    assert found.window is not None and found.window != wait.window
    m = table.matrix("paper")
    assert np.isnan(m[1, 1]) and m[1, 0] == switch_pair.rate
    assert set(table.to_dict()["matrices"]) == {"paper", "switch", "found"}


def test_stack_params_concatenates_trials():
    p = stack_params([gait_params("walk"), gait_params("pronk", 2)])
    assert p.n_trials == 3 and p.drive[0, 0] == 40 and p.drive[2, 0] == 65


def test_perturbation_test_on_bound_keeps_phase_relations_and_is_seeded():
    run = perturbation_test(["bound"], seed=3, end_s=19.0)
    r = run.results[0]
    assert r.before.label == "bound" and r.after.label == "bound" and r.kept
    # Seeded: the same seed repeats the run; another seed differs after the random kick at 12 s.
    again = perturbation_test(["bound"], seed=3, end_s=19.0)
    np.testing.assert_array_equal(run.x, again.x)
    other = perturbation_test(["bound"], seed=4, end_s=19.0)
    after = run.t_s > 12.0
    assert np.abs(run.x[after] - other.x[after]).max() > 1e-3
    jump = np.abs(np.diff(run.x[:, 0, :4], axis=0)).max()
    assert jump >= 0.09  # the 0.1 kick at 11 s shows as a step in the samples
    with pytest.raises(ValueError, match="end"):
        perturbation_test(["bound"], end_s=14.0)


def test_gamma_sweep_reproduces_phase_relation_claims():
    """Fig. "phase relation": stable walk at gamma = -0.6, none at -0.01 and -0.53."""
    gammas = [-0.01, -0.1, -0.53, -0.6]
    sweep = gamma_sweep(gammas, duration_s=20.0, analyse_s=5.0)
    stable = dict(zip(gammas, sweep.stable))
    shift = dict(zip(gammas, sweep.shift_5))
    for g in GAMMA_SWEEP_CLAIM.unstable_gammas:
        assert not stable[g], (g, sweep.to_dict())
    assert stable[-0.6] and stable[-0.1]
    lo, hi = GAMMA_SWEEP_CLAIM.stable_phase_range
    assert lo - 0.03 <= shift[-0.6] <= hi and lo <= shift[-0.1] <= hi + 0.03
    np.testing.assert_allclose(sweep.shift_5, (1.0 - sweep.lag_5_behind_1) % 1.0)
    assert sweep.hip_label[3] == "walk"
    with pytest.raises(ValueError, match="gamma"):
        gamma_sweep([-3.0])
