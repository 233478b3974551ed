"""Outcome maps: one transition commanded at many times (Fig. "difficulties-in-transitions" (e)-(h)).

:func:`outcome_map` runs a transition for evenly spaced command times and keeps each
trial's early and late outcome against the command time and F(x1); :func:`find_window`
draws a Wait window from the map of the strategy without its wait.
"""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import asdict, dataclass
from typing import Callable

import numpy as np

from ..paper.constants import GAITS, check_gait
from ..paper.strategies import (
    COMMAND_START_S,
    NO_WAIT_STRATEGY_NAMES,
    PAPER_TRANSITIONS,
    STRATEGIES,
    check_strategy,
)
from ..model.integrate import Progress
from .windows import F_RANGE, FInterval, best_window, successful_intervals
from ..transitions.outcomes import verdict, verdict_counts
from ..transitions.plans import TransitionPlan, command_grid, command_span_s, plan_for
from .tasks import Runner, finite_or_none, none_to_nan, run_serially
from ..transitions.runner import (
    SourceStart, TransitionRun, run_transitions, source_states, steps_at, wait_limit_steps,
)


@dataclass
class OutcomeMap:
    """Outcome of one transition for many command times (one trial per command time)."""

    source: str
    target: str
    strategy: str
    window: tuple[float, float] | None
    command_times_s: np.ndarray
    execution_times_s: np.ndarray
    f_at_command: np.ndarray
    f_at_execution: np.ndarray
    outcome: list[str]
    """Early outcome: the classifier's label after_s after the target takes effect."""
    late_outcome: list[str] | None
    """Late outcome, late_after_s after it (None if not run)."""
    success: np.ndarray
    """Early outcome equals the target (what the successful intervals are drawn from)."""
    settle_s: float
    after_s: float
    late_after_s: float | None = None

    @property
    def verdicts(self) -> list[str]:
        """Success / settling / failure of each trial (:func:`cpg.transitions.outcomes.verdict`)."""
        late = self.late_outcome or [None] * len(self.outcome)
        return [verdict(e, l, self.target) for e, l in zip(self.outcome, late)]

    @property
    def late_success(self) -> np.ndarray | None:
        if self.late_outcome is None:
            return None
        return np.array([o == self.target for o in self.late_outcome], dtype=bool)

    @property
    def n_trials(self) -> int:
        return int(self.command_times_s.size)

    @property
    def success_rate(self) -> float:
        return float(self.success.mean()) if self.success.size else math.nan

    def counts(self, late: bool = False) -> dict[str, int]:
        labels = self.late_outcome if late else self.outcome
        return dict(Counter(labels or []).most_common())

    def intervals(self, **kwargs) -> list[FInterval]:
        return successful_intervals(self.f_at_command, self.success, **kwargs)

    def nearest_trial(self, f_x1: float) -> int | None:
        """Index of the trial whose F(x1) at its command is nearest ``f_x1``, on the circle
        F = 2 = 0; None without a trial."""
        f = np.asarray(self.f_at_command, float)
        ok = np.isfinite(f)
        if not ok.any() or not math.isfinite(f_x1):
            return None
        d = np.abs(f[ok] - f_x1) % F_RANGE
        return int(np.flatnonzero(ok)[np.argmin(np.minimum(d, F_RANGE - d))])

    def outcome_at(self, f_x1: float) -> str | None:
        """The early outcome of :meth:`nearest_trial` (the map's prediction for a command
        executed at ``f_x1``); None without a trial."""
        k = self.nearest_trial(f_x1)
        return None if k is None else self.outcome[k]

    def to_dict(self, trials: bool = False) -> dict:
        d = {
            "source": self.source, "target": self.target, "strategy": self.strategy,
            "window": list(self.window) if self.window else None,
            "n_trials": self.n_trials, "n_success": int(self.success.sum()),
            "success_rate": self.success_rate, "outcomes": self.counts(),
            "settle_s": self.settle_s, "after_s": self.after_s, "late_after_s": self.late_after_s,
            "late_outcomes": None if self.late_outcome is None else self.counts(late=True),
            "n_success_late": None if self.late_outcome is None else int(self.late_success.sum()),
            "verdicts": verdict_counts(self.verdicts),
        }
        if trials:
            late = self.late_outcome or [None] * self.n_trials
            d["trials"] = [
                {"command_time": float(c), "execution_time": float(e), "F_command": float(fc),
                 "F_execution": float(fe), "outcome": o, "late_outcome": lo, "verdict": v, "success": bool(s)}
                for c, e, fc, fe, o, lo, v, s in zip(self.command_times_s, self.execution_times_s,
                                                     self.f_at_command, self.f_at_execution,
                                                     self.outcome, late, self.verdicts, self.success)
            ]
        return d


@dataclass(frozen=True)
class MapGrid:
    """Where an outcome map's commands fall: ``n_commands`` evenly spaced times over ``span_s``
    after the source settled ``settle_s`` from Table "initial state" (:func:`cpg.transitions.plans.command_grid`)."""

    n_commands: int = 500
    span_s: float | None = None
    """None: :func:`cpg.transitions.plans.command_span_s` of the source (at least four cycles)."""
    settle_s: float = COMMAND_START_S

    def __post_init__(self) -> None:
        if int(self.n_commands) != self.n_commands or self.n_commands < 1:
            raise ValueError(f"n_commands = {self.n_commands}: must be an integer >= 1")
        if self.span_s is not None and not (math.isfinite(self.span_s) and self.span_s > 0):
            raise ValueError(f"span = {self.span_s!r} s: must be a finite number > 0")
        if not (math.isfinite(self.settle_s) and self.settle_s >= 0):
            raise ValueError(f"settle = {self.settle_s!r} s: must be a finite number >= 0")

    def times(self, source: str) -> np.ndarray:
        """The command times (s, on the source run's clock)."""
        span = command_span_s(check_gait(source)) if self.span_s is None else float(self.span_s)
        return command_grid(int(self.n_commands), self.settle_s, span)


def outcome_map(
    plan: TransitionPlan,
    grid: MapGrid = MapGrid(),
    run: TransitionRun = TransitionRun(),
    chunk: int = 100,
    progress: Progress | None = None,
    runner: Runner | None = None,
    label: str = "",
    stride: int = 1,
) -> OutcomeMap:
    """Run the transition ``plan`` (:func:`cpg.transitions.plans.plan_for`: the pair, the strategy, its
    pulse, window and pulse curve) once for each command time of ``grid`` and collect the
    outcomes. ``run`` (:class:`cpg.transitions.runner.TransitionRun`) sets the step, the checks and
    the clock. The trials run as tasks of ``chunk`` consecutive command times
    (:func:`map_tasks`) through ``runner`` (default: in this process,
    :func:`cpg.sweeps.tasks.run_serially`); ``label`` goes into every trial's key.

    ``stride`` > 1: the map refined at its edges (:func:`refined_rows`): exact trials at every
    ``stride``-th command, then only between neighbours whose outcomes differ, the rest filled
    from its neighbours. 1: every command is a trial (the plain map).
    """
    times = grid.times(plan.source)
    if int(stride) != stride or stride < 1:
        raise ValueError(f"stride = {stride}: must be an integer >= 1")
    if stride > 1:
        rows = refined_rows(plan, times, run, grid.settle_s, int(stride), chunk, runner, label)
        return map_from_rows(plan, rows, grid.settle_s, run)
    tasks = map_tasks(plan, times, run, grid.settle_s, chunk, label)
    rows = run_serially(tasks, progress) if runner is None else runner(tasks)
    return map_from_rows(plan, [r for part in rows for r in part], grid.settle_s, run)


REFINE_STRIDE = 8
"""The stride :func:`refined_rows` takes by default (``cpg windows`` / ``cpg study --refine``
take theirs; the plain map stays the default, since the refined maps of the Wait pairs miss
outcome islands of one command at every stride, measured by bench/bench_refined_maps.py)."""


def outcome_of(row: dict) -> tuple:
    """What a refined map compares between neighbouring commands: the early and late labels."""
    return row["early_outcome"], row["late_outcome"]


def refine(n: int, stride: int, outcomes: Callable[[list[int]], list]) -> dict[int, object]:
    """Which commands of an n-command grid a map refined at its edges computes, and their outcomes.

    ``outcomes(indices)`` computes the outcomes of those grid indices (0-based). A coarse pass
    asks for every ``stride``-th command and the last; then, round by round, for the command
    halfway between each two neighbouring computed commands whose outcomes differ, until such
    neighbours are adjacent on the grid (bisection in command time down to the grid's
    spacing). Returns {index: outcome} of the computed commands; every other command lies
    between two computed neighbours with equal outcomes.
    """
    computed: dict[int, object] = {}

    def ask(indices) -> None:
        todo = sorted(set(int(i) for i in indices) - computed.keys())
        if todo:
            computed.update(zip(todo, outcomes(todo)))

    ask(list(range(0, n, stride)) + [n - 1])
    while True:
        done = sorted(computed)
        middles = [(a + b) // 2 for a, b in zip(done, done[1:]) if b - a > 1 and computed[a] != computed[b]]
        if not middles:
            return computed
        ask(middles)


def filled(n: int, computed: dict[int, object]) -> list:
    """The outcome of every command of an n-command grid from :func:`refine`'s computed ones:
    a command not computed takes the outcome of its lower computed neighbour."""
    out, last = [], None
    for i in range(n):
        last = computed.get(i, last)
        out.append(last)
    return out


def refined_rows(plan, times: np.ndarray, run: TransitionRun, settle_s: float, stride: int = REFINE_STRIDE,
                 chunk: int = 100, runner: Runner | None = None, label: str = "") -> list[dict]:
    """The rows of an outcome map over ``times``, refined at its edges (issue 23, item 3): the
    trials :func:`refine` asks for run (tasks of ``chunk`` commands through ``runner``), compared
    by their early and late labels (:func:`outcome_of`). Every command left out takes the
    outcome of its neighbours (``filled_from_s``: the command time of the lower one); its
    execution time and F(x1) at command and execution come from one source run over all
    commands (:func:`source_times`), its lags and period are None. An outcome island narrower
    than ``stride`` commands between equal neighbours is missed (bench/bench_refined_maps.py).
    """
    n = len(times)
    rows: dict[int, dict] = {}

    def outcomes(indices: list[int]) -> list[tuple]:
        tasks = map_tasks(plan, np.asarray(times)[indices], run, settle_s, chunk, label)
        out = run_serially(tasks) if runner is None else runner(tasks)
        for i, row in zip(indices, [r for part in out for r in part]):
            rows[i] = row
        return [outcome_of(rows[i]) for i in indices]

    computed = refine(n, stride, outcomes)
    if len(computed) == n:
        return [rows[i] for i in range(n)]
    exec_t, f_cmd, f_exec = source_times(plan, np.asarray(times), run)
    out, last = [], None
    for i in range(n):
        if i in rows:
            last = rows[i]
            out.append(last)
            continue
        c = float(times[i])
        out.append({
            **last, "key": trial_key(label, plan, c), "command_time_s": c,
            "execution_time_s": finite_or_none(exec_t[i]), "f_at_command": finite_or_none(f_cmd[i]),
            "f_at_execution": finite_or_none(f_exec[i]),
            "early_lags": None, "early_period_s": None, "late_lags": None, "late_period_s": None,
            "filled_from_s": last["command_time_s"],
        })
    return out


def source_times(plan, times: np.ndarray, run: TransitionRun) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Execution time (NaN: never reached), F(x1) at command and at execution of each command
    time, from one source run (:func:`cpg.transitions.runner.source_states`, as the runner)."""
    steps = steps_at(times, run.dt_s)
    exec_steps, _, f_cmd, f_exec = source_states(plan, steps, run.dt_s, run.couplings,
                                                 wait_limit_steps(plan.source, run.max_wait_cycles, run.dt_s),
                                                 None, run.source_gait, run.kernel)
    return np.where(exec_steps >= 0, exec_steps * run.dt_s, np.nan), f_cmd, f_exec


def map_plan(source: str, target: str, strategy: str | None = None, grid: MapGrid = MapGrid(), pulse=None,
             window=None, pulse_curve: str | None = None) -> tuple[TransitionPlan, np.ndarray]:
    """The plan (:func:`cpg.transitions.plans.plan_for`, validated: one line per bad value) and the command
    times of an outcome map."""
    check_gait(source), check_gait(target)
    plan = plan_for(source, target, strategy, pulse=pulse, window=window, pulse_curve=pulse_curve)
    return plan, grid.times(source)


def trial_key(label: str, plan, command_time_s: float) -> str:
    """Key of one network trial in a batch: map label, pair, command time (repr: exact)."""
    return f"{label}|{plan.source}->{plan.target}|{float(command_time_s)!r}"


@dataclass(frozen=True)
class MapChunk:
    """A task (:mod:`cpg.sweeps.tasks`): consecutive command times of one outcome map, integrated in
    one batch by :func:`cpg.transitions.runner.run_transitions`. The batch fixes the source run's
    pieces, so a chunk gives the same rows bit for bit wherever it runs."""

    plan: object
    command_times_s: tuple[float, ...]
    run_settings: TransitionRun
    settle_s: float
    label: str = ""
    start: SourceStart | None = None
    """The source runs on from a live network's state (None: from Table "initial state")."""
    forks = False

    @property
    def keys(self) -> tuple[str, ...]:
        return tuple(trial_key(self.label, self.plan, c) for c in self.command_times_s)

    def run(self) -> list[dict]:
        b = run_transitions(self.plan.source, self.plan.target, np.array(self.command_times_s), plan=self.plan,
                            run=self.run_settings, settle_s=self.settle_s, start=self.start)
        inputs = trial_inputs(self.plan, self.run_settings, self.settle_s, self.label)
        late = b.late_outcome or [None] * b.n_trials
        late_readings = b.late_readings or [None] * b.n_trials
        rows = []
        for k, key in enumerate(self.keys):
            early_r, late_r = b.readings[k], late_readings[k]
            rows.append({
                "key": key, **inputs,
                "command_time_s": float(b.command_time_s[k]),
                "execution_time_s": finite_or_none(b.execution_time_s[k]),
                "f_at_command": finite_or_none(b.f_at_command[k]),
                "f_at_execution": finite_or_none(b.f_at_execution[k]),
                "early_outcome": b.outcome[k], "late_outcome": late[k],
                "verdict": b.verdicts[k], "success": bool(b.outcome[k] == self.plan.target),
                "early_lags": None if early_r is None else [finite_or_none(v) for v in early_r.lags],
                "early_period_s": None if early_r is None else finite_or_none(early_r.period_s),
                "late_lags": None if late_r is None else [finite_or_none(v) for v in late_r.lags],
                "late_period_s": None if late_r is None else finite_or_none(late_r.period_s),
            })
        return rows


def trial_inputs(plan, run: TransitionRun, settle_s: float, label: str = "") -> dict:
    """Every input of a network trial but its command time, JSON-ready (a store row's inputs)."""
    pulse = None if plan.pulse is None else {**asdict(plan.pulse), "neurons": list(plan.pulse.neurons)}
    gaits = {f"{side}_gait": asdict(g) for side, g in (("source", run.source_gait), ("target", run.target_gait))
             if g is not None}  # only where a study sets them: rows of the table's gaits keep their fields
    return {
        **gaits, "label": label, "source": plan.source, "target": plan.target, "strategy": plan.strategy,
        "window": None if plan.window is None else list(plan.window), "pulse": pulse,
        "pulse_curve": None if plan.pulse is None else plan.pulse.curve,
        "dt_s": run.dt_s, "after_s": run.after_s, "late_after_s": run.late_after_s,
        "clock_restart": run.clock_restart, "couplings": asdict(run.couplings),
        "record_span_s": run.record_span_s, "max_wait_cycles": run.max_wait_cycles, "settle_s": settle_s,
        **({} if run.kernel == "exact" else {"kernel": run.kernel}),  # rows of the exact kernel keep their fields
    }


def map_tasks(plan, times: np.ndarray, run: TransitionRun, settle_s: float, chunk: int = 100,
              label: str = "") -> list[MapChunk]:
    """An outcome map's tasks: ``chunk`` consecutive command times each."""
    if int(chunk) != chunk or chunk < 1:
        raise ValueError(f"chunk = {chunk}: must be an integer >= 1")
    return [MapChunk(plan, tuple(float(c) for c in times[k: k + chunk]), run, settle_s, label)
            for k in range(0, len(times), int(chunk))]


def map_from_rows(plan, rows: list[dict], settle_s: float, run: TransitionRun) -> OutcomeMap:
    """The outcome map of ``plan`` from its trials' rows (:meth:`MapChunk.run`, or a store)."""
    def col(name):
        return np.array([none_to_nan(r[name]) for r in rows], float)

    late = None if run.late_after_s is None else [str(r["late_outcome"]) for r in rows]
    return OutcomeMap(
        source=plan.source, target=plan.target, strategy=plan.strategy, window=plan.window,
        command_times_s=col("command_time_s"), execution_times_s=col("execution_time_s"),
        f_at_command=col("f_at_command"), f_at_execution=col("f_at_execution"),
        outcome=[str(r["early_outcome"]) for r in rows], late_outcome=late,
        success=np.array([r["early_outcome"] == plan.target for r in rows], dtype=bool),
        settle_s=settle_s, after_s=run.after_s, late_after_s=run.late_after_s,
    )


LIVE_SETTLE_CYCLES = 4.0
"""A live map lets the source run on from the snapshot for this many paper periods first."""


def plan_without_wait(source: str, target: str, strategy: str, pulse=None, pulse_curve: str | None = None):
    """The plan a map of ``strategy`` runs: the strategy without its wait (Wait & Switch ->
    Switch, Wait & Power Pair -> Power Pair, with ``pulse`` and ``pulse_curve``), validated."""
    base = STRATEGIES[check_strategy(strategy).without_wait]
    plan, _ = map_plan(source, target, base.name, MapGrid(1), pulse if base.pulses else None, None, pulse_curve)
    return plan


def live_map_tasks(start: SourceStart, plan: TransitionPlan, n_commands: int, run: TransitionRun = TransitionRun(),
                   chunk: int = 16, skip_times_s=()) -> tuple[float, list[MapChunk]]:
    """The tasks of an outcome map of ``plan`` (:func:`plan_without_wait`) from a live network's
    state (``start``): the source running on for LIVE_SETTLE_CYCLES paper periods, then
    ``n_commands`` command times over :func:`command_span_s` (times in ``skip_times_s``, already
    computed, left out: the grids of 32, 128 and 256 times nest). Returns (settle time, tasks)."""
    settle_s = start.step * run.dt_s + LIVE_SETTLE_CYCLES * GAITS[check_gait(plan.source)].paper_period_s
    times = MapGrid(n_commands, None, settle_s).times(plan.source)
    skip = {float(t) for t in skip_times_s}
    times = np.array([t for t in times if float(t) not in skip])
    return settle_s, [MapChunk(plan, tuple(float(c) for c in times[k: k + chunk]), run, settle_s, "live", start)
                      for k in range(0, len(times), int(chunk))]


def find_window(
    source: str,
    target: str,
    strategy: str | None = None,
    grid: MapGrid = MapGrid(),
    pulse_curve: str | None = None,
    **map_options,
) -> tuple[FInterval | None, list[FInterval], OutcomeMap]:
    """Successful F(x1) window for a pair, found from an outcome map over ``grid`` of a strategy
    executed without waiting: ``strategy`` ("switch" or "power_pair"; default the paper's
    strategy without its wait), with the pair's paper pulse (edges ``pulse_curve``) for Power
    Pair; ``map_options`` are :func:`outcome_map`'s (run, chunk, progress, runner, label).
    Returns (best window, all intervals, the map)."""
    check_gait(source, "source gait"), check_gait(target, "target gait")
    if (source, target) not in PAPER_TRANSITIONS:
        raise ValueError(f"transition {source} -> {target}: source and target must differ")
    paper = PAPER_TRANSITIONS[(source, target)]
    if strategy is None:
        base = STRATEGIES[paper.kind.without_wait]
    else:
        try:
            base = check_strategy(strategy, NO_WAIT_STRATEGY_NAMES)
        except ValueError:
            raise ValueError(f"strategy {strategy!r}: windows are found from a strategy that does not wait; "
                             f"allowed are {', '.join(NO_WAIT_STRATEGY_NAMES)}") from None
    pulse = paper.pulse if base.pulses else None
    plan, _ = map_plan(source, target, base.name, grid, pulse, None, pulse_curve)
    m = outcome_map(plan, grid, **map_options)
    ivs = m.intervals()
    return best_window(ivs), ivs, m
