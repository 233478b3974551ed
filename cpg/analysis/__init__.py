"""Reading a trace: the gait classifier (:mod:`.classify`), every neuron's phase (:mod:`.phases`),
and the symmetry of a gait, H, K and H/K (:mod:`.groups`, :mod:`.d4`, :mod:`.automorphisms`,
:mod:`.symmetry`)."""

from __future__ import annotations

from .classify import ClassifierSettings, NO_RHYTHM, UNSTABLE, classify
from .d4 import D4, D4_NAMES, on_both_layers
from .groups import Permutation
from .phases import NeuronPhases, neuron_phases
from .symmetry import (
    ElementOverlay, SymmetryReport, WAVEFORM_TOLERANCE, element_overlay, element_shift,
    shift_name, spatiotemporal_symmetries, symmetries_from_lags,
)

__all__ = [
    "ClassifierSettings", "D4", "D4_NAMES", "ElementOverlay", "NO_RHYTHM", "NeuronPhases",
    "Permutation", "SymmetryReport", "UNSTABLE", "WAVEFORM_TOLERANCE", "classify",
    "element_overlay", "element_shift", "neuron_phases", "on_both_layers", "shift_name",
    "spatiotemporal_symmetries", "symmetries_from_lags",
]
