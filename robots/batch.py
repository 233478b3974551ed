"""Batch runs: Table 6 (``table``) and Table 5 (``speeds``), through :mod:`cpg.executor`.

PyBullet holds Python's interpreter lock during a step, so trials run in processes (local
ones, or Dask workers), one PyBullet client each. Table 6: each task (:class:`RobotChunk`)
simulates its source gait once to 10 s and starts each of its trials from there as a forked
copy of itself (:func:`trials_from_snapshot`), which is bit-identical to a run from t = 0; in
a multi-threaded Dask worker the task runs in the worker's single-threaded helper interpreter
(:func:`cpg.executor.run_task`). A trial that fails (blow-up, exception) is recorded with its
message; the others go on. Every finished trial can go to a store (``--store``, ``--resume``).
"""

from __future__ import annotations

import json
import math
import os
import pickle
import sys
import time
from dataclasses import asdict, dataclass

import numpy as np

from cpg.argtypes import parse_pair
from cpg.constants import GAIT_NAMES
from cpg.strategies import (
    DEFAULT_PULSE_CURVE,
    EARLY_CHECK_S,
    LATE_CHECK_S,
    TRANSITION_PAIRS,
    check_pulse_curve,
)
from cpg.outcomes import SETTLING
from cpg.plans import command_grid

from .constants import PAPER_SPEED_M_PER_S, PAPER_SUCCESS_PERCENT, TABLE6_COMMAND_WINDOW_S, check_mapping

@dataclass(frozen=True)
class TrialChecks:
    """How a Table 6 trial runs and is judged: the mapping, the Power Pair edges, and the
    early and late checks (the network's label ``after_s`` and ``late_after_s`` after the
    target's parameters take effect; the trial runs until the late check or a fall)."""

    mapping: str = "fitted"
    pulse_curve: str = DEFAULT_PULSE_CURVE
    after_s: float = EARLY_CHECK_S
    late_after_s: float = LATE_CHECK_S

    def __post_init__(self) -> None:
        from .runs import check_checks

        check_mapping(self.mapping)
        check_pulse_curve(self.pulse_curve)
        check_checks(self.after_s, self.late_after_s)


def command_times(trials: int) -> np.ndarray:
    """``trials`` command times evenly spread over [10, 11) s (Table 6)."""
    low, high = TABLE6_COMMAND_WINDOW_S
    return command_grid(trials, low, high - low)


CHUNK_TRIALS = 20
"""Trials per task in ``table``: each task settles its source gait once (about 1 s of CPU),
then runs its trials from that snapshot (about 1 s each); a task's rows reach the store when
it ends, so a crash loses at most one task per worker."""


def _in_fork(fn):
    """fn() run in a forked child process, its (picklable) result returned.

    The child is an exact copy of this process, the PyBullet world included with every
    solver cache, so it goes on bit-identically to how this process would have; the parent
    stays at the snapshot for the next trial."""
    read_fd, write_fd = os.pipe()
    pid = os.fork()
    if pid == 0:  # child: run, send, leave without running the parent's exit handlers
        code = 1
        try:  # whatever happens (even a broken pipe when the parent died), never return
            os.close(read_fd)
            try:
                payload = pickle.dumps(("ok", fn()))
            except BaseException as exc:  # noqa: BLE001 - reported to the parent
                payload = pickle.dumps(("error", f"{type(exc).__name__}: {exc}"))
            with os.fdopen(write_fd, "wb") as fh:
                fh.write(payload)
            code = 0
        finally:
            os._exit(code)
    os.close(write_fd)
    with os.fdopen(read_fd, "rb") as fh:
        data = fh.read()
    _, status = os.waitpid(pid, 0)
    if not data:
        raise RuntimeError(f"trial process ended without a result (wait status {status})")
    kind, value = pickle.loads(data)
    if kind == "error":
        raise RuntimeError(value)
    return value


SNAPSHOT_METHODS = ("fork", "restore")
"""How a trial starts from the settled source gait: "fork" (a forked copy of the worker,
bit-identical to a run from t = 0) or "restore" (PyBullet saveState/restoreState in the same
client; measured not bit-identical: restoreState does not bring back all of Bullet's contact
state, a fitted-mapping trot drifts by 3.5e-6 m within 0.3 s)."""


def trials_from_snapshot(source: str, jobs: list[tuple[str, float]], checks: TrialChecks,
                         settle_at_s: float = TABLE6_COMMAND_WINDOW_S[0], keep_samples: bool = False,
                         method: str = "fork", point: dict | None = None):
    """Transitions from ``source``, commanded at (target, command_time_s) in ``jobs``, each
    running until ``checks.late_after_s`` after its target takes effect; the source gait runs
    from t = 0 to ``settle_at_s`` once and every trial starts from that snapshot (command
    times >= settle_at_s). With method "fork" each trial's figures are those of
    :func:`robots.runs.run` with the same arguments (duration None), bit for bit. Returns
    [(RunResult, samples or None)] in the order of ``jobs``. ``point`` (a grid point of
    cpg.studies: strategy, window, pulse values) replaces the paper's plan of each pair."""
    from cpg.studies import point_plan

    from .mappings import NonFiniteTargetError
    from .runs import DEFAULT_SETTLE_S, RunResult, drive, drive_transition, summarize, trace_seconds
    from .sim import Go1Simulation, SimConfig, SimulationBlowUpError

    if method not in SNAPSHOT_METHODS or (method == "fork" and not hasattr(os, "fork")):
        raise ValueError(f"snapshot method {method!r}: allowed are {', '.join(SNAPSHOT_METHODS)} (fork needs os.fork)")
    for target, command_time_s in jobs:
        if not command_time_s >= settle_at_s - 1e-9:
            raise ValueError(f"command time {command_time_s} s: must be >= the snapshot time {settle_at_s} s")
    mapping = checks.mapping
    sim = Go1Simulation(source, mapping, SimConfig(trace_s=trace_seconds(checks.late_after_s)))
    sim.network.pulse_curve = checks.pulse_curve
    out = []

    def trial(target: str, command_time_s: float):
        result = RunResult(f"{source}->{target}", mapping, None, source, target, float(command_time_s))
        try:
            plan = point_plan(source, target, point, checks.pulse_curve) if point else None
            drive_transition(sim, target, command_time_s, checks.late_after_s, stop_on_fall=True, plan=plan)
        except (NonFiniteTargetError, SimulationBlowUpError) as exc:
            result.error = str(exc)
        result.duration_s = sim.t_s
        summarize(sim, result, DEFAULT_SETTLE_S, checks.after_s, checks.late_after_s)
        return result, (sim.metrics.as_dict() if keep_samples else None)

    try:
        settle_error = None
        try:
            drive(sim, settle_at_s, stop_on_fall=True)
        except (NonFiniteTargetError, SimulationBlowUpError) as exc:
            settle_error = str(exc)
        settled = settle_error is None and not sim.fallen()
        snap = sim.snapshot() if settled and method == "restore" else None
        for target, command_time_s in jobs:
            if not settled:
                result = RunResult(f"{source}->{target}", mapping, sim.t_s, source, target, float(command_time_s))
                result.error = settle_error or f"{source} fell at {sim.metrics.fall_time_s:.2f} s, before the command"
                summarize(sim, result, DEFAULT_SETTLE_S, checks.after_s, checks.late_after_s)
                out.append((result, sim.metrics.as_dict() if keep_samples else None))
            elif method == "fork":
                out.append(_in_fork(lambda: trial(target, command_time_s)))
            else:
                sim.restore(snap)
                out.append(trial(target, command_time_s))
        if snap is not None:
            sim.drop(snap)
    finally:
        sim.close()
    return out


def _failed_trial(source: str, target: str, command_time_s: float, error: str) -> dict:
    return {"source": source, "target": target, "command_time_s": command_time_s, "success": False,
            "verdict": "failure", "fallen": None, "final_gait": None, "early_gait": None, "late_gait": None,
            "error": error}


TRIAL_FIELDS = ("source", "target", "command_time_s", "success", "verdict", "switch_time_s", "early_gait",
                "late_gait", "fallen", "fall_time_s", "final_gait", "pulse_curve", "error")
"""The fields of a trial in ``table --json`` (a store row holds these and its inputs and metrics)."""


def transition_chunk(source: str, jobs: list[tuple[str, float]], checks: TrialChecks,
                     point: dict | None = None) -> list[dict]:
    """trials_from_snapshot as JSON-ready dicts (a failure marks its trials), with each
    trial's run summary (speeds, COM height, roll, pitch, fall) under "summary"."""
    try:
        results = trials_from_snapshot(source, jobs, checks, point=point)
    except Exception as exc:  # a task's failure does not stop the batch
        return [_failed_trial(source, t, c, f"{type(exc).__name__}: {exc}") for t, c in jobs]
    return [{"source": source, "target": r.target, "command_time_s": r.command_time_s, "success": bool(r.success),
             "verdict": r.verdict, "switch_time_s": r.switch_time_s,
             "early_gait": r.early_gait, "late_gait": r.late_gait,
             "fallen": bool(r.summary.get("fallen")), "fall_time_s": r.summary.get("fall_time_s"),
             "final_gait": r.final_gait, "pulse_curve": r.pulse_curve, "error": r.error,
             "summary": r.summary} for r, _ in results]


def robot_key(source: str, target: str, command_time_s: float, label: str = "") -> str:
    """Key of one robot trial in a batch: grid point (if any), pair and command time (repr: exact)."""
    return (f"{label}|" if label else "") + f"{source}->{target}|{float(command_time_s)!r}"


@dataclass(frozen=True)
class RobotChunk:
    """A task (cpg.tasks): trials of one source gait started from one settled snapshot. A
    trial's numbers do not depend on which chunk it is in (each starts from the same state)."""

    source: str
    jobs: tuple[tuple[str, float], ...]
    checks: TrialChecks
    point: tuple = ()
    """A grid point of a study (cpg.studies) as (name, value) items: strategy, window, pulse."""
    label: str = ""
    forks = True  # a forked copy per trial (_in_fork): cpg.executor keeps it single-threaded

    @property
    def keys(self) -> tuple[str, ...]:
        return tuple(robot_key(self.source, t, c, self.label) for t, c in self.jobs)

    def inputs(self) -> dict:
        from .sim import SimConfig

        cfg = SimConfig()
        extra = {"label": self.label, "point": dict(self.point)} if self.label else {}
        return {**asdict(self.checks), "snapshot_at_s": TABLE6_COMMAND_WINDOW_S[0],
                "physics_hz": cfg.physics_hz, "network_dt_s": cfg.cpg_dt_s, "seed": cfg.seed, **extra}

    def run(self) -> list[dict]:
        inputs = self.inputs()
        rows = transition_chunk(self.source, list(self.jobs), self.checks, dict(self.point) or None)
        return [{"key": k, **inputs, **row} for k, row in zip(self.keys, rows)]

    def failed_rows(self, error: str) -> list[dict]:
        inputs = self.inputs()
        return [{"key": k, **inputs, **_failed_trial(self.source, t, c, error)}
                for k, (t, c) in zip(self.keys, self.jobs)]


def table_tasks(pairs: list[tuple[str, str]], times: np.ndarray, checks: TrialChecks,
                chunk_trials: int = CHUNK_TRIALS, point: tuple = (), label: str = "") -> list[RobotChunk]:
    """Tasks (source, jobs, checks): each source's trials in strided chunks of at most
    chunk_trials, so chunks mix targets and command times and take similar time."""
    tasks = []
    for source in dict.fromkeys(s for s, _ in pairs):
        jobs = [(t, float(c)) for (s, t) in pairs if s == source for c in times]
        n_chunks = max(1, math.ceil(len(jobs) / chunk_trials))
        for k in range(n_chunks):
            tasks.append(RobotChunk(source, tuple(jobs[k::n_chunks]), checks, point, label))
    return tasks


def run_table(tasks: list[RobotChunk], runner) -> list[dict]:
    """Every trial of the tasks through ``runner`` (cpg.tasks.Runner), sorted by pair and time."""
    trials = [t for rows in runner(tasks) for t in rows]
    return sorted(trials, key=lambda t: (t["source"], t["target"], t["command_time_s"]))


def speed_trial(gait: str, mapping: str, duration_s: float, settle_s: float) -> dict:
    from .runs import run

    try:
        result, _ = run(gait=gait, mapping=mapping, duration_s=duration_s, settle_s=settle_s, stop_on_fall=False)
        s = result.summary
        return {"gait": gait, "mapping": mapping, "speed_m_per_s": s["mean_speed_m_per_s"],
                "std_m_per_s": s["std_speed_m_per_s"], "fallen": s["fallen"],
                "heading_drift_rad": s["heading_drift_rad"], "com_height_m": s["mean_com_height_m"],
                "final_gait": result.final_gait, "error": result.error}
    except Exception as exc:
        return {"gait": gait, "mapping": mapping, "speed_m_per_s": math.nan, "std_m_per_s": math.nan,
                "fallen": None, "error": f"{type(exc).__name__}: {exc}"}


@dataclass(frozen=True)
class SpeedTask:
    """A task (cpg.tasks): one Table 5 run of a gait with a mapping."""

    gait: str
    mapping: str
    duration_s: float
    settle_s: float
    forks = False

    @property
    def keys(self) -> tuple[str, ...]:
        return (f"{self.gait}|{self.mapping}",)

    def run(self) -> list[dict]:
        return [{"key": self.keys[0], **speed_trial(self.gait, self.mapping, self.duration_s, self.settle_s)}]

    def failed_rows(self, error: str) -> list[dict]:
        return [{"key": self.keys[0], "gait": self.gait, "mapping": self.mapping, "speed_m_per_s": math.nan,
                 "std_m_per_s": math.nan, "fallen": None, "error": error}]


def parse_pairs(text: str | None) -> list[tuple[str, str]]:
    """Pairs from a comma list of FROM:TO (cpg.argtypes.parse_pair); all 20 for None."""
    if text is None:
        return list(TRANSITION_PAIRS)
    return [parse_pair(item) for item in text.split(",")]


def success_table(trials: list[dict], judge=lambda t: bool(t["success"])) -> dict[tuple[str, str], float]:
    """Percent of each pair's trials for which ``judge(trial)`` holds (default: its "success")."""
    by_pair: dict[tuple[str, str], list[bool]] = {}
    for t in trials:
        by_pair.setdefault((t["source"], t["target"]), []).append(bool(judge(t)))
    return {pair: 100.0 * float(np.mean(v)) for pair, v in by_pair.items()}


def early_success(trial: dict) -> bool:
    """The network's label at the early check is the target (the robot had not fallen by then)."""
    return trial.get("early_gait") == trial["target"]


def late_success(trial: dict) -> bool:
    """The label at the late check is the target and the robot never fell."""
    return trial.get("late_gait") == trial["target"] and not trial.get("fallen") and not trial.get("error")


def settling_counts(trials: list[dict]) -> dict[tuple[str, str], int]:
    """Trials per pair whose verdict is "settling" (unstable early, the target late, no fall)."""
    out: dict[tuple[str, str], int] = {}
    for t in trials:
        if t.get("verdict") == SETTLING:
            key = (t["source"], t["target"])
            out[key] = out.get(key, 0) + 1
    return out


def format_table6(ours: dict[tuple[str, str], float], title: str = "Success rate, ours / paper (%)") -> str:
    """Rows: gait after; columns: gait before (as Table 6). Each cell 'ours / paper' in %."""
    head = "after \\ before".ljust(15) + "".join(g.rjust(15) for g in GAIT_NAMES)
    lines = [title, head]
    for after in GAIT_NAMES:
        cells = []
        for before in GAIT_NAMES:
            if before == after:
                cells.append("\\".rjust(15))
            elif (before, after) in ours:
                cells.append(f"{ours[(before, after)]:.1f} / {PAPER_SUCCESS_PERCENT[(before, after)]:.1f}".rjust(15))
            else:
                cells.append(f"- / {PAPER_SUCCESS_PERCENT[(before, after)]:.1f}".rjust(15))
        lines.append(after.ljust(15) + "".join(cells))
    return "\n".join(lines)


TABLE_ARGS = ("trials", "pairs", "mapping", "after", "late", "pulse_curve")
"""What a robot trial's numbers depend on (not --chunk: every trial starts from the same state)."""


def table_params(args) -> dict:
    """The batch parameters of ``robots table`` (a store's header)."""
    return {"command": "robots table", "trials": args.trials,
            "pairs": [list(p) for p in (args.pairs or TRANSITION_PAIRS)], "mapping": args.mapping,
            "after": args.after, "late": args.late, "pulse_curve": args.pulse_curve}


def cmd_table(args, bad) -> int:
    from cpg.executor import load_stored_args, open_batch
    from cpg.store import StoreError

    try:
        if args.from_store:
            params = load_stored_args(args, TABLE_ARGS)
            if params.get("command") != "robots table":
                raise StoreError(f"store {args.from_store!r}: made by {params.get('command')!r}, not robots table")
            for name in TABLE_ARGS:
                setattr(args, name, params[name])
            args.pairs = [tuple(p) for p in args.pairs]
        if args.trials < 1:
            raise ValueError(f"trials {args.trials}: must be >= 1")
        if args.workers < 1:
            raise ValueError(f"workers {args.workers}: must be >= 1")
        if args.chunk < 1:
            raise ValueError(f"chunk {args.chunk}: must be >= 1")
        checks = TrialChecks(args.mapping, args.pulse_curve, args.after, args.late)
        pairs = args.pairs or list(TRANSITION_PAIRS)
        times = command_times(args.trials)
        t0 = time.perf_counter()
        with open_batch(args, table_params(args), "transitions") as runner:
            trials = run_table(table_tasks(pairs, times, checks, args.chunk), runner)
            where = "read from the store" if runner.executor is None else runner.executor.describe()
    except ValueError as exc:
        raise bad(str(exc))
    wall_s = time.perf_counter() - t0
    judged = [t for t in trials if "source" in t]
    early = success_table(judged, early_success)
    late = success_table(judged, late_success)
    settling = settling_counts(judged)
    print(format_table6(early, f"Network at {checks.after_s:g} s after the switch is the target, ours / paper (%)"))
    print(format_table6(late, f"At {checks.late_after_s:g} s, and no fall, ours / paper (%)"))
    if settling:
        print("settling (unstable early, the target late): "
              + ", ".join(f"{s}->{t} {n}" for (s, t), n in sorted(settling.items())))
    print(f"{len(trials)} trials ({args.trials} command times per pair over {TABLE6_COMMAND_WINDOW_S[0]:g}-"
          f"{TABLE6_COMMAND_WINDOW_S[1]:g} s, each until {checks.late_after_s:g} s after its switch, mapping "
          f"{checks.mapping}, {checks.pulse_curve} pulse edges) in {wall_s:.0f} s, {where}")
    errors = [t for t in trials if t.get("error")]
    if errors:
        print(f"{len(errors)} trial(s) stopped with an error; first: {errors[0]['error']}")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump({"mapping": checks.mapping, "pulse_curve": checks.pulse_curve, "trials_per_pair": args.trials,
                       "after_s": checks.after_s, "late_after_s": checks.late_after_s,
                       "snapshot_at_s": TABLE6_COMMAND_WINDOW_S[0], "wall_s": wall_s, "workers": args.workers,
                       "command": "python -m robots " + " ".join(sys.argv[1:]),
                       "early_percent": {f"{s}->{t}": v for (s, t), v in early.items()},
                       "late_percent": {f"{s}->{t}": v for (s, t), v in late.items()},
                       "success_percent": {f"{s}->{t}": v for (s, t), v in success_table(judged).items()},
                       "settling": {f"{s}->{t}": v for (s, t), v in settling.items()},
                       "paper_percent": {f"{s}->{t}": v for (s, t), v in PAPER_SUCCESS_PERCENT.items()},
                       "trials": [{k: t.get(k) for k in TRIAL_FIELDS} for t in trials]}, fh, indent=1)
        print(f"wrote {args.json}")
    return 0


def format_table5(rows: list[dict]) -> str:
    lines = ["Forward speed after settling, ours vs paper Table 5 (m/s)",
             "mapping     gait    speed    std   | paper speed  std | fell"]
    for r in rows:
        ps, pstd = PAPER_SPEED_M_PER_S[r["gait"]]
        lines.append(f"{r['mapping']:<11} {r['gait']:<6} {r['speed_m_per_s']:6.3f} {r['std_m_per_s']:6.3f}  | "
                     f"{ps:6.2f}     {pstd:5.2f} | {'yes' if r.get('fallen') else 'no'}"
                     + (f"  ({r['error']})" if r.get("error") else ""))
    return "\n".join(lines)


def cmd_speeds(args, bad) -> int:
    try:
        mappings = [m.strip() for m in args.mappings.split(",")]
        for m in mappings:
            check_mapping(m)
        if args.workers < 1:
            raise ValueError(f"workers {args.workers}: must be >= 1")
        if not args.duration > 0:
            raise ValueError(f"duration {args.duration} s: must be > 0")
        if not 0 <= args.settle < args.duration:
            raise ValueError(f"settle {args.settle} s: allowed range is [0, {args.duration})")
    except ValueError as exc:
        raise bad(str(exc))
    from cpg.executor import Executor, BatchRunner

    tasks = [SpeedTask(g, m, args.duration, args.settle) for m in mappings for g in GAIT_NAMES]
    try:
        with Executor(args.workers, args.scheduler) as executor:
            runner = BatchRunner(executor, desc="gaits")
            rows = [{k: v for k, v in r.items() if k != "key"} for part in runner(tasks) for r in part]
            runner.close()
    except ValueError as exc:
        raise bad(str(exc))
    print(format_table5(rows))
    if args.json:
        with open(args.json, "w") as fh:
            json.dump({"rows": rows, "paper": dict(PAPER_SPEED_M_PER_S)}, fh, indent=1)
        print(f"wrote {args.json}")
    return 0


STUDY_AXES = ("mapping", "pulse_curve", "strategy", "window", "R_P", "T_P", "eta_R", "eta_F")
"""Grid axes of ``robots study`` (cpg.studies; the mapping besides the plan's)."""
STUDY_ARGS = ("pairs", "grid", "trials", "mapping", "after", "late", "pulse_curve")


def study_params(args) -> dict:
    return {"command": "robots study", "pairs": [list(p) for p in args.pairs], "grid": list(args.grid),
            "trials": args.trials, "mapping": args.mapping, "after": args.after, "late": args.late,
            "pulse_curve": args.pulse_curve}


def cmd_study(args, bad) -> int:
    """Table 6's trials over a grid of mapping, pulse edges, strategy, window and pulse values."""
    from cpg.executor import load_stored_args, open_batch
    from cpg.store import StoreError
    from cpg.studies import grid_points, parse_axis, point_label, point_plan

    from .constants import MAPPING_NAMES

    try:
        if args.from_store:
            params = load_stored_args(args, STUDY_ARGS)
            if params.get("command") != "robots study":
                raise StoreError(f"store {args.from_store!r}: made by {params.get('command')!r}, not robots study")
            for name in STUDY_ARGS:
                setattr(args, name, params[name])
            args.pairs = [tuple(p) for p in args.pairs]
        if not args.pairs:
            raise ValueError("--pairs: give at least one FROM:TO (e.g. bound:trot)")
        if args.trials < 1 or args.chunk < 1:
            raise ValueError(f"trials {args.trials}, chunk {args.chunk}: both must be >= 1")
        points = grid_points([parse_axis(g, STUDY_AXES, {"mapping": MAPPING_NAMES}) for g in args.grid])
        times = command_times(args.trials)
        tasks, labels = [], []
        for point in points:
            checks = TrialChecks(point.get("mapping", args.mapping), point.get("pulse_curve", args.pulse_curve),
                                 args.after, args.late)
            for s, t in args.pairs:  # every plan checked before anything runs
                point_plan(s, t, point, checks.pulse_curve)
            labels.append((point_label(point), checks))
            tasks += table_tasks(args.pairs, times, checks, args.chunk, tuple(point.items()), point_label(point))
        t0 = time.perf_counter()
        with open_batch(args, study_params(args), "study") as runner:
            trials = [t for rows in runner(tasks) for t in rows]
    except ValueError as exc:
        raise bad(str(exc))
    wall_s = time.perf_counter() - t0
    print(f"robots study: {len(points)} grid point(s) x {len(args.pairs)} pair(s) x {args.trials} command times over "
          f"{TABLE6_COMMAND_WINDOW_S[0]:g}-{TABLE6_COMMAND_WINDOW_S[1]:g} s; checks {args.after:g} s and {args.late:g} s "
          f"after the switch; {wall_s:.0f} s")
    print(f"{'pair':<13} {'grid point':<40} {'early %':>8} {'late %':>7} {'falls':>6} {'settling':>8}")
    out = []
    for label, checks in labels:
        mine = [t for t in trials if t.get("label") == label]
        early, late = success_table(mine, early_success), success_table(mine, late_success)
        settling = settling_counts(mine)
        for pair in args.pairs:
            falls = sum(bool(t.get("fallen")) for t in mine if (t["source"], t["target"]) == tuple(pair))
            print(f"{pair[0] + '->' + pair[1]:<13} {label:<40} {early[tuple(pair)]:8.1f} {late[tuple(pair)]:7.1f} "
                  f"{falls:6d} {settling.get(tuple(pair), 0):8d}")
            out.append({"pair": list(pair), "label": label, "mapping": checks.mapping, "pulse_curve": checks.pulse_curve,
                        "early_percent": early[tuple(pair)], "late_percent": late[tuple(pair)], "falls": falls,
                        "settling": settling.get(tuple(pair), 0)})
    if args.json:
        with open(args.json, "w") as fh:
            json.dump({"params": study_params(args), "command": "python -m robots " + " ".join(sys.argv[1:]),
                       "points": out, "trials": sorted(trials, key=lambda t: t["key"])}, fh, indent=1)
        print(f"wrote {args.json}")
    return 0
