"""Whole runs and batches: :class:`RunSpec` and :func:`run` (:mod:`.runs`), guided runs
(:mod:`.guided`), the tasks of Tables 5 and 6 (:mod:`.trials`), their batches and tables
(:mod:`.tables`), and ``python -m robots`` (:mod:`.cli`)."""

from __future__ import annotations

from .guided import CONTROL_PERIOD_S, Guidance, GuidedLoop, make_follower, make_simulation
from .runs import RunSpec, drive, run
from .trials import TrialChecks, command_times, table_tasks

__all__ = [
    "CONTROL_PERIOD_S", "Guidance", "GuidedLoop", "RunSpec", "TrialChecks", "command_times",
    "drive", "make_follower", "make_simulation", "run", "table_tasks",
]
