"""Batch runs in processes: Table 6 (``table``) and Table 5 (``speeds``).

PyBullet holds Python's interpreter lock during a step, so trials run in
processes (concurrent.futures.ProcessPoolExecutor), one PyBullet client each.
Table 6: each pool task simulates its source gait once to 10 s and starts each of its
trials from there as a forked copy of itself (:func:`trials_from_snapshot`), which is
bit-identical to a run from t = 0. A trial that fails (blow-up, exception) is recorded
with its message; the others go on.
"""

from __future__ import annotations

import json
import math
import os
import pickle
import sys
import time
from concurrent.futures import ProcessPoolExecutor, as_completed

import numpy as np
from tqdm import tqdm

from cpg.constants import GAIT_NAMES, TRANSITION_PAIRS

from .constants import MAPPING_NAMES, PAPER_SPEED_M_PER_S, PAPER_SUCCESS_PERCENT, TABLE6_COMMAND_WINDOW_S

AFTER_COMMAND_S = 8.0
"""A table trial runs this long after its command time (its last 3 s are classified)."""


def command_times(trials: int) -> np.ndarray:
    """``trials`` command times evenly spread over [10, 11) s (Table 6)."""
    low, high = TABLE6_COMMAND_WINDOW_S
    return low + (high - low) * np.arange(trials) / trials


CHUNK_TRIALS = 50
"""Trials per pool task in ``table``: each task settles its source gait once, then runs its
trials from that snapshot."""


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


def trials_from_snapshot(source: str, jobs: list[tuple[str, float]], mapping: str, after_s: float,
                         settle_at_s: float = TABLE6_COMMAND_WINDOW_S[0], keep_samples: bool = False,
                         method: str = "fork"):
    """Transitions from ``source``, commanded at (target, command_time_s) in ``jobs``, each
    running ``after_s`` past its command; the source gait runs from t = 0 to ``settle_at_s``
    once and every trial starts from that snapshot (command times >= settle_at_s). With
    method "fork" each trial's figures are those of :func:`robots.runs.run` with the same
    arguments, bit for bit. Returns [(RunResult, samples or None)] in the order of ``jobs``."""
    from .mappings import NonFiniteTargetError
    from .runs import DEFAULT_SETTLE_S, RunResult, drive, summarize
    from .sim import Go1Simulation, SimulationBlowUpError

    if method not in SNAPSHOT_METHODS or (method == "fork" and not hasattr(os, "fork")):
        raise ValueError(f"snapshot method {method!r}: allowed are {', '.join(SNAPSHOT_METHODS)} (fork needs os.fork)")
    for target, command_time_s in jobs:
        if not command_time_s >= settle_at_s - 1e-9:
            raise ValueError(f"command time {command_time_s} s: must be >= the snapshot time {settle_at_s} s")
    sim = Go1Simulation(source, mapping)
    out = []

    def trial(target: str, command_time_s: float):
        result = RunResult(f"{source}->{target}", mapping, command_time_s + after_s, source, target,
                           float(command_time_s))
        try:
            drive(sim, command_time_s + after_s, target, command_time_s, stop_on_fall=True)
        except (NonFiniteTargetError, SimulationBlowUpError) as exc:
            result.error = str(exc)
        summarize(sim, result, DEFAULT_SETTLE_S)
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
                result = RunResult(f"{source}->{target}", mapping, command_time_s + after_s, source, target,
                                   float(command_time_s))
                result.error = settle_error or f"{source} fell at {sim.metrics.fall_time_s:.2f} s, before the command"
                summarize(sim, result, DEFAULT_SETTLE_S)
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


def transition_chunk(source: str, jobs: list[tuple[str, float]], mapping: str, after_s: float) -> list[dict]:
    """A pool task: trials_from_snapshot as JSON-ready dicts (a failure marks its trials)."""
    try:
        results = trials_from_snapshot(source, jobs, mapping, after_s)
    except Exception as exc:  # a task's failure does not stop the batch
        return [{"source": source, "target": t, "command_time_s": c, "success": False, "fallen": None,
                 "final_gait": None, "error": f"{type(exc).__name__}: {exc}"} for t, c in jobs]
    return [{"source": source, "target": r.target, "command_time_s": r.command_time_s, "success": bool(r.success),
             "fallen": bool(r.summary.get("fallen")), "fall_time_s": r.summary.get("fall_time_s"),
             "final_gait": r.final_gait, "error": r.error} for r, _ in results]


def table_tasks(pairs: list[tuple[str, str]], times: np.ndarray, mapping: str, after_s: float,
                chunk_trials: int = CHUNK_TRIALS) -> list[tuple]:
    """Pool tasks (source, jobs, mapping, after_s): each source's trials in strided chunks of
    at most chunk_trials, so chunks mix targets and command times and take similar time."""
    tasks = []
    for source in dict.fromkeys(s for s, _ in pairs):
        jobs = [(t, float(c)) for (s, t) in pairs if s == source for c in times]
        n_chunks = max(1, math.ceil(len(jobs) / chunk_trials))
        for k in range(n_chunks):
            tasks.append((source, jobs[k::n_chunks], mapping, after_s))
    return tasks


def _pool_chunks(tasks: list[tuple], workers: int) -> list[dict]:
    """Run table tasks in processes, a progress bar counting trials; a crashed worker marks its trials."""
    total = sum(len(t[1]) for t in tasks)
    out: list[list[dict] | None] = [None] * len(tasks)
    bar = tqdm(total=total, desc="transitions", unit="trial", file=sys.stderr)
    if workers == 1:
        for i, task in enumerate(tasks):
            out[i] = transition_chunk(*task)
            bar.update(len(task[1]))
    else:
        with ProcessPoolExecutor(max_workers=workers) as pool:
            futures = {pool.submit(transition_chunk, *task): i for i, task in enumerate(tasks)}
            for fut in as_completed(futures):
                i = futures[fut]
                source, jobs = tasks[i][0], tasks[i][1]
                try:
                    out[i] = fut.result()
                except Exception as exc:
                    out[i] = [{"source": source, "target": t, "command_time_s": c, "success": False,
                               "fallen": None, "final_gait": None, "error": f"{type(exc).__name__}: {exc}"}
                              for t, c in jobs]
                bar.update(len(jobs))
    bar.close()
    trials = [t for chunk in out for t in chunk]  # type: ignore[union-attr]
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


def _pool_map(fn, jobs: list[tuple], workers: int, desc: str) -> list[dict]:
    results: list[dict | None] = [None] * len(jobs)
    if workers == 1:
        for i, job in enumerate(tqdm(jobs, desc=desc, file=sys.stderr)):
            results[i] = fn(*job)
        return results  # type: ignore[return-value]
    with ProcessPoolExecutor(max_workers=workers) as pool:
        futures = {pool.submit(fn, *job): i for i, job in enumerate(jobs)}
        for fut in tqdm(as_completed(futures), total=len(jobs), desc=desc, file=sys.stderr):
            i = futures[fut]
            try:
                results[i] = fut.result()
            except Exception as exc:  # a crashed worker: keep the others
                results[i] = {"job": list(jobs[i]), "success": False, "error": f"{type(exc).__name__}: {exc}"}
    return results  # type: ignore[return-value]


def parse_pairs(text: str | None) -> list[tuple[str, str]]:
    if text is None:
        return list(TRANSITION_PAIRS)
    pairs = []
    for item in text.split(","):
        parts = item.strip().split(":")
        pair = tuple(parts)
        if len(parts) != 2 or pair not in TRANSITION_PAIRS:
            raise ValueError(f"transition pair {item!r}: allowed are source:target of two different gaits "
                             f"among {', '.join(GAIT_NAMES)}")
        pairs.append(pair)
    return pairs


def success_table(trials: list[dict]) -> dict[tuple[str, str], float]:
    by_pair: dict[tuple[str, str], list[bool]] = {}
    for t in trials:
        by_pair.setdefault((t["source"], t["target"]), []).append(bool(t["success"]))
    return {pair: 100.0 * float(np.mean(v)) for pair, v in by_pair.items()}


def format_table6(ours: dict[tuple[str, str], float]) -> str:
    """Rows: gait after; columns: gait before (as Table 6). Each cell 'ours / paper' in %."""
    head = "after \\ before".ljust(15) + "".join(g.rjust(15) for g in GAIT_NAMES)
    lines = ["Success rate, ours / paper (%)", head]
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


def cmd_table(args, bad) -> int:
    try:
        if args.trials < 1:
            raise ValueError(f"trials {args.trials}: must be >= 1")
        if args.workers < 1:
            raise ValueError(f"workers {args.workers}: must be >= 1")
        if args.mapping not in MAPPING_NAMES:
            raise ValueError(f"mapping {args.mapping!r}: allowed are {', '.join(MAPPING_NAMES)}")
        if not args.duration > TABLE6_COMMAND_WINDOW_S[1]:
            raise ValueError(f"duration {args.duration} s: must be > {TABLE6_COMMAND_WINDOW_S[1]} (after the last command)")
        pairs = parse_pairs(args.pairs)
    except ValueError as exc:
        raise bad(str(exc))
    times = command_times(args.trials)
    after_s = max(3.5, args.duration - TABLE6_COMMAND_WINDOW_S[1])
    t0 = time.perf_counter()
    trials = _pool_chunks(table_tasks(pairs, times, args.mapping, after_s), args.workers)
    wall_s = time.perf_counter() - t0
    ours = success_table([t for t in trials if "source" in t])
    print(format_table6(ours))
    print(f"{len(trials)} trials ({args.trials} command times per pair over {TABLE6_COMMAND_WINDOW_S[0]:g}-"
          f"{TABLE6_COMMAND_WINDOW_S[1]:g} s, {after_s:g} s after each command, mapping {args.mapping}) "
          f"in {wall_s:.0f} s with {args.workers} worker(s)")
    errors = [t for t in trials if t.get("error")]
    if errors:
        print(f"{len(errors)} trial(s) stopped with an error; first: {errors[0]['error']}")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump({"mapping": args.mapping, "trials_per_pair": args.trials, "after_command_s": after_s,
                       "snapshot_at_s": TABLE6_COMMAND_WINDOW_S[0], "wall_s": wall_s, "workers": args.workers,
                       "command": "python -m robots " + " ".join(sys.argv[1:]),
                       "success_percent": {f"{s}->{t}": v for (s, t), v in ours.items()},
                       "paper_percent": {f"{s}->{t}": v for (s, t), v in PAPER_SUCCESS_PERCENT.items()},
                       "trials": trials}, fh, indent=1)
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
            if m not in MAPPING_NAMES:
                raise ValueError(f"mapping {m!r}: allowed are {', '.join(MAPPING_NAMES)}")
        if args.workers < 1:
            raise ValueError(f"workers {args.workers}: must be >= 1")
        if not args.duration > 0:
            raise ValueError(f"duration {args.duration} s: must be > 0")
        if not 0 <= args.settle < args.duration:
            raise ValueError(f"settle {args.settle} s: allowed range is [0, {args.duration})")
    except ValueError as exc:
        raise bad(str(exc))
    jobs = [(g, m, args.duration, args.settle) for m in mappings for g in GAIT_NAMES]
    rows = _pool_map(speed_trial, jobs, args.workers, "gaits")
    print(format_table5(rows))
    if args.json:
        with open(args.json, "w") as fh:
            json.dump({"rows": rows, "paper": dict(PAPER_SPEED_M_PER_S)}, fh, indent=1)
        print(f"wrote {args.json}")
    return 0
