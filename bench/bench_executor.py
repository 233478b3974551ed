"""Wall time of the execution layer (cpg.executor): 1 vs 2 local processes, and a Dask local
cluster of 2 workers vs the process pool, on a network table and a robot table; per-trial cost;
the projected wall time of Table 6 at 500 command times a pair (10 000 robot trials).

Every figure is measured in this run on this machine; ratios are against the 1-process run of
the same batch. The projection assumes the per-trial cost measured with 1 process and perfect
scaling over workers (Table 6 at 500 a pair is 500 tasks of 20 trials, so up to 500 workers
stay busy), plus the start-up measured here.

    python bench/bench_executor.py [--net-trials 200] [--robot-trials 4] [--skip-dask]
"""

from __future__ import annotations

import argparse
import os
import time


def timed_run(make_tasks, collect, workers: int, scheduler: str | None):
    from cpg.executor import BatchRunner, Executor

    t0 = time.perf_counter()
    with Executor(workers, scheduler) as ex:
        t_up = time.perf_counter() - t0
        runner = BatchRunner(ex, desc=f"{scheduler or 'pool'} x{workers}")
        rows = runner(make_tasks())
        runner.close()
    return time.perf_counter() - t0, t_up, collect(rows)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--net-trials", type=int, default=200, help="command times per pair of the network table")
    ap.add_argument("--robot-trials", type=int, default=4, help="command times per pair of the robot table")
    ap.add_argument("--skip-dask", action="store_true")
    args = ap.parse_args()

    from cpg.outcome_maps import map_plan, map_tasks
    from cpg.transitions import TransitionRun
    from robots.batch import TrialChecks, command_times, table_tasks

    net_pairs = [("walk", "pace"), ("bound", "trot"), ("trot", "walk"), ("pronk", "bound")]
    run = TransitionRun(late_after_s=10.0)

    def net_tasks():
        tasks = []
        for pair in net_pairs:
            plan, times = map_plan(*pair, None, args.net_trials)
            tasks += map_tasks(plan, times, run, 10.0, 100, label="paper")
        return tasks

    robot_pairs = [("bound", "trot"), ("walk", "pace"), ("pronk", "walk"), ("trot", "bound")]
    checks = TrialChecks("fitted")

    def robot_tasks():  # Table 6's tasks: 20 trials each (here fewer, so that 2 workers share 4 tasks)
        return table_tasks(robot_pairs, command_times(args.robot_trials), checks, chunk_trials=args.robot_trials)

    def flatten(rows):
        return [r for part in rows for r in part]

    cases = [("pool", 1, None), ("pool", 2, None)] + ([] if args.skip_dask else [("local-cluster", 2, "local-cluster")])
    print(f"load average at start {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")
    results = {}
    for name, make in (("network", net_tasks), ("robot", robot_tasks)):
        n_trials = sum(len(t.keys) for t in make())
        base_rows = None
        for label, workers, scheduler in cases:
            wall, up, rows = timed_run(make, flatten, workers, scheduler)
            same = base_rows is None or rows == base_rows
            base_rows = base_rows or rows
            results[(name, label, workers)] = (wall, up)
            base = results[(name, "pool", 1)][0]
            print(f"{name:8} {label:14} {workers} worker(s): {wall:7.1f} s wall ({up:4.1f} s start-up), "
                  f"{wall * workers / n_trials * 1000:7.1f} ms x worker per trial, speed-up {base / wall:4.2f}"
                  f"{'' if same else '  ROWS DIFFER'}")
        if not args.skip_dask:
            pool2 = results[(name, "pool", 2)][0]
            print(f"{name:8} local-cluster / pool with 2 workers: {results[(name, 'local-cluster', 2)][0] / pool2:4.2f}")
    wall1, up1 = results[("robot", "pool", 1)]
    n_robot = sum(len(t.keys) for t in robot_tasks())
    per_trial = (wall1 - up1) / n_robot
    print(f"robot trial (until 10 s after the switch, fitted mapping), 1 process: {per_trial:.2f} s each "
          f"(incl. its share of the 10 s settle per task of {args.robot_trials})")
    total = 20 * 500
    for workers in (1, 2, 16, 64):
        print(f"projected Table 6 at 500 a pair ({total} trials) on {workers:2d} workers: "
              f"{(total * per_trial / workers + up1) / 3600:6.2f} h")


if __name__ == "__main__":
    main()
