"""The eight-neuron CPG of Liu et al. as a pure numerical library.

Layers, bottom up: ``constants`` and ``strategies`` (every number of the paper),
``network`` (the vector field), ``integrate`` (RK4: numpy reference and compiled batched
kernel), ``stream`` and ``live`` (one network advanced span by span, with gait commands),
``classify`` (gait labels from traces), ``plans``, ``outcomes``, ``transitions`` and
``transition_trace`` (the four strategies), ``d4``, ``automorphisms`` and ``symmetry``
(H, K, H/K), ``sweeps`` (the paper's figures and tables). ``cli`` is the command line.
"""

from .analysis.classify import GaitReading, classify, classify_batch
from .paper.constants import (
    GAIT_NAMES,
    GAIT_SYMMETRIES,
    GAITS,
    Couplings,
    GaitParams,
    LayerDrive,
    initial_state,
)
from .paper.strategies import (
    PAPER_TRANSITIONS,
    STRATEGIES,
    STRATEGY_NAMES,
    TRANSITION_PAIRS,
    PowerPairPulse,
    TransitionPlan,
)
from .model.integrate import NonFiniteStateError, integrate, integrate_reference, rk4_step, simulate
from .transitions.live import LiveNetwork
from .model.network import NetworkParams, coupling_weights, gait_params, layer_params, vector_field
from .model.stream import Stepper
from .transitions.plans import f_of_x1, plan_for
from .transitions.runner import run_transitions
from .transitions.trace import run_transition

__all__ = [
    "GAIT_NAMES", "GAIT_SYMMETRIES", "GAITS", "PAPER_TRANSITIONS", "STRATEGIES", "STRATEGY_NAMES",
    "TRANSITION_PAIRS", "Couplings", "GaitParams", "LayerDrive", "PowerPairPulse",
    "TransitionPlan", "initial_state", "NonFiniteStateError", "integrate",
    "integrate_reference", "rk4_step", "simulate", "LiveNetwork", "NetworkParams",
    "coupling_weights", "gait_params", "layer_params", "vector_field", "Stepper",
    "GaitReading", "classify", "classify_batch", "f_of_x1", "plan_for", "run_transition",
    "run_transitions",
]
