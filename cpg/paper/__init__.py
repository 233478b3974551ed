"""Every number of the paper, one home each (the network's and the gaits' in :mod:`.constants`:
Tables 1-4, the cube, Table "subgroup", the perturbations; the transitions' in :mod:`.strategies`:
S.1-S.4 and Appendix C's pulses and windows), as frozen, validated records."""

from __future__ import annotations

from .constants import (
    BOTTOM_RING, Couplings, DEFAULT_DT_S, GAITS, GAIT_NAMES, GAIT_SYMMETRIES, GAMMA_SWEEP_CLAIM,
    HIP_NEURONS, LAYER_LIMITS, LEG_OF_PAIR, LayerDrive, NETWORK_SETTINGS, PERTURBATIONS,
    TOP_RING, VERTICAL_PAIRS, check_choice, check_covers, check_gait, check_network_setting, shown,
    initial_state,
)
from .strategies import (
    CHECK_SPAN_S, COMMAND_START_S, DEFAULT_PULSE_CURVE, EARLY_CHECK_S, LATE_CHECK_S,
    DEFAULT_STRATEGY, NO_WAIT_STRATEGY_NAMES, PAPER_TRANSITIONS, PULSE_CURVES, PULSE_LIMITS,
    PowerPairPulse, STRATEGIES, STRATEGY_NAMES, Strategy, TRANSITION_PAIRS, TransitionPlan,
    check_pulse_curve, check_strategy, paper_plan,
)

__all__ = [
    "BOTTOM_RING", "CHECK_SPAN_S", "COMMAND_START_S", "Couplings", "DEFAULT_DT_S",
    "DEFAULT_PULSE_CURVE", "EARLY_CHECK_S", "GAITS", "GAIT_NAMES", "GAIT_SYMMETRIES",
    "GAMMA_SWEEP_CLAIM", "HIP_NEURONS", "LATE_CHECK_S", "LAYER_LIMITS", "LEG_OF_PAIR",
    "LayerDrive", "NETWORK_SETTINGS", "PAPER_TRANSITIONS", "PERTURBATIONS", "PULSE_CURVES",
    "PULSE_LIMITS", "PowerPairPulse", "STRATEGIES", "STRATEGY_NAMES", "Strategy",
    "DEFAULT_STRATEGY", "NO_WAIT_STRATEGY_NAMES", "TOP_RING", "TRANSITION_PAIRS",
    "TransitionPlan", "VERTICAL_PAIRS", "check_choice", "check_covers", "check_gait", "check_network_setting",
    "check_pulse_curve", "check_strategy", "initial_state", "paper_plan", "shown",
]
