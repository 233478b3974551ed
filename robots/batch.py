"""Batch runs in processes: Table 6 (``table``) and Table 5 (``speeds``).

PyBullet holds Python's interpreter lock during a step, so trials run in
processes (concurrent.futures.ProcessPoolExecutor), one PyBullet client each.
A trial that fails (blow-up, exception) is recorded with its message; the
others go on.
"""

from __future__ import annotations

import json
import math
import sys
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


def transition_trial(source: str, target: str, command_time_s: float, mapping: str, after_s: float) -> dict:
    """One transition trial (runs in a worker process)."""
    from .runs import run

    try:
        result, _ = run(
            mapping=mapping, duration_s=command_time_s + after_s, source=source, target=target,
            command_time_s=command_time_s, stop_on_fall=True,
        )
        return {
            "source": source, "target": target, "command_time_s": command_time_s,
            "success": bool(result.success), "fallen": bool(result.summary.get("fallen")),
            "final_gait": result.final_gait, "error": result.error,
        }
    except Exception as exc:  # a trial's failure does not stop the batch
        return {
            "source": source, "target": target, "command_time_s": command_time_s,
            "success": False, "fallen": None, "final_gait": None, "error": f"{type(exc).__name__}: {exc}",
        }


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
    jobs = [(s, t, float(c), args.mapping, after_s) for (s, t) in pairs for c in times]
    trials = _pool_map(transition_trial, jobs, args.workers, "transitions")
    ours = success_table([t for t in trials if "source" in t])
    print(format_table6(ours))
    errors = [t for t in trials if t.get("error")]
    if errors:
        print(f"{len(errors)} trial(s) stopped with an error; first: {errors[0]['error']}")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump({"mapping": args.mapping, "trials_per_pair": args.trials, "after_command_s": after_s,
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
