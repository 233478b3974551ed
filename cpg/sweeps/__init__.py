"""Sweeps that reproduce the paper's figures and tables: successful intervals of F(x1)
(:mod:`.windows`), outcome maps against command time (:mod:`.outcome_maps`; Fig.
"difficulties-in-transitions" (e)-(h)), the 20-transition table (:mod:`.success_table`), the
perturbation test and the gamma sweep (:mod:`.experiments`), studies over parameter grids
(:mod:`.studies`, :mod:`.study_results`), and the task of a batch (:mod:`.tasks`). Pure
computation: a batch is a list of tasks that a runner runs; nothing here starts a process."""

from __future__ import annotations

from .experiments import (
    GammaSweep, PerturbationResult, PerturbationRun, gamma_sweep, perturbation_test,
)
from .outcome_maps import (
    MapGrid, OutcomeMap, find_window, live_map_tasks, map_from_rows, map_plan, map_tasks,
    outcome_map, plan_without_wait,
)
from .studies import PULSE_AXES, point_label, point_plan
from .study_results import StudyPoint, interval_text, stored_study
from .success_table import SuccessTable, TableEntry, VARIANTS, VARIANT_TITLES, success_table
from .windows import FInterval, F_RANGE, best_window, successful_intervals

__all__ = [
    "FInterval", "F_RANGE", "GammaSweep", "MapGrid", "OutcomeMap", "PULSE_AXES",
    "PerturbationResult", "PerturbationRun", "StudyPoint", "SuccessTable", "TableEntry",
    "VARIANTS", "VARIANT_TITLES", "best_window", "find_window", "gamma_sweep", "interval_text",
    "live_map_tasks", "map_from_rows", "map_plan", "map_tasks", "outcome_map",
    "perturbation_test", "plan_without_wait", "point_label", "point_plan", "stored_study",
    "success_table", "successful_intervals",
]
