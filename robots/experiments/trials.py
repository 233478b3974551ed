"""The tasks of the robot batches (cpg.sweeps.tasks, run through :mod:`cpg.edge.executor`): Table 6's
transition trials (:class:`RobotChunk`) and Table 5's gait runs (:class:`SpeedTask`).

PyBullet holds Python's interpreter lock during a step, so trials run in processes (local
ones, or Dask workers), one physics world each. Table 6: each task (:class:`RobotChunk`)
simulates its source gait once to 10 s and starts each of its trials from there as a forked
copy of itself (:func:`trials_from_snapshot`), which is bit-identical to a run from t = 0; in
a multi-threaded Dask worker the task runs in the worker's single-threaded helper interpreter
(:func:`cpg.edge.executor.run_task`). A trial that fails (blow-up, exception) is recorded with its
message; the others go on.
"""

from __future__ import annotations

import math
import os
import pickle
from dataclasses import asdict, dataclass

import numpy as np

from cpg.paper import DEFAULT_PULSE_CURVE, EARLY_CHECK_S, LATE_CHECK_S, check_pulse_curve
from cpg.transitions import command_grid

from ..engine import DEFAULT_ENGINE, check_engine
from ..model.constants import TABLE6_COMMAND_WINDOW_S, check_mapping


@dataclass(frozen=True)
class TrialChecks:
    """How a Table 6 trial runs and is judged: the mapping, the Power Pair edges, and the
    early and late checks (the network's label ``after_s`` and ``late_after_s`` after the
    target's parameters take effect; the trial runs until the late check or a fall)."""

    mapping: str = "fitted"
    pulse_curve: str = DEFAULT_PULSE_CURVE
    after_s: float = EARLY_CHECK_S
    late_after_s: float = LATE_CHECK_S
    engine: str = DEFAULT_ENGINE
    """The physics engine (robots.engine.ENGINES); a store row records it with the other inputs."""

    def __post_init__(self) -> None:
        from .runs import check_checks

        check_engine(self.engine)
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
    :func:`robots.experiments.runs.run` with the same arguments (duration None), bit for bit. Returns
    [(RunResult, samples or None)] in the order of ``jobs``. ``point`` (a grid point of
    cpg.sweeps.studies: strategy, window, pulse values) replaces the paper's plan of each pair."""
    from cpg.sweeps import point_plan

    from ..mapping.mappings import NonFiniteTargetError
    from .runs import DEFAULT_SETTLE_S, RunResult, drive, drive_transition, summarize, trace_seconds
    from ..sim.simulation import Go1Simulation, SimConfig, SimulationBlowUpError

    if method not in SNAPSHOT_METHODS or (method == "fork" and not hasattr(os, "fork")):
        raise ValueError(f"snapshot method {method!r}: allowed are {', '.join(SNAPSHOT_METHODS)} (fork needs os.fork)")
    for target, command_time_s in jobs:
        if not command_time_s >= settle_at_s - 1e-9:
            raise ValueError(f"command time {command_time_s} s: must be >= the snapshot time {settle_at_s} s")
    mapping = checks.mapping
    sim = Go1Simulation(source, mapping, SimConfig(trace_s=trace_seconds(checks.late_after_s), engine=checks.engine))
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
    """A task (cpg.sweeps.tasks): trials of one source gait started from one settled snapshot. A
    trial's numbers do not depend on which chunk it is in (each starts from the same state)."""

    source: str
    jobs: tuple[tuple[str, float], ...]
    checks: TrialChecks
    point: tuple = ()
    """A grid point of a study (cpg.sweeps.studies) as (name, value) items: strategy, window, pulse."""
    label: str = ""
    forks = True  # a forked copy per trial (_in_fork): cpg.edge.executor keeps it single-threaded

    @property
    def keys(self) -> tuple[str, ...]:
        return tuple(robot_key(self.source, t, c, self.label) for t, c in self.jobs)

    def inputs(self) -> dict:
        from ..sim.simulation import SimConfig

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
    """Every trial of the tasks through ``runner`` (cpg.sweeps.tasks.Runner), sorted by pair and time."""
    trials = [t for rows in runner(tasks) for t in rows]
    return sorted(trials, key=lambda t: (t["source"], t["target"], t["command_time_s"]))


def speed_trial(gait: str, mapping: str, duration_s: float, settle_s: float, engine: str = DEFAULT_ENGINE) -> dict:
    from .runs import RunSpec, run

    try:
        result, _ = run(RunSpec(gait=gait, mapping=mapping, duration_s=duration_s, settle_s=settle_s, stop_on_fall=False,
                                engine=engine))
        s = result.summary
        return {"gait": gait, "mapping": mapping, "engine": engine, "speed_m_per_s": s["mean_speed_m_per_s"],
                "std_m_per_s": s["std_speed_m_per_s"], "fallen": s["fallen"],
                "heading_drift_rad": s["heading_drift_rad"], "com_height_m": s["mean_com_height_m"],
                "final_gait": result.final_gait, "error": result.error}
    except Exception as exc:
        return {"gait": gait, "mapping": mapping, "engine": engine, "speed_m_per_s": math.nan, "std_m_per_s": math.nan,
                "fallen": None, "error": f"{type(exc).__name__}: {exc}"}


@dataclass(frozen=True)
class SpeedTask:
    """A task (cpg.sweeps.tasks): one Table 5 run of a gait with a mapping."""

    gait: str
    mapping: str
    duration_s: float
    settle_s: float
    engine: str = DEFAULT_ENGINE
    forks = False

    @property
    def keys(self) -> tuple[str, ...]:
        return (f"{self.gait}|{self.mapping}",)

    def run(self) -> list[dict]:
        return [{"key": self.keys[0], **speed_trial(self.gait, self.mapping, self.duration_s, self.settle_s, self.engine)}]

    def failed_rows(self, error: str) -> list[dict]:
        return [{"key": self.keys[0], "gait": self.gait, "mapping": self.mapping, "engine": self.engine,
                 "speed_m_per_s": math.nan,
                 "std_m_per_s": math.nan, "fallen": None, "error": error}]
