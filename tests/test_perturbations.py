"""cpg.transitions.perturbations: the hand-given perturbations of Fig. "5gaits and perturbations"(f)."""

import numpy as np
import pytest

from cpg.paper.constants import PERTURBATIONS
from cpg.transitions.live import LiveNetwork
from cpg.transitions.perturbations import NOISE_EVERY_S, HipPerturbations


def test_constant_kick_adds_the_paper_value_to_the_hip_neurons_only():
    net = LiveNetwork("walk")
    net.advance(0.5)
    before = np.array(net.stepper.state, float)
    HipPerturbations().start("constant", net)
    after = np.array(net.stepper.state, float)
    assert np.allclose(after[0, 0, :4] - before[0, 0, :4], PERTURBATIONS.constant)
    assert np.array_equal(after[0, 0, 4:], before[0, 0, 4:]) and np.array_equal(after[0, 1:], before[0, 1:])


def test_noise_kicks_every_millisecond_for_the_paper_duration_then_stops():
    net, quiet = LiveNetwork("walk"), LiveNetwork("walk")
    p = HipPerturbations(seed=3)
    p.start("noise_small", net)
    start_s, end_s, amplitude = PERTURBATIONS.noise[1]
    spans = []
    for _ in range(int(round((end_s - start_s) / 0.01)) + 5):
        p.advance(net, lambda span: (spans.append(span), net.advance(span)), 0.01)
        quiet.advance(0.01)
    assert spans[:3] == [NOISE_EVERY_S] * 3  # in 1 ms pieces while the noise runs
    assert spans[-1] == 0.01  # one piece again once it has ended
    assert not np.allclose(net.x, quiet.x)
    with pytest.raises(ValueError, match="perturbation 'kick': allowed are constant, random"):
        p.start("kick", net)
