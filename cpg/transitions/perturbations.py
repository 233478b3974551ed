"""The perturbations of Fig. "5gaits and perturbations"(f), applied by hand to a running
:class:`cpg.transitions.live.LiveNetwork` (the dashboard's "Perturb hip neurons"): a constant or a
random kick of x1..x4 at once, or a noise, a fresh uniform kick every
:data:`NOISE_EVERY_S` for as long as the paper's noise lasts. Pure numerics: the caller
passes the function that advances its simulation.
"""

from __future__ import annotations

from typing import Callable

import numpy as np

from ..paper.constants import PERTURBATIONS
from .live import LiveNetwork

PERTURBATION_KINDS = ("constant", "random", "noise_large", "noise_small")
"""constant: PERTURBATIONS.constant; random: one draw of PERTURBATIONS.random_amplitude;
noise_large / noise_small: the first / second noise of PERTURBATIONS.noise."""
NOISE_EVERY_S = 0.001
"""A running noise draws a new kick this often."""


class HipPerturbations:
    """Perturbations given while a network runs; draws from one seeded generator."""

    def __init__(self, seed: int = 0):
        self._rng = np.random.default_rng(seed)
        self._noise: list[tuple[float, float]] = []  # (end_t_s, amplitude) of the running noises

    def start(self, kind: str, network: LiveNetwork) -> None:
        """Kick now (constant, random) or start a noise at the network's time."""
        if kind == "constant":
            network.kick_hip(PERTURBATIONS.constant)
        elif kind == "random":
            a = PERTURBATIONS.random_amplitude
            network.kick_hip(self._rng.uniform(-a, a, 4))
        elif kind in ("noise_large", "noise_small"):
            start_s, end_s, amplitude = PERTURBATIONS.noise[0 if kind == "noise_large" else 1]
            self._noise.append((network.t_s + (end_s - start_s), amplitude))
        else:
            raise ValueError(f"perturbation {kind!r}: allowed are {', '.join(PERTURBATION_KINDS)}")

    def clear(self) -> None:
        """Stop every running noise (a reset)."""
        self._noise.clear()

    def advance(self, network: LiveNetwork, advance: Callable[[float], None], span_s: float) -> None:
        """``advance(span_s)`` of the simulation driving ``network``; while a noise runs, in
        NOISE_EVERY_S pieces, each after a uniform kick of x1..x4 at the largest amplitude running."""
        if not self._noise:
            advance(span_s)
            return
        for _ in range(int(round(span_s / NOISE_EVERY_S))):
            amplitude = max(a for _, a in self._noise)
            network.kick_hip(self._rng.uniform(-amplitude, amplitude, 4))
            advance(NOISE_EVERY_S)
        self._noise = [(end, a) for end, a in self._noise if end > network.t_s]
