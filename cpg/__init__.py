"""The eight-neuron CPG of Liu et al. as a pure numerical library."""
from .constants import GAIT_NAMES, GAITS, PAPER_TRANSITIONS, Couplings, initial_state
from .integrate import NonFiniteStateError, integrate, rk4_step, simulate
from .network import NetworkParams, coupling_weights, gait_params, vector_field
