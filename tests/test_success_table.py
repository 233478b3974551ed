"""cpg.sweeps.success_table: runs reused, windows found (and the face cpg.sweeps re-exports the sweeps)."""

import numpy as np

from cpg.paper.strategies import PAPER_TRANSITIONS
from cpg.model.network import gait_params
from cpg.transitions.runner import TransitionRun
from cpg.model import stack_params
from cpg.sweeps import success_table


def test_success_table_reuses_runs_and_finds_windows():
    pairs = [("trot", "walk"), ("walk", "pace")]
    table = success_table(n_trials=16, pairs=pairs, settle_s=5.0,
                          run=TransitionRun(after_s=3.0, late_after_s=10.0))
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
