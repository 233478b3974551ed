"""The results of a ``cpg study`` (issue 10): each grid point's outcome map, rates and F(x1)
intervals, from the study's parameters and its trials' rows. Pure: the command line
(:mod:`cpg.edge.study_cli`) prints them after a run or from a store, the dashboard
(``app.page.study_view``) shows a store uploaded to the page.

The parameters are those a ``cpg study`` store keeps in its header (``params``: pairs, grid,
trials, settle, after, late, dt, pulse_curve, chunk): they fix every grid point's plan, run and
tasks (:func:`study_setups`), and so the key of every trial; :func:`study_results` reads the
rows of those keys (a row missing from a store unfinished is left out of its map).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .outcome_maps import MapChunk, OutcomeMap, map_from_rows, map_tasks, refined_rows
from ..transitions.outcomes import verdict_counts
from ..transitions.plans import command_grid, command_span_s
from ..paper.strategies import TransitionPlan
from .studies import grid_points, parse_grid, point_couplings, point_gaits, point_label, point_plan, rate_summary
from ..transitions.runner import TransitionRun
from .windows import FInterval, best_window

STUDY_COMMAND = "cpg study"
"""The ``command`` of a store this module reads (cpg.edge.study_cli.STUDY_ARGS)."""


@dataclass(frozen=True)
class StudySetup:
    """One pair at one grid point: its plan, how it runs, and its tasks (the command times)."""

    pair: tuple[str, str]
    point: dict
    plan: TransitionPlan
    run: TransitionRun
    settle_s: float
    tasks: tuple[MapChunk, ...]
    stride: int = 1
    """1: every command is a trial; > 1: the map refined at its edges (cpg.sweeps.outcome_maps.refined_rows)."""

    @property
    def keys(self) -> tuple[str, ...]:
        return tuple(k for task in self.tasks for k in task.keys)

    @property
    def command_times_s(self) -> tuple[float, ...]:
        return tuple(c for task in self.tasks for c in task.command_times_s)

    def rows(self, runner) -> list[dict]:
        """Every command's row: the tasks through ``runner`` (stride 1), or the map refined at its
        edges, the trials it asks for through ``runner`` and the rest filled."""
        if self.stride == 1:
            return [r for part in runner(list(self.tasks)) for r in part]
        t = self.tasks[0]
        return refined_rows(self.plan, self.command_times_s, self.run, self.settle_s, self.stride,
                            len(t.command_times_s), runner, t.label)


@dataclass(frozen=True, eq=False)
class StudyPoint:
    """A pair at a grid point, summed up: ``rates`` (cpg.sweeps.studies.rate_summary: n_trials,
    early_rate, late_rate, verdicts), the successful intervals of F(x1) at the command and the
    best of them (cpg.sweeps.windows), and the outcome map they come from (its arrays: compared by
    identity)."""

    pair: tuple[str, str]
    point: dict
    label: str
    """The grid point as text (cpg.sweeps.studies.point_label), e.g. ``gamma=-0.5``."""
    plan: TransitionPlan
    rates: dict
    best: FInterval | None
    intervals: tuple[FInterval, ...]
    outcome_map: OutcomeMap
    n_planned: int
    """The study's command times for this pair and point (rows in ``outcome_map``: ``rates["n_trials"]``)."""

    @property
    def pair_text(self) -> str:
        return f"{self.pair[0]}->{self.pair[1]}"

    def to_dict(self) -> dict:
        """The point as ``cpg study --json`` writes it."""
        return {"pair": list(self.pair),
                "point": {k: list(v) if isinstance(v, tuple) else v for k, v in self.point.items()},
                "label": self.label, **self.rates, "strategy": self.plan.strategy,
                "window": list(self.plan.window) if self.plan.window else None,
                "best_interval": None if self.best is None else self.best.to_dict(),
                "intervals": [iv.to_dict() for iv in self.intervals], "map": self.outcome_map.to_dict(trials=True)}


def study_setups(params: dict, max_trials: int | None = None) -> list[StudySetup]:
    """Every pair at every grid point of a study with these parameters (pairs outermost, as
    ``cpg study`` runs them), each plan and run checked (ValueError, one line). With
    ``max_trials``, a study of more trials is refused before any is laid out."""
    axes = parse_grid(params["grid"])
    n_points = math.prod(len(a.values) for a in axes)
    trials = params["trials"]
    if not isinstance(trials, int) or isinstance(trials, bool):
        raise ValueError(f"trials {trials!r}: must be a whole number >= 1")
    if max_trials is not None and len(params["pairs"]) * n_points * trials > max_trials:
        raise ValueError(f"{len(params['pairs'])} pair(s) x {n_points} grid point(s) x {trials} command times: "
                         f"allowed are at most {max_trials} trials")
    points = grid_points(axes)
    out = []
    for source, target in params["pairs"]:
        times = command_grid(trials, params["settle"], command_span_s(source))
        for point in points:
            plan = point_plan(source, target, point, params["pulse_curve"])
            run = TransitionRun(dt_s=params["dt"], after_s=params["after"], late_after_s=params["late"],
                                couplings=point_couplings(point), kernel=params.get("kernel", "exact"),
                                **point_gaits(source, target, point))
            tasks = map_tasks(plan, times, run, params["settle"], params["chunk"], label=point_label(point))
            out.append(StudySetup((source, target), point, plan, run, params["settle"], tuple(tasks),
                                  int(params.get("refine", 1))))
    return out


def study_results(setups: list[StudySetup], rows: dict[str, dict]) -> list[StudyPoint]:
    """Each setup summed up from ``rows`` (by trial key: a store's, or a run's), in the order of
    the setups; a key without a row is left out. A refined setup whose filled rows are not in
    ``rows`` (a store keeps the trials run) is refined again from them (no trial runs); if one
    it asks for is missing (a store unfinished), only the rows there are used."""
    def from_rows(tasks):
        return [[rows[k] for k in task.keys] for task in tasks]

    out = []
    for s in setups:
        mine = [rows[k] for k in s.keys if k in rows]
        if s.stride > 1 and len(mine) < len(s.keys):
            try:
                mine = s.rows(from_rows)
            except KeyError:
                pass
        m = map_from_rows(s.plan, mine, s.settle_s, s.run)
        ivs = tuple(m.intervals())
        out.append(StudyPoint(s.pair, s.point, point_label(s.point), s.plan,
                              rate_summary(m.success, m.late_success, verdict_counts(m.verdicts)),
                              best_window(ivs), ivs, m, len(s.keys)))
    return out


def interval_text(best: FInterval | None) -> str:
    """The best interval as ``cpg study`` prints it: ``[0.596, 1.357] 100%`` (``wraps`` after
    the bounds when it runs through F = 2 = 0), ``-`` for none."""
    if best is None:
        return "-"
    return f"[{best.low:.3f}, {best.high:.3f}]{' wraps' if best.wraps else ''} {100 * best.success_fraction:.0f}%"


def stored_study(header: dict, rows: dict[str, dict], name: str, max_trials: int | None = None) -> list[StudyPoint]:
    """The results of a ``cpg study`` store (its header and rows, cpg.edge.store.parse_store); a
    store of another command, or parameters no study has, is a ValueError of one line naming
    ``name``."""
    params = header.get("params")
    command = params.get("command") if isinstance(params, dict) else None
    if command != STUDY_COMMAND:
        raise ValueError(f"store {name!r}: made by {command!r}; allowed are stores of {STUDY_COMMAND}")
    try:
        setups = study_setups(params, max_trials)
    except (KeyError, TypeError, ValueError) as exc:
        text = f"no parameter {exc}" if isinstance(exc, KeyError) else str(exc)
        raise ValueError(f"store {name!r}, its parameters: {text}") from None
    return study_results(setups, rows)
