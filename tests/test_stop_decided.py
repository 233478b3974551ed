"""Trials that stop when decided (issue 23, item 2; TransitionRun(stop_when_decided=True)) against
running every trial to the late check, on small tables: every trial's labels and execution time."""

import numpy as np
from cpg.paper.strategies import TRANSITION_PAIRS
from cpg.transitions.runner import DECIDED_STATE_TOL, TransitionRun, on_periodic_orbit, run_transitions

PAIRS = list(TRANSITION_PAIRS[::2][:10]) + [("bound", "walk"), ("pronk", "trot")]  # a dozen, both Wait kinds


def test_the_return_map_test_tells_a_cycle_from_a_transient():
    t = np.arange(0.0, 2.0, 1e-4)
    x = np.stack([np.sin(2 * np.pi * 2.3 * t + 0.7 * i) for i in range(8)], axis=1)[:, None, :]
    assert on_periodic_orbit(t, x).tolist() == [True]
    decaying = x * (1.0 + 0.1 * np.exp(-t))[:, None, None]  # still converging at 1e-3 a cycle
    assert on_periodic_orbit(t, decaying).tolist() == [False]
    flat = np.full_like(x, 0.3)  # no oscillation: no returns, not decided
    assert on_periodic_orbit(t, flat).tolist() == [False]
    near = x * (1.0 + 0.1 * DECIDED_STATE_TOL * np.exp(-t))[:, None, None]
    assert on_periodic_orbit(t, near).tolist() == [True]


def test_stopping_decided_trials_keeps_every_label():
    """A dozen pairs x 6 command times: early and late labels and execution times equal, and
    trials did stop (their late reading is their early one), so the equality is not vacuous."""
    times = np.linspace(10.0, 11.0, 6, endpoint=False)
    decided = 0
    for pair in PAIRS:
        full = run_transitions(*pair, times, run=TransitionRun(late_after_s=10.0))
        fast = run_transitions(*pair, times, run=TransitionRun(late_after_s=10.0, stop_when_decided=True))
        assert fast.outcome == full.outcome, pair
        assert fast.late_outcome == full.late_outcome, (pair, fast.late_outcome, full.late_outcome)
        assert np.array_equal(fast.execution_time_s, full.execution_time_s, equal_nan=True)
        decided += sum(a is not None and a is b for a, b in zip(fast.readings, fast.late_readings))
    assert decided > len(PAIRS)
