"""Outcome maps refined at their edges (issue 23, item 3) against the full computation.

The claim checked: the commands the refined map computes have the full map's outcomes, and a
command it fills is wrong only inside a run of equal outcomes of the full map shorter than the
stride (an island the coarse pass can step over); where every run is at least ``stride``
commands long the refined map is the full map. (Each window of ``stride`` consecutive commands
holds a coarse command, so two neighbouring coarse commands enclose at most one change of
outcome, which the bisection finds.)
"""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from cpg.paper.strategies import PAPER_TRANSITIONS
from cpg.sweeps.outcome_maps import MapGrid, filled, map_plan, outcome_map, plan_without_wait, refine, refined_rows
from cpg.transitions.runner import TransitionRun

RUN = TransitionRun(late_after_s=6.0)


def short_runs(outcomes: list, stride: int) -> set[int]:
    """Indices lying in a run of equal outcomes shorter than ``stride``."""
    out, start = set(), 0
    for i in range(1, len(outcomes) + 1):
        if i == len(outcomes) or outcomes[i] != outcomes[start]:
            if i - start < stride:
                out.update(range(start, i))
            start = i
    return out


@settings(max_examples=200, deadline=None)
@given(st.lists(st.sampled_from("abc"), min_size=1, max_size=80), st.integers(1, 12))
def test_refine_misses_only_islands_shorter_than_the_stride(outcomes, stride):
    asked = []

    def lookup(indices):
        asked.extend(indices)
        return [outcomes[i] for i in indices]

    computed = refine(len(outcomes), stride, lookup)
    assert len(asked) == len(set(asked)) == len(computed)  # nothing computed twice
    assert all(computed[i] == outcomes[i] for i in computed)
    wrong = {i for i, o in enumerate(filled(len(outcomes), computed)) if o != outcomes[i]}
    assert wrong <= short_runs(outcomes, stride)
    if stride == 1:
        assert len(computed) == len(outcomes)


@pytest.mark.parametrize("pair, n, span_s, stride", [(("walk", "trot"), 48, 0.25, 4), (("bound", "trot"), 41, 0.2, 4)])
def test_refined_map_against_the_full_map(pair, n, span_s, stride):
    """A Wait pair's map without its wait (what cpg windows draws), on a fine grid (an edge every
    few commands): the refined map against the full one as the claim above says."""
    source, target = pair
    plan = plan_without_wait(source, target, PAPER_TRANSITIONS[pair].strategy, PAPER_TRANSITIONS[pair].pulse)
    grid = MapGrid(n, span_s)
    full = outcome_map(plan, grid, RUN, chunk=16)
    rows = refined_rows(plan, grid.times(source), RUN, grid.settle_s, stride, chunk=16)
    refined = outcome_map(plan, grid, RUN, chunk=16, stride=stride)
    assert [r["early_outcome"] for r in rows] == refined.outcome
    assert len(set(full.outcome)) > 1  # the map has edges to find
    full_o = list(zip(full.outcome, full.late_outcome))
    ref_o = list(zip(refined.outcome, refined.late_outcome))
    computed = [i for i, r in enumerate(rows) if "filled_from_s" not in r]
    assert len(computed) < n  # the refinement left trials out
    assert all(ref_o[i] == full_o[i] for i in computed)
    assert {i for i in range(n) if ref_o[i] != full_o[i]} <= short_runs(full_o, stride)
    if not short_runs(full_o, stride):
        assert ref_o == full_o
    assert np.array_equal(refined.command_times_s, full.command_times_s)
    assert np.allclose(refined.f_at_command, full.f_at_command, rtol=0, atol=1e-9)
    assert np.allclose(refined.execution_times_s, full.execution_times_s, rtol=0, atol=1e-12, equal_nan=True)


def test_refined_map_with_stride_one_is_the_full_map():
    plan, _ = map_plan("trot", "pace", "switch", MapGrid(12))
    a = outcome_map(plan, MapGrid(12), RUN)
    b = outcome_map(plan, MapGrid(12), RUN, stride=1)
    assert a.outcome == b.outcome and np.array_equal(a.f_at_command, b.f_at_command)
    with pytest.raises(ValueError, match="stride = 0"):
        outcome_map(plan, MapGrid(12), RUN, stride=0)
