"""Outcome maps refined at their edges against the full maps (issue 23, item 3), in one run.

For each Wait pair (Wait & Switch: walk:trot walk:pace trot:pace pace:trot; Wait & Power Pair:
bound:walk bound:trot bound:pace pronk:trot pronk:pace), the map ``cpg windows`` draws (the
paper's strategy without its wait, the pair's pulse; early and late checks at the defaults):

(a) the full map of N commands (default 500), every trial run (kept in ``--cache``, a JSON
    lines file, so a stopped run resumes where it was);
(b) the refinement replayed on the full map's outcomes (cpg.sweeps.outcome_maps.refine with the
    full map's trials as the oracle) for strides 2, 4, 8, 16 and for the grids of N, N/2, N/4
    commands (each the full grid's every 1st, 2nd, 4th command): the commands whose filled
    outcome (early and late label) differs from the full map's, and the share of trials run;
(c) with ``--run``: the refined map actually run (stride ``--stride``, default REFINE_STRIDE)
    and compared command by command with (a); wall time of (a) and (c) in this run.

    python bench/bench_refined_maps.py [--n 500] [--cache /tmp/refined_full.jsonl] [--run] [--pairs walk:trot]
"""

from __future__ import annotations

import argparse
import json
import os
import pathlib
import sys
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))  # this tree's cpg, not an installed one

import numpy as np  # noqa: E402

from cpg.paper import EARLY_CHECK_S, LATE_CHECK_S, PAPER_TRANSITIONS  # noqa: E402
from cpg.sweeps import (  # noqa: E402
    REFINE_STRIDE, MapGrid, filled, outcome_map, outcome_of, plan_without_wait, refine, refined_rows,
)
from cpg.transitions import TransitionRun  # noqa: E402

WAIT_PAIRS = (("walk", "trot"), ("walk", "pace"), ("trot", "pace"), ("pace", "trot"), ("bound", "walk"),
              ("bound", "trot"), ("bound", "pace"), ("pronk", "trot"), ("pronk", "pace"))
RUN = TransitionRun(after_s=EARLY_CHECK_S, late_after_s=LATE_CHECK_S)  # cpg windows' defaults
STRIDES = (2, 4, 8, 16)
CHUNK = 100  # cpg windows' chunk


def plan_of(pair):
    paper = PAPER_TRANSITIONS[pair]
    return plan_without_wait(*pair, paper.strategy, paper.pulse)


def full_outcomes(pair, n: int, cache: pathlib.Path) -> tuple[list[tuple], float | None]:
    """(early, late) label of every command of the full map, from the cache or run now (wall s, None if cached)."""
    key = f"{pair[0]}:{pair[1]}:{n}"
    if cache.exists():
        for line in cache.read_text().splitlines():
            rec = json.loads(line)
            if rec["key"] == key:
                return [tuple(o) for o in rec["outcomes"]], rec["wall_s"]
    t0 = time.perf_counter()
    m = outcome_map(plan_of(pair), MapGrid(n), RUN, chunk=CHUNK)
    wall = time.perf_counter() - t0
    outcomes = list(zip(m.outcome, m.late_outcome))
    with cache.open("a") as fh:
        fh.write(json.dumps({"key": key, "outcomes": outcomes, "wall_s": wall}) + "\n")
    return outcomes, wall


def replay(outcomes: list[tuple], stride: int) -> tuple[list[int], int]:
    """(commands whose filled outcome differs from the full map's, trials run) of the refinement."""
    computed = refine(len(outcomes), stride, lambda idx: [outcomes[i] for i in idx])
    got = filled(len(outcomes), computed)
    return [i for i, (a, b) in enumerate(zip(got, outcomes)) if a != b], len(computed)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=500, help="commands of the full grid")
    ap.add_argument("--cache", default="/tmp/refined_full.jsonl", help="JSON lines file of the full maps' outcomes")
    ap.add_argument("--run", action="store_true", help="also run the refined maps and compare them (c)")
    ap.add_argument("--stride", type=int, default=REFINE_STRIDE)
    ap.add_argument("--pairs", default=",".join(f"{s}:{t}" for s, t in WAIT_PAIRS))
    args = ap.parse_args(argv)
    pairs = [tuple(p.split(":")) for p in args.pairs.split(",")]
    cache = pathlib.Path(args.cache)
    print(f"load average at start {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores; N = {args.n}", flush=True)
    holds: dict[tuple, list] = {}
    for pair in pairs:
        outcomes, wall = full_outcomes(pair, args.n, cache)
        print(f"{pair[0]}->{pair[1]} ({plan_of(pair).strategy}): full map of {args.n} commands, "
              f"{len(set(outcomes))} outcomes" + ("" if wall is None else f", {wall:.1f} s wall"), flush=True)
        for every in (1, 2, 4):
            sub = outcomes[::every]
            for stride in STRIDES:
                wrong, n_run = replay(sub, stride)
                holds.setdefault((len(sub), stride), []).append(len(wrong))
                where = ("" if not wrong else "; differ at commands " + ", ".join(str(i * every) for i in wrong[:12])
                         + (" ..." if len(wrong) > 12 else ""))
                print(f"  (b) N = {len(sub):3d}, stride {stride:2d}: {n_run:3d} trials "
                      f"({100 * n_run / len(sub):4.1f}%), {len(wrong)} commands differ{where}")
        if args.run:
            plan = plan_of(pair)
            grid = MapGrid(args.n)
            t0 = time.perf_counter()
            rows = refined_rows(plan, grid.times(pair[0]), RUN, grid.settle_s, args.stride, CHUNK)
            t_ref = time.perf_counter() - t0
            got = [outcome_of(r) for r in rows]
            wrong = [i for i, (a, b) in enumerate(zip(got, outcomes)) if a != b]
            n_run = sum("filled_from_s" not in r for r in rows)
            print(f"  (c) refined map run, stride {args.stride}: {n_run} trials, {t_ref:.1f} s wall"
                  + ("" if wall is None else f" ({t_ref / wall:.2f} of the full map's)")
                  + f"; {len(wrong)} commands differ from the full map" + (f": {wrong[:20]}" if wrong else ""),
                  flush=True)
    print("summary: commands differing from the full maps, over the pairs, by grid and stride")
    for (n, stride), wrong in sorted(holds.items()):
        print(f"  N = {n:3d}, stride {stride:2d}: {sum(wrong)} commands on {sum(w > 0 for w in wrong)} of {len(wrong)} "
              f"pairs")
    return 0


if __name__ == "__main__":
    sys.exit(main())
