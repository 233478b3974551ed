"""cpg.sweeps.windows: successful intervals of F(x1) on the circle [0, 2)."""

import numpy as np
import pytest

from cpg.sweeps.windows import FInterval, best_window, successful_intervals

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
