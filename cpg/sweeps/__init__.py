"""Sweeps that reproduce the paper's figures and tables: successful intervals of F(x1)
(:mod:`.windows`), outcome maps against command time (:mod:`.outcome_maps`; Fig.
"difficulties-in-transitions" (e)-(h)), the 20-transition table (:mod:`.success_table`), the
perturbation test and the gamma sweep (:mod:`.experiments`), studies over parameter grids
(:mod:`.studies`, :mod:`.study_results`), and the task of a batch (:mod:`.tasks`). Pure
computation: a batch is a list of tasks that a runner runs; nothing here starts a process."""

from __future__ import annotations

from .experiments import (
    gamma_sweep, GammaSweep, perturbation_test, PerturbationResult, PerturbationRun,
)
from .outcome_maps import (
    filled, find_window, live_map_tasks, map_from_rows, map_plan, map_tasks, MapGrid,
    outcome_map, outcome_of, OutcomeMap, plan_without_wait, refine, REFINE_STRIDE, refined_rows,
)
from .studies import point_label, point_plan, PULSE_AXES
from .study_results import interval_text, stored_study, StudyPoint
from .success_table import success_table, SuccessTable, TableEntry, VARIANT_TITLES, VARIANTS
from .tasks import run_serially
from .windows import best_window, F_RANGE, FInterval, successful_intervals

__all__ = [
    "FInterval", "F_RANGE", "GammaSweep", "MapGrid", "OutcomeMap", "PULSE_AXES",
    "PerturbationResult", "PerturbationRun", "REFINE_STRIDE", "StudyPoint", "SuccessTable",
    "TableEntry", "VARIANTS", "VARIANT_TITLES", "best_window", "filled", "find_window",
    "gamma_sweep", "interval_text", "live_map_tasks", "map_from_rows", "map_plan", "map_tasks",
    "outcome_map", "outcome_of", "perturbation_test", "plan_without_wait", "point_label",
    "point_plan", "refine", "refined_rows", "run_serially", "stored_study", "success_table",
    "successful_intervals",
]
