"""``python -m robots table`` (Table 6), ``speeds`` (Table 5) and ``study`` (Table 6's trials
over a grid): the tasks of :mod:`robots.experiments.trials` through :mod:`cpg.edge.executor`, the flags and the
store's parameters of :mod:`cpg.edge.batch_args`, and the tables printed. Every finished trial can go
to a store (``--store``, ``--resume``; ``--from-store`` redraws).
"""

from __future__ import annotations

import json
import sys
import time

import numpy as np

from cpg.edge import BatchArgs, grid_of, need_pairs, open_batch
from cpg.paper import GAIT_NAMES
from cpg.transitions import SETTLING
from cpg.paper import TRANSITION_PAIRS
from cpg.sweeps import PULSE_AXES

from ..engine import check_engine
from ..model.constants import PAPER_SPEED_M_PER_S, PAPER_SUCCESS_PERCENT, TABLE6_COMMAND_WINDOW_S, check_mapping
from .trials import TRIAL_FIELDS, SpeedTask, TrialChecks, command_times, run_table, table_tasks


def success_percent(trials: list[dict], judge=lambda t: bool(t["success"])) -> dict[tuple[str, str], float]:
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


# A store made before the engine was a choice was made by PyBullet: ``engine`` is kept when it is another.
TABLE_ARGS = BatchArgs("robots table", ("trials", "pairs", "mapping", "after", "late", "pulse_curve"),
                       optional=(("engine", "pybullet"),))
"""What a robot trial's numbers depend on (not --chunk: every trial starts from the same state)."""


def cmd_table(args, bad) -> int:
    try:
        TABLE_ARGS.load(args)
        checks = TrialChecks(args.mapping, args.pulse_curve, args.after, args.late, args.engine)
        pairs = args.pairs or list(TRANSITION_PAIRS)
        times = command_times(args.trials)
        t0 = time.perf_counter()
        with open_batch(args, TABLE_ARGS.params(args, pairs=pairs), "transitions", partial=args.partial) as runner:
            trials = run_table(table_tasks(pairs, times, checks, args.chunk), runner)
            where = "read from the store" if runner.executor is None else runner.executor.describe()
            missing = runner.missing
    except ValueError as exc:
        raise bad(str(exc))
    wall_s = time.perf_counter() - t0
    judged = [t for t in trials if "source" in t]
    early = success_percent(judged, early_success)
    late = success_percent(judged, late_success)
    settling = settling_counts(judged)
    print(format_table6(early, f"Network at {checks.after_s:g} s after the switch is the target, ours / paper (%)"))
    print(format_table6(late, f"At {checks.late_after_s:g} s, and no fall, ours / paper (%)"))
    if settling:
        print("settling (unstable early, the target late): "
              + ", ".join(f"{s}->{t} {n}" for (s, t), n in sorted(settling.items())))
    if missing:
        counts = {}
        for t in judged:
            counts[(t["source"], t["target"])] = counts.get((t["source"], t["target"]), 0) + 1
        print(f"partial: {len(trials)} of {len(trials) + missing} trials in the store; per pair "
              + ", ".join(f"{s}->{t} {counts.get((s, t), 0)}" for s, t in pairs))
    print(f"{len(trials)} trials ({args.trials} command times per pair over {TABLE6_COMMAND_WINDOW_S[0]:g}-"
          f"{TABLE6_COMMAND_WINDOW_S[1]:g} s, each until {checks.late_after_s:g} s after its switch, mapping "
          f"{checks.mapping}, {checks.pulse_curve} pulse edges, engine {checks.engine}) in {wall_s:.0f} s, {where}")
    errors = [t for t in trials if t.get("error")]
    if errors:
        print(f"{len(errors)} trial(s) stopped with an error; first: {errors[0]['error']}")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump({"mapping": checks.mapping, "pulse_curve": checks.pulse_curve, "engine": checks.engine,
                       "trials_per_pair": args.trials,
                       "after_s": checks.after_s, "late_after_s": checks.late_after_s,
                       "snapshot_at_s": TABLE6_COMMAND_WINDOW_S[0], "wall_s": wall_s, "workers": args.workers,
                       "command": "python -m robots " + " ".join(sys.argv[1:]),
                       "early_percent": {f"{s}->{t}": v for (s, t), v in early.items()},
                       "late_percent": {f"{s}->{t}": v for (s, t), v in late.items()},
                       "success_percent": {f"{s}->{t}": v for (s, t), v in success_percent(judged).items()},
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


SPEEDS_ARGS = BatchArgs("robots speeds", ("mappings", "duration", "settle"), optional=(("engine", "pybullet"),))


def cmd_speeds(args, bad) -> int:
    try:
        SPEEDS_ARGS.load(args)
        mappings = list(args.mappings)
        for m in mappings:
            check_mapping(m)
        check_engine(args.engine)
        if not args.duration > 0:
            raise ValueError(f"duration {args.duration} s: must be > 0")
        if not 0 <= args.settle < args.duration:
            raise ValueError(f"settle {args.settle} s: allowed range is [0, {args.duration})")
        tasks = [SpeedTask(g, m, args.duration, args.settle, args.engine) for m in mappings for g in GAIT_NAMES]
        with open_batch(args, SPEEDS_ARGS.params(args), "gaits") as runner:
            rows = [{k: v for k, v in r.items() if k != "key"} for part in runner(tasks) for r in part]
    except ValueError as exc:
        raise bad(str(exc))
    print(format_table5(rows))
    print(f"engine {args.engine}")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump({"engine": args.engine, "rows": rows, "paper": dict(PAPER_SPEED_M_PER_S)}, fh, indent=1)
        print(f"wrote {args.json}")
    return 0


STUDY_AXES = ("mapping", "pulse_curve", "strategy", "window", *PULSE_AXES)
"""Grid axes of ``robots study`` (cpg.sweeps.studies; the mapping besides the plan's)."""
STUDY_ARGS = BatchArgs("robots study", ("pairs", "grid", "trials", "mapping", "after", "late", "pulse_curve"),
                       optional=(("engine", "pybullet"),))


def cmd_study(args, bad) -> int:
    """Table 6's trials over a grid of mapping, pulse edges, strategy, window and pulse values."""
    from cpg.sweeps import point_label, point_plan

    from ..model.constants import MAPPING_NAMES

    try:
        STUDY_ARGS.load(args)
        need_pairs(args)
        points = grid_of(args, STUDY_AXES, {"mapping": MAPPING_NAMES})
        times = command_times(args.trials)
        tasks, labels = [], []
        for point in points:
            checks = TrialChecks(point.get("mapping", args.mapping), point.get("pulse_curve", args.pulse_curve),
                                 args.after, args.late, args.engine)
            for s, t in args.pairs:  # every plan checked before anything runs
                point_plan(s, t, point, checks.pulse_curve)
            labels.append((point_label(point), checks))
            tasks += table_tasks(args.pairs, times, checks, args.chunk, tuple(point.items()), point_label(point))
        t0 = time.perf_counter()
        with open_batch(args, STUDY_ARGS.params(args), "study") as runner:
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
        early, late = success_percent(mine, early_success), success_percent(mine, late_success)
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
            json.dump({"params": STUDY_ARGS.params(args), "command": "python -m robots " + " ".join(sys.argv[1:]),
                       "points": out, "trials": sorted(trials, key=lambda t: t["key"])}, fh, indent=1)
        print(f"wrote {args.json}")
    return 0
