"""Trials that stop when decided (TransitionRun(stop_when_decided=True)) against running every trial to
the late check, in one run: for each of the 20 pairs (the paper's strategies, N command times over
cpg table's grid, checks at 4 s and 10 s), every trial's early and late label and execution time
compared, the trials decided after the early check counted, and the wall time of both.

    python bench/bench_stop_decided.py [--trials 20] [--pairs walk:trot,...]
"""

from __future__ import annotations

import argparse
import os
import pathlib
import sys
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))  # this tree's cpg, not an installed one

import numpy as np  # noqa: E402

from cpg.paper import LATE_CHECK_S, TRANSITION_PAIRS  # noqa: E402
from cpg.transitions import TransitionRun, run_transitions  # noqa: E402


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=20)
    ap.add_argument("--pairs", default=",".join(f"{s}:{t}" for s, t in TRANSITION_PAIRS))
    args = ap.parse_args(argv)
    pairs = [tuple(p.split(":")) for p in args.pairs.split(",")]
    print(f"load average at start {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores; {args.trials} commands a pair",
          flush=True)
    total = {"full": 0.0, "stop": 0.0}
    n_all = n_decided = n_differ = 0
    for pair in pairs:
        t0 = time.perf_counter()
        full = run_transitions(*pair, args.trials, run=TransitionRun(late_after_s=LATE_CHECK_S))
        t1 = time.perf_counter()
        fast = run_transitions(*pair, args.trials, run=TransitionRun(late_after_s=LATE_CHECK_S, stop_when_decided=True))
        t2 = time.perf_counter()
        total["full"] += t1 - t0
        total["stop"] += t2 - t1
        decided = sum(a is not None and a is b for a, b in zip(fast.readings, fast.late_readings))
        differ = [k for k in range(full.n_trials)
                  if (fast.outcome[k], fast.late_outcome[k]) != (full.outcome[k], full.late_outcome[k])
                  or not np.array_equal(fast.execution_time_s[k], full.execution_time_s[k], equal_nan=True)]
        n_all, n_decided, n_differ = n_all + full.n_trials, n_decided + decided, n_differ + len(differ)
        print(f"{pair[0]}->{pair[1]}: {decided}/{full.n_trials} decided after the early check, "
              f"{len(differ)} differ" + ("" if not differ else ": " + ", ".join(
                  f"{full.command_time_s[k]:.4f} s {full.late_outcome[k]!r} -> {fast.late_outcome[k]!r}"
                  for k in differ)) + f"; wall {t1 - t0:.1f} s full, {t2 - t1:.1f} s stopping", flush=True)
    print(f"all: {n_decided}/{n_all} trials decided, {n_differ} differ; wall stopping / full "
          f"{total['stop'] / total['full']:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
