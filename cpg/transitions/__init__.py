"""Gait transitions by the paper's four strategies: F(x1) and the plans (:mod:`.plans`), the
early and late checks (:mod:`.outcomes`), the batched and single-trace runners (:mod:`.runner`,
:mod:`.trace`), and the live network that executes them as time passes (:mod:`.live`,
:mod:`.live_schedule`; perturbations by hand in :mod:`.perturbations`)."""

from __future__ import annotations

from .live import LiveNetwork
from .outcomes import label_at, SETTLING, verdict
from .perturbations import HipPerturbations, PERTURBATION_KINDS
from .plans import command_grid, DEFAULT_PULSE, plan_for
from .runner import run_transitions, SourceStart, TransitionRun
from .trace import run_transition

__all__ = [
    "DEFAULT_PULSE", "HipPerturbations", "LiveNetwork", "PERTURBATION_KINDS", "SETTLING",
    "SourceStart", "TransitionRun", "command_grid", "label_at", "plan_for", "run_transition",
    "run_transitions", "verdict",
]
