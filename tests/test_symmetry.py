"""Permutations, D4, the network's automorphisms and the gaits' spatiotemporal symmetries."""
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from cpg.paper.constants import GAIT_NAMES, GAIT_SYMMETRIES, Couplings
from cpg.model.integrate import simulate
from cpg.model.network import coupling_weights, gait_params
from cpg.model.network import stack_params
from cpg.analysis.automorphisms import (
    EIGHT_GENERATORS,
    LAYER_SWAP_D4,
    eight_neuron_group,
    graph_automorphisms,
    is_automorphism,
    network_automorphisms,
)
from cpg.analysis.d4 import D4, D4_NAMES, SUBGROUPS_OF_D4, d4_name, subgroup_name
from cpg.analysis.groups import Permutation, generate_group
from cpg.analysis.symmetry import report_as_dict, spatiotemporal_symmetries, symmetries_from_lags

# ---------------------------------------------------------------------------
# Permutations and groups


def test_appendix_b_omega_and_its_square():
    omega = Permutation.from_cycles("(1324)")
    assert [omega(i) for i in (1, 3, 2, 4)] == [3, 2, 4, 1]  # eq. (permutation omega)
    square = omega * omega
    assert [square(i) for i in (1, 3, 2, 4)] == [2, 4, 1, 3]  # eq. (permutation omega twice)
    assert square.cycles() == "(12)(34)"


def test_composition_applies_the_right_factor_first():
    s1 = Permutation.from_cycles("(12)", 3)
    s2 = Permutation.from_cycles("(23)", 3)
    assert (s1 * s2)(2) == s1(s2(2)) == 3
    assert (s1 * s2) != (s2 * s1)


def test_d4_elements_and_orders():
    group = generate_group([D4["omega"], D4["k"]])
    assert len(group) == 8 and group == frozenset(D4.values())
    orders = {name: D4[name].order() for name in D4_NAMES}
    assert orders == {
        "e": 1, "omega": 4, "omega^2": 2, "omega^3": 4,
        "k": 2, "k omega": 2, "k omega^2": 2, "k omega^3": 2,
    }
    assert D4["k omega"] == D4["k"] * D4["omega"]
    assert D4["k omega^2"].cycles() == "(14)(23)"  # pace: 1 with 4, 2 with 3
    assert D4["omega^2"].cycles() == "(12)(34)"  # bound: hinds together, fronts together
    assert len(SUBGROUPS_OF_D4) == 10
    for name, sub in SUBGROUPS_OF_D4.items():
        assert generate_group(sub) == sub and subgroup_name(sub) == name
    assert d4_name(Permutation.from_cycles("(1423)")) == "omega^3"


def test_eight_neuron_generators_and_generator_difference():
    omega, kappa, lam = (EIGHT_GENERATORS[n] for n in ("omega", "kappa", "lambda"))
    # eq. (generator difference): kappa = lambda . (13)(24)(57)(68), composed as eq. (group operation)
    assert lam * LAYER_SWAP_D4 == kappa
    assert LAYER_SWAP_D4 * lam == kappa  # the two factors commute
    assert kappa.cycles() == "(17)(28)(35)(46)"
    assert omega.order() == 4 and kappa.order() == 2 and lam.order() == 2
    assert len(eight_neuron_group()) == 16


perm4 = st.permutations([1, 2, 3, 4]).map(lambda p: Permutation(tuple(p)))
perm8 = st.permutations(list(range(1, 9))).map(lambda p: Permutation(tuple(p)))


@settings(max_examples=200, deadline=None)
@given(p=st.one_of(perm4, perm8, st.permutations(list(range(1, 12))).map(lambda p: Permutation(tuple(p)))))
def test_cycle_notation_round_trip(p):
    text = p.cycles()
    assert Permutation.from_cycles(text, p.degree) == p
    assert p * p.inverse() == Permutation.identity(p.degree)
    assert p ** p.order() == Permutation.identity(p.degree)
    assert all(p ** k != Permutation.identity(p.degree) for k in range(1, p.order()))


GROUPS = {
    "D4": frozenset(D4.values()),
    "eight": eight_neuron_group(),
    "Z4(omega) on 8": generate_group([EIGHT_GENERATORS["omega"]]),
}


@settings(max_examples=200, deadline=None)
@given(name=st.sampled_from(sorted(GROUPS)), data=st.data())
def test_group_axioms(name, data):
    group = sorted(GROUPS[name])
    a, b, c = (data.draw(st.sampled_from(group)) for _ in range(3))
    e = Permutation.identity(a.degree)
    assert a * b in GROUPS[name]  # closure
    assert (a * b) * c == a * (b * c)  # associativity
    assert a * e == a == e * a  # identity
    assert a.inverse() in GROUPS[name] and a * a.inverse() == e == a.inverse() * a  # inverses
    assert (a * b).inverse() == b.inverse() * a.inverse()


def test_bad_permutations_name_the_value():
    with pytest.raises(ValueError, match="appears twice"):
        Permutation.from_cycles("(121)")
    with pytest.raises(ValueError, match="exceeds degree 4"):
        Permutation.from_cycles("(15)", 4)
    with pytest.raises(ValueError, match="rearrangement"):
        Permutation((1, 1, 2))
    with pytest.raises(ValueError, match="expected"):
        Permutation.from_cycles("1324")
    with pytest.raises(ValueError, match="not an element of D4"):
        d4_name(Permutation.from_cycles("(123)", 4))


# ---------------------------------------------------------------------------
# The coupling graph


def test_paper_couplings_keep_only_z4_omega():
    report = network_automorphisms(coupling_weights(Couplings()))  # gamma = -0.6, delta = -0.1
    assert dict(report.generators) == {"omega": True, "kappa": False, "lambda": False}
    assert report.name == "Z4(omega)" and len(report.elements) == 4
    assert report.full == report.elements  # nothing outside <omega, kappa, lambda> either


def test_equal_couplings_add_kappa_but_never_lambda():
    report = network_automorphisms(coupling_weights(Couplings(-0.15, -0.15, -0.3, -0.3)))
    assert report.generators["omega"] and report.generators["kappa"]
    # lambda swaps the layers but the two rings turn in opposite directions (1->3, yet 7->5)
    assert not report.generators["lambda"]
    assert report.elements == generate_group([EIGHT_GENERATORS["omega"], EIGHT_GENERATORS["kappa"]])
    assert len(report.elements) == 8 and report.full == report.elements
    # alpha != beta breaks kappa again
    assert not network_automorphisms(coupling_weights(Couplings(-0.15, -0.2, -0.3, -0.3))).generators["kappa"]


@settings(max_examples=30, deadline=None)
@given(
    c=st.tuples(*[st.floats(-1.0, 1.0).filter(lambda v: abs(v) > 1e-3)] * 4),
)
def test_omega_preserves_every_coupling_choice(c):
    w = coupling_weights(Couplings(*c))
    assert is_automorphism(EIGHT_GENERATORS["omega"], w)
    alpha, beta, gamma, delta = c
    assert is_automorphism(EIGHT_GENERATORS["kappa"], w) == (alpha == beta and gamma == delta)
    assert not is_automorphism(EIGHT_GENERATORS["lambda"], w)


def test_undirected_d4_ring_has_d4_automorphisms():
    """The four-neuron two-way ring of Fig. "4neuron"(c): exactly D4."""
    w = np.zeros((4, 4))
    for a, b in ((1, 3), (3, 2), (2, 4), (4, 1)):
        w[a - 1, b - 1] = w[b - 1, a - 1] = 1.0
    assert graph_automorphisms(w) == frozenset(D4.values())
    one_way = np.zeros((4, 4))
    for a, b in ((1, 3), (3, 2), (2, 4), (4, 1)):
        one_way[a - 1, b - 1] = 1.0
    assert graph_automorphisms(one_way) == SUBGROUPS_OF_D4["Z4(omega)"]  # Fig. "4neuron"(b)


# ---------------------------------------------------------------------------
# Spatiotemporal symmetries


@pytest.mark.parametrize("gait", ["walk", "trot", "pace", "pronk"])
def test_ideal_patterns_have_the_paper_symmetries(gait):
    row = GAIT_SYMMETRIES[gait]
    report = symmetries_from_lags(row.lags)
    assert report.H_name == row.H
    assert report.K_name == row.K
    assert report.H_over_K_short == row.H_over_K
    assert report.cyclic


def test_ideal_bound_has_more_symmetry_than_table_subgroup():
    """x1 = x2 and x3 = x4 make (12) and (34) spatial symmetries too: H = D4, K = D2(k omega, omega^2).

    The paper's pair (D2(k, omega^2), Z2(omega^2)) is contained in it with the same
    quotient Z2 generated by a shift of 1/2.
    """
    row = GAIT_SYMMETRIES["bound"]
    report = symmetries_from_lags(row.lags)
    assert report.H_name == "D4(k, omega)" and report.K_name == "D2(k omega, omega^2)"
    assert SUBGROUPS_OF_D4[row.H] <= report.H and SUBGROUPS_OF_D4[row.K] <= report.K
    assert report.H_over_K == "Z2(omega(1/2))"
    assert {c.shift for c in report.cosets} == {0.0, 0.5}
    shifts = {e.name: e.shift for e in report.elements}
    assert shifts["k"] == 0.5 and shifts["omega^2"] == 0.0  # the paper's H/K = Z2(k(1/2))


def test_quotients_carry_the_paper_phase_shifts():
    expected = {
        "walk": "Z4(omega(1/4))",
        "trot": "Z2(omega^2(1/2))",
        "pace": "Z2(k(1/2))",
        "pronk": "1",
    }
    for gait, name in expected.items():
        assert symmetries_from_lags(GAIT_SYMMETRIES[gait].lags).H_over_K == name
    cosets = symmetries_from_lags(GAIT_SYMMETRIES["walk"].lags).cosets
    assert [c.representative for c in cosets] == ["e", "omega", "omega^2", "omega^3"]
    assert [c.shift for c in cosets] == [0.0, 0.25, 0.5, 0.75]


@settings(max_examples=100, deadline=None)
@given(lags=st.tuples(*[st.floats(0.0, 1.0, exclude_max=True)] * 3), tolerance=st.sampled_from([0.02, 0.05]))
def test_any_pattern_gives_subgroups_and_a_cyclic_quotient(lags, tolerance):
    report = symmetries_from_lags(lags, tolerance)
    assert report.H <= frozenset(D4.values())
    assert D4["e"] in report.K and report.K <= report.H
    # With exact arithmetic H is a group; with a tolerance it is checked, not assumed.
    if report.H_name in SUBGROUPS_OF_D4 and report.K_name in SUBGROUPS_OF_D4:
        assert report.cyclic
        assert len(report.cosets) * len(report.K) == len(report.H)


def ideal_trace(lags, period_s=0.23, n_cycles=9):
    """Burst-like synthetic hip signals x_i(t) = w(t / T - lag_i) sampled at 1 ms."""
    t = np.arange(0.0, n_cycles * period_s, 1e-3)
    shifts = np.concatenate([[0.0], lags])
    return t, np.exp(6.0 * (np.cos(2 * np.pi * (t[:, None] / period_s - shifts[None, :])) - 1.0))


@pytest.mark.parametrize("gait", list(GAIT_NAMES))
def test_ideal_traces_have_the_symmetries_of_their_lags(gait):
    row = GAIT_SYMMETRIES[gait]
    report = spatiotemporal_symmetries(*ideal_trace(np.array(row.lags)))
    ideal = symmetries_from_lags(row.lags)
    assert (report.H, report.K, report.H_over_K) == (ideal.H, ideal.K, ideal.H_over_K)
    if gait != "bound":  # see test_ideal_bound_has_more_symmetry_than_table_subgroup
        assert (report.H_name, report.K_name, report.H_over_K_short) == (row.H, row.K, row.H_over_K)
    assert all(e.waveform_error < 0.01 for e in report.elements)


def test_waveform_check_rejects_equal_timing_with_different_shape():
    t, x = ideal_trace(np.array(GAIT_SYMMETRIES["trot"].lags))
    x[:, 2] = x[:, 2] ** 3  # neuron 3 crosses at nearly the same phase but bursts narrower
    with_shape = spatiotemporal_symmetries(t, x)
    lags_only = spatiotemporal_symmetries(t, x, waveform_tolerance=None)
    assert D4["k"] in lags_only.K and D4["k"] not in with_shape.H


@pytest.fixture(scope="module")
def five_traces():
    run = simulate(stack_params([gait_params(g) for g in GAIT_NAMES]), 10.0, 1e-4, record_every=10)
    tail = run.t_s >= 8.0 - 1e-9
    return {g: (run.t_s[tail], run.x[tail, k, :4]) for k, g in enumerate(GAIT_NAMES)}


def test_measured_walk_and_pronk_match_table_subgroup(five_traces):
    for gait in ("walk", "pronk"):
        row = GAIT_SYMMETRIES[gait]
        report = spatiotemporal_symmetries(*five_traces[gait])
        assert (report.H_name, report.K_name, report.H_over_K_short) == (row.H, row.K, row.H_over_K)
    walk = spatiotemporal_symmetries(*five_traces["walk"])
    assert walk.H_over_K == "Z4(omega(1/4))"
    assert all(e.waveform_error < 0.05 for e in walk.elements)


def test_measured_bound_has_the_ideal_bound_symmetry(five_traces):
    report = spatiotemporal_symmetries(*five_traces["bound"])
    ideal = symmetries_from_lags(GAIT_SYMMETRIES["bound"].lags)
    assert report.H == ideal.H and report.K == ideal.K
    assert SUBGROUPS_OF_D4[GAIT_SYMMETRIES["bound"].H] <= report.H


@pytest.mark.parametrize("gait", ["trot", "pace"])
def test_measured_trot_and_pace_keep_only_omega_squared(five_traces, gait):
    """Off-template lags (trot 0.5, 0.95, 0.45; pace 0.5, 0.60, 0.10): only x2 = x1 + 1/2 and
    x4 = x3 + 1/2 hold, the relations Z4 = <omega> of the network forces; the phase of x3 is free."""
    report = spatiotemporal_symmetries(*five_traces[gait])
    assert report.H_name == "Z2(omega^2)" and report.K_name == "1"
    assert report.H_over_K == "Z2(omega^2(1/2))"
    summary = report_as_dict(report)
    assert summary["H"] == "Z2(omega^2)" and len(summary["elements"]) == 2


def test_symmetry_of_a_trace_needs_a_stable_rhythm():
    t = np.arange(0.0, 2.0, 1e-3)
    with pytest.raises(ValueError, match="no rhythm"):
        spatiotemporal_symmetries(t, np.zeros((t.size, 4)))
    with pytest.raises(ValueError, match="x_hip of shape"):
        spatiotemporal_symmetries(t, np.zeros((t.size, 3)))
    with pytest.raises(ValueError, match="tolerance"):
        symmetries_from_lags((0.5, 0.0, 0.5), tolerance=0.3)
    with pytest.raises(ValueError, match="lags"):
        symmetries_from_lags((0.5, 0.0))


def test_describe_gait_puts_paper_beside_measured():
    from cpg.edge.reports import describe_gait

    text, data = describe_gait("pace", dt_s=1e-4)
    assert "Table 'subgroup' H = D2(k, omega^2)" in text
    assert data["paper"]["K"] == "Z2(k omega^2)"
    assert data["template"]["K"] == "Z2(k omega^2)"
    assert data["measured"]["H"] == "Z2(omega^2)"
    assert data["automorphisms"] == {
        "name": "Z4(omega)", "generators": {"omega": True, "kappa": False, "lambda": False}, "order": 4,
    }
    with pytest.raises(ValueError, match="gait 'amble'"):
        describe_gait("amble")
