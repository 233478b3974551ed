"""cpg.sweeps.studies: grid axes, the MLR parameters per gait and layer, and their effect on the runs."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from cpg.paper.constants import GAITS, LAYER_LIMITS
from cpg.sweeps.studies import MLR_AXES, MLR_FIELDS, grid_points, parse_axis, point_gaits
from cpg.transitions.runner import TransitionRun, run_transitions


def test_mlr_axes_name_every_parameter_of_both_layers_of_both_gaits():
    assert len(MLR_AXES) == 2 * 2 * 4
    fields = {(side, layer, field) for side, layer, field in MLR_AXES.values()}
    assert fields == {(s, l, f) for s in ("source", "target") for l in ("hip", "knee") for f in MLR_FIELDS.values()}
    assert MLR_AXES["target_f_h"] == ("target", "hip", "drive")
    assert MLR_AXES["source_k2_k"] == ("source", "knee", "sine_rad_per_s")


@settings(max_examples=40, deadline=None)
@given(name=st.sampled_from(sorted(MLR_AXES)), value=st.floats(-1e3, 1e3, allow_nan=False))
def test_an_mlr_axis_accepts_its_range_and_names_it_otherwise(name, value):
    lo, hi = LAYER_LIMITS[MLR_AXES[name][2]]
    if lo <= value <= hi:
        assert parse_axis(f"{name}={value!r}").values == (value,)
    else:
        with pytest.raises(ValueError, match=rf"grid {name} = .*: allowed range is \[{lo:g}, {hi:g}\]"):
            parse_axis(f"{name}={value!r}")


def test_point_gaits_edit_only_the_named_layer_and_gait():
    (point,) = grid_points([parse_axis("target_f_h=45"), parse_axis("source_k1_k=0.05")])
    gaits = point_gaits("walk", "trot", point)
    assert gaits["target_gait"] == replace(GAITS["trot"], hip=replace(GAITS["trot"].hip, drive=45.0))
    assert gaits["source_gait"] == replace(GAITS["walk"], knee=replace(GAITS["walk"].knee, sine_gain=0.05))
    assert point_gaits("walk", "trot", {"gamma": -0.5}) == {"source_gait": None, "target_gait": None}


def test_the_tables_own_values_as_an_mlr_point_give_the_tables_runs_bit_for_bit():
    """A grid point holding Table "gait parameter"'s values runs exactly as no point; another
    value changes the run (the axis reaches the integration)."""
    times = np.linspace(5.0, 5.5, 4)
    base = run_transitions("walk", "trot", times, run=TransitionRun(after_s=1.0))
    same = run_transitions("walk", "trot", times, run=TransitionRun(
        after_s=1.0, **point_gaits("walk", "trot", {"target_f_h": 41.0, "source_a_k": 10.0})))
    assert same.outcome == base.outcome
    np.testing.assert_array_equal(same.f_at_execution, base.f_at_execution)
    assert [r.lags for r in same.readings] == [r.lags for r in base.readings]
    moved = run_transitions("walk", "trot", times, run=TransitionRun(
        after_s=1.0, **point_gaits("walk", "trot", {"source_f_h": 60.0})))
    assert not np.array_equal(moved.f_at_command, base.f_at_command)  # the source ran otherwise
    base4 = run_transitions("walk", "trot", times)
    target = run_transitions("walk", "trot", times, run=TransitionRun(
        **point_gaits("walk", "trot", {"target_f_h": 60.0})))
    np.testing.assert_array_equal(target.f_at_command, base4.f_at_command)  # the same source run ...
    assert base4.outcome == ["trot"] * 4 and target.outcome == ["no rhythm"] * 4  # ... another target
    with pytest.raises(ValueError, match="source_gait 'walk': give a cpg.paper.constants.GaitParams or None"):
        TransitionRun(source_gait="walk")
