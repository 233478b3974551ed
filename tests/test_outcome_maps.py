"""cpg.outcome_maps: a real map finds the paper window."""

import numpy as np

from cpg.strategies import PAPER_TRANSITIONS
from cpg.outcome_maps import outcome_map
from cpg.transitions import TransitionRun


def test_real_map_walk_to_trot_switch_finds_the_paper_window():
    """Fig. "difficulties-in-transitions"(e): Switch walk->trot succeeds near F in [1.52, 1.70]."""
    m = outcome_map("walk", "trot", "switch", n_commands=80, settle_s=5.0, run=TransitionRun(after_s=3.0))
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
