"""Sweeps that reproduce the paper's figures and tables (sections 3-4, Appendix C): an index.

Each concept lives in its own module; this one gathers them for ``from cpg.sweeps import ...``:

* :mod:`cpg.windows` -- successful intervals of F(x1) (:func:`successful_intervals`, :func:`best_window`).
* :mod:`cpg.outcome_maps` -- outcome of one transition against command time and F(x1)
  (:func:`outcome_map`, :func:`find_window`; Fig. "difficulties-in-transitions" (e)-(h)).
* :mod:`cpg.success_table` -- the 20-transition success table in three variants (:func:`success_table`).
* :mod:`cpg.experiments` -- Fig. "5gaits and perturbations"(f) (:func:`perturbation_test`) and
  Fig. "phase relation" (:func:`gamma_sweep`).

Everything is pure computation: progress is reported through an optional
``progress(done, total)`` callback (:data:`cpg.integrate.Progress`), nothing is printed.
"""

from .experiments import GammaSweep, PerturbationResult, PerturbationRun, gamma_sweep, perturbation_test
from .integrate import Progress
from .network import stack_params
from .outcome_maps import OutcomeMap, find_window, outcome_map, underlying_strategy
from .success_table import VARIANT_TITLES, VARIANTS, SuccessTable, TableEntry, success_table
from .plans import command_span_s
from .windows import F_RANGE, FInterval, best_window, successful_intervals

__all__ = [
    "F_RANGE", "FInterval", "GammaSweep", "OutcomeMap", "PerturbationResult", "PerturbationRun", "Progress",
    "SuccessTable", "TableEntry", "VARIANTS", "VARIANT_TITLES", "best_window", "command_span_s", "find_window",
    "gamma_sweep", "outcome_map", "perturbation_test", "stack_params", "success_table", "successful_intervals",
    "underlying_strategy",
]
