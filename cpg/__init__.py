"""The eight-neuron CPG of Liu et al. as a pure numerical library.

Subpackages, bottom up (each one's ``__init__`` is its face; import from the faces):

* :mod:`cpg.paper` -- every number of the paper, one home each (Tables 1-4, Appendix C, S.1-S.4).
* :mod:`cpg.model` -- the vector field (eqs. stein model, driving signals), the Power Pair
  pulse, RK4 (numpy reference and the compiled batched kernel), one trial streamed.
* :mod:`cpg.analysis` -- the gait classifier, neuron phases, H, K and H/K of a gait.
* :mod:`cpg.transitions` -- F(x1), the plans and schedules of the four strategies, outcomes,
  the batched and single-trace runners, the live network with its transitions.
* :mod:`cpg.sweeps` -- the paper's figures and tables: windows, outcome maps, the success
  table, experiments, studies, and the task of a batch.
* :mod:`cpg.edge` -- the only part that does I/O: command lines, files, the executor, the store.

This face re-exports what a first script needs (:data:`__all__`).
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
