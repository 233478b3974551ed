"""Gait transitions by the paper's four strategies: F(x1) and the plans (:mod:`.plans`), the
early and late checks (:mod:`.outcomes`), the batched and single-trace runners (:mod:`.runner`,
:mod:`.trace`), and the live network that executes them as time passes (:mod:`.live`,
:mod:`.live_schedule`; perturbations by hand in :mod:`.perturbations`)."""

from __future__ import annotations

from .live import LiveNetwork
from .outcomes import SETTLING, label_at, verdict
from .perturbations import HipPerturbations, PERTURBATION_KINDS
from .plans import DEFAULT_PULSE, command_grid, plan_for
from .runner import SourceStart, TransitionRun
from .trace import run_transition

__all__ = [
    "DEFAULT_PULSE", "HipPerturbations", "LiveNetwork", "PERTURBATION_KINDS", "SETTLING",
    "SourceStart", "TransitionRun", "command_grid", "label_at", "plan_for", "run_transition",
    "verdict",
]
