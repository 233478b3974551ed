"""The page's views of issue 11 without a browser: the strip plot's data, the probe rows' hash
of the network's parameters, the phase wheel, the symmetry card, the cube's arrows, the lanes."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

from cpg.paper.constants import GAIT_SYMMETRIES, Couplings
from cpg.analysis.d4 import D4, on_both_layers
from cpg.transitions.live import LiveNetwork
from cpg.analysis.symmetry import element_shift, symmetries_from_lags

from app.protocol.live_map import MapProgress, MapRequest
from app.simulation.probes import ProbeLog, network_settings, params_hash


def _progress(f, outcomes, target="trot", params="abc"):
    from cpg.sweeps.outcome_maps import OutcomeMap

    f = np.array(f, float)
    times = np.arange(f.size, dtype=float)
    m = OutcomeMap("walk", target, "wait_switch", (1.52, 1.7), times, times, f, f, list(outcomes), None,
                   np.array([o == target for o in outcomes]), 8.0, 4.0)
    request = MapRequest(None, "walk", target, "wait_switch", (1.52, 1.7), None, "authors", Couplings(), 40.0, params)
    return MapProgress(request, len(f), len(f), m)


def test_strip_data_puts_each_trial_on_its_outcomes_row_and_the_probe_by_its_prediction():
    from app.view.strip_plot import INVALID, OFF, ROWS, probe_points, row_of, strip_data

    progress = _progress([0.2, 0.9, 1.6, float("nan")], ["pace", "(123)(4)", "trot", "trot"])
    probes = [{"source": "walk", "target": "trot", "strategy": "wait_switch", "params_hash": "abc",
               "f_at_command": 0.3, "f_at_execution": 1.58, "early_outcome": "trot"},
              {"source": "walk", "target": "trot", "strategy": "wait_switch", "params_hash": "abc",
               "f_at_command": 0.25, "f_at_execution": None, "early_outcome": "trot"},  # Switch: F at the command
              {"source": "walk", "target": "trot", "strategy": "wait_switch", "params_hash": "other",
               "f_at_command": 1.0, "f_at_execution": 1.0, "early_outcome": "trot"},  # other parameters
              {"source": "walk", "target": "trot", "strategy": "wait_switch", "params_hash": "abc",
               "f_at_command": 1.0, "f_at_execution": 1.0, "early_outcome": None}]  # pending
    points = probe_points(probes, progress)
    assert points == [(1.58, ROWS.index("trot"), True), (0.25, ROWS.index("trot"), False)]  # map: pace at 0.2
    x, *series = strip_data(progress.outcome_map, points, 1.1)
    assert len(series) == len(ROWS) + 3 and np.all(np.diff(x) >= 0)
    y_of = {r: float(len(ROWS) - 1 - k) for k, r in enumerate(ROWS)}
    for row, f in (("pace", 0.2), (INVALID, 0.9), ("trot", 1.6)):
        k = int(np.flatnonzero(np.isclose(x, f) & (series[ROWS.index(row)] > OFF))[0])
        assert series[ROWS.index(row)][k] == y_of[row]
        assert all(s[k] == OFF for j, s in enumerate(series) if j != ROWS.index(row))  # one series per point
    agreed, differs, now = series[len(ROWS)], series[len(ROWS) + 1], series[-1]
    assert x[agreed > OFF] == pytest.approx([1.58]) and x[differs > OFF] == pytest.approx([0.25])
    assert set(x[now != OFF]) == {np.float32(1.1)} and now.max() > len(ROWS)  # a line through the plot
    assert row_of("no data") is None and row_of("(12)(34)") == ROWS.index(INVALID)
    x0, *empty = strip_data(None, [], float("nan"))  # no map, no F yet: two points off the plot
    assert len(x0) == 2 and all(np.all(s == OFF) for s in empty)


def test_a_branch_unstable_early_and_the_target_late_is_on_the_settling_row():
    """With the late check (app.simulation.intervals.LIVE_RUN) a branch "unstable" at the early check and
    the target at the late one is the paper's unstable transition process: the settling row,
    for the map's branches and for a probe alike; unstable at both checks stays "unstable"."""
    from cpg.analysis.classify import UNSTABLE
    from cpg.sweeps.outcome_maps import OutcomeMap

    from app.view.strip_plot import OFF, ROWS, SETTLING_ROW, legend_markdown, probe_points, strip_data

    f = np.array([0.4, 0.8, 1.2])
    times = np.arange(3, dtype=float)
    early, late = [UNSTABLE, UNSTABLE, "walk"], ["walk", UNSTABLE, "walk"]
    m = OutcomeMap("bound", "walk", "power_pair", None, times, times, f, f, early, late,
                   np.array([o == "walk" for o in early]), 8.0, 4.0, 10.0)
    assert m.verdicts == ["settling", "failure", "success"]
    request = MapRequest(None, "bound", "walk", "power_pair", None, None, "authors", Couplings(), 40.0, "abc")
    progress = MapProgress(request, 3, 3, m)
    x, *series = strip_data(m, [], float("nan"))
    for row, fk in ((SETTLING_ROW, 0.4), (UNSTABLE, 0.8), ("walk", 1.2)):
        k = int(np.flatnonzero(np.isclose(x, fk))[0])
        assert series[ROWS.index(row)][k] > OFF
        assert all(s[k] == OFF for j, s in enumerate(series) if j != ROWS.index(row))
    probe = {"source": "bound", "target": "walk", "strategy": "power_pair", "params_hash": "abc",
             "f_at_command": 0.5, "f_at_execution": 0.45, "early_outcome": UNSTABLE, "verdict": "settling"}
    assert probe_points([probe], progress) == [(0.45, ROWS.index(SETTLING_ROW), True)]  # the map: unstable at 0.4
    text = legend_markdown(progress)
    assert "4 s after the switch: unstable 2, walk 1" in text and "10 s after: walk 2, unstable 1" in text


def test_probe_rows_carry_a_hash_that_traces_back_to_their_settings():
    from cpg.transitions.plans import plan_for

    net = LiveNetwork("walk")
    log = ProbeLog()
    plan = plan_for("walk", "trot")
    key = log.command(net, plan, 1.0)
    row = log.rows()[0]
    assert row["key"] == key and re.fullmatch(r"[0-9a-f]{12}", row["params_hash"])
    kept = {k: row[k] for k in ("hip", "knee", "couplings", "network_pulse_curve")}
    assert params_hash(kept) == row["params_hash"] == params_hash(network_settings(net))
    net.set_couplings(Couplings(gamma=-0.3))
    log.command(net, plan, 1.0)
    assert log.rows()[1]["params_hash"] != row["params_hash"]  # another gamma, another hash
    assert "params_hash" in log.to_csv().splitlines()[0].split(",")


def test_phase_wheel_draws_each_hand_at_its_lag():
    from app.view.symmetry_view import HIP_RADIUS, KNEE_RADIUS, WHEEL_PX, phase_wheel_svg

    lags = [0.0, 0.5, 0.75, 0.25, 0.77, 0.27, math.nan, 0.02]
    svg = phase_wheel_svg(lags, GAIT_SYMMETRIES["walk"].lags, "walk")
    h = WHEEL_PX / 2
    hands = re.findall(r'<line class="hand" data-neuron="(\d)" data-lag="([\d.]+)" x1="[\d.]+" y1="[\d.]+" '
                       r'x2="([\d.]+)" y2="([\d.]+)"', svg)
    assert [int(n) for n, *_ in hands] == [1, 2, 3, 4, 5, 6, 8]  # no hand without a lag
    for n, lag, x2, y2 in hands:
        radius = (HIP_RADIUS if int(n) <= 4 else KNEE_RADIUS) * h
        angle = 2 * math.pi * float(lag)  # 0 at the top, clockwise
        assert (float(x2), float(y2)) == pytest.approx((h + radius * math.sin(angle), h - radius * math.cos(angle)),
                                                       abs=0.06)
        assert float(lag) == pytest.approx(lags[int(n) - 1], abs=1e-4)
    ghosts = [float(v) for v in re.findall(r'class="ghost" data-neuron="\d" data-lag="([\d.]+)"', svg)]
    assert ghosts == pytest.approx([0.0, *GAIT_SYMMETRIES["walk"].lags])


def test_symmetry_card_for_walk_and_for_the_measured_trot():
    """Walk keeps Z4(omega); the running trot keeps only Z2(omega^2) by its waveforms
    (docs/reproduction.md), where Table "subgroup" has D2(k, omega^2)."""
    from cpg.model.integrate import simulate
    from cpg.model.network import gait_params, stack_params

    from app.simulation.reading import measured_symmetry
    from app.view.symmetry_view import symmetry_card

    run = simulate(stack_params([gait_params(g) for g in ("walk", "trot")]), 10.0, 1e-4, record_every=20)
    tail = run.t_s >= 7.5
    reports = {g: measured_symmetry(np.column_stack([run.t_s[tail], run.x[tail, k, :]]))
               for k, g in enumerate(("walk", "trot"))}
    text = symmetry_card("walk", reports["walk"])
    assert "(lags of x2, x3, x4: 0.50, 0.75, 0.25; lags and waveforms): H = Z₄(ω), K = 1, H/K = Z₄(ω)" in text
    assert "| ω | (1324) | 1/4 | 1/4 |" in text and "| k | (13)(24) | not in H | not in H |" in text
    text = symmetry_card("trot", reports["trot"])
    assert reports["trot"].H_name == "Z2(omega^2)" and "| k | (13)(24) | not in H | 0 |" in text
    assert "| ω² | (12)(34) | 1/2 | 1/2 |" in text and "Table \"subgroup\" for trot: H = D₂(k, ω²)" in text
    t = np.arange(0.0, 3.0, 2e-3)
    assert measured_symmetry(np.column_stack([t, np.zeros((t.size, 8))])) is None  # no rhythm
    assert "**Measured** (lags of x2, x3, x4: -; lags and waveforms): -" in symmetry_card("walk", None)


def test_element_shift_is_the_shift_h_carries():
    for gait, row in GAIT_SYMMETRIES.items():
        report = symmetries_from_lags(row.lags)
        for e in report.elements:
            theta, err = element_shift(row.lags, e.permutation)
            assert theta == pytest.approx(e.shift) and err == pytest.approx(e.lag_error)
    theta, err = element_shift(GAIT_SYMMETRIES["walk"].lags, D4["k"])
    assert err > 0.2  # k breaks walk at any shift


def test_cube_arrows_go_from_each_neuron_to_its_image():
    from app.view.layout import mapping_arrows, neuron_positions

    pos = neuron_positions()
    images = on_both_layers(D4["k omega"]).images  # (34) on both layers: 3 <-> 4, 7 <-> 8
    segs = mapping_arrows(images)
    assert segs.shape == (4, 2, 3)
    moved = [i for i in range(1, 9) if images[i - 1] != i]
    for (a, b), i in zip(segs, moved):
        d = pos[images[i - 1] - 1] - pos[i - 1]
        assert np.dot(b - a, d) > 0 and np.linalg.norm(np.cross(b - a, d)) < 1e-9  # along i -> sigma(i)
    assert mapping_arrows(on_both_layers(D4["e"]).images).shape == (0, 2, 3)


def test_lanes_mark_crossings_in_their_lane_and_overlay_the_element():
    from app.view.lanes import LANE_FILL, N_LANES, OFF, lane_values
    from cpg.analysis.phases import neuron_phases
    from cpg.analysis.symmetry import element_overlay

    period, lags = 0.25, np.array([0.0, 0.5, 0.75, 0.25, 0.1, 0.6, 0.85, 0.35])  # walk's pattern on both rings
    t = np.arange(0.0, 2.5, 2e-3)
    x = np.exp(6.0 * (np.cos(2 * np.pi * (t[:, None] / period - lags[None, :])) - 1.0))
    phases = neuron_phases(t, x)
    sigma = on_both_layers(D4["omega"])
    overlay = element_overlay(t, x, sigma, 0.25, period)
    values = lane_values(t, x, phases, overlay, 0.25 * period)
    lanes, marks, dashed = values[:N_LANES], values[N_LANES], values[N_LANES + 1:]
    for i, lane in enumerate(lanes):  # lane i between its baseline and LANE_FILL above it
        base = N_LANES - 1 - i
        assert lane.min() == pytest.approx(base) and lane.max() == pytest.approx(base + LANE_FILL)
        inside = dashed[i] > OFF
        assert inside.sum() > 0.8 * t.size
        assert np.abs(dashed[i][inside] - lane[inside]).max() < 0.02  # omega(1/4) holds: on the lane
    assert (marks > OFF).sum() == sum(len(c) for c in phases.crossings_s)
