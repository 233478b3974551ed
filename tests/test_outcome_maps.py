"""cpg.sweeps.outcome_maps: a real map finds the paper window."""

import numpy as np

from cpg.paper.strategies import PAPER_TRANSITIONS
from cpg.sweeps.outcome_maps import MapGrid, outcome_map
from cpg.transitions.plans import plan_for
from cpg.transitions.runner import TransitionRun


def test_real_map_walk_to_trot_switch_finds_the_paper_window():
    """Fig. "difficulties-in-transitions"(e): Switch walk->trot succeeds near F in [1.52, 1.70]."""
    m = outcome_map(plan_for("walk", "trot", "switch"), MapGrid(80, None, 5.0), TransitionRun(after_s=3.0))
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


def test_outcome_at_reads_the_nearest_command_on_the_circle_of_f():
    """F(x1) = 2 is F = 0: a command at F = 1.98 is nearest the trial at F = 0.01, not 1.5."""
    import numpy as np

    from cpg.sweeps.outcome_maps import OutcomeMap

    f = np.array([0.01, 0.9, 1.5, np.nan])
    m = OutcomeMap("walk", "trot", "switch", None, np.arange(4.0), np.arange(4.0), f, f,
                   ["trot", "pace", "bound", "never"], None, np.array([True, False, False, False]), 8.0, 4.0)
    assert m.outcome_at(1.98) == "trot" and m.outcome_at(1.6) == "bound" and m.outcome_at(0.8) == "pace"
    assert m.outcome_at(float("nan")) is None
    assert [m.nearest_trial(f) for f in (1.98, 1.6, 0.8, float("nan"))] == [0, 2, 1, None]  # never the NaN trial


def test_a_map_grid_names_its_bad_value():
    """MapGrid: one line per bad value, naming it; the times of a good grid start after the settle."""
    import pytest

    for kwargs, word in (({"n_commands": 0}, "n_commands = 0"), ({"n_commands": 2.5}, "n_commands = 2.5"),
                         ({"span_s": -1.0}, "span = -1.0"), ({"settle_s": float("nan")}, "settle = nan")):
        with pytest.raises(ValueError, match=word):
            MapGrid(**kwargs)
    times = MapGrid(4, 2.0, 5.0).times("walk")
    assert times.size == 4 and times[0] >= 5.0 and times[-1] < 7.0
