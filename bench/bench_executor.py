"""Wall time of the execution layer (cpg.edge.executor): 1 vs 2 local processes, and a Dask local
cluster of 2 workers vs the process pool, on a network table and a robot table; per-trial cost;
the overhead per task (empty tasks); the projected wall time of Table 6 at 500 command times a
pair (10 000 robot trials).

Every figure is measured in this run on this machine; ratios are against the 1-process run of
the same batch. The machine is shared: each case runs --repeats times, the cases interleaved
(pool x1, pool x2, cluster x2, pool x1, ...), and the shortest wall of each case is the one
compared (as timeit does: noise only ever adds time). A run's clock starts before the executor;
its workers are started first (Executor.start_workers: the processes, numpy, numba and the
kernel's cached code, about 1 s a process), then the batch runs: the speed-ups are of the batch
on started workers (the trials per second of a long run, such as Table 6 at 500 a pair, where
the start-up is 1 s of hours), and, printed beside them, of the whole run, start-up included. The projection: Table 6 at 500 a pair is 500 tasks of 20 trials (one 10 s
settle each, timed here in this process), the per-trial cost from the 1-process robot run
with its settles taken off, the measured overhead per task, perfect scaling over workers (up to
500 stay busy; ceil(500 / workers) rounds of tasks), plus the start-up measured here.

The "compute" batch (tasks of arithmetic only, no memory traffic) is the baseline of the
speed-ups: the 2-process speed-up this machine gives pure computation in the same run.

    python bench/bench_executor.py [--net-trials 200] [--robot-trials 4] [--robot-chunk 2] [--repeats 3] [--skip-dask] [--skip-network]
                                   [--compute-tasks 8]
"""

from __future__ import annotations

import argparse
import math
import os
import time
from dataclasses import dataclass


@dataclass(frozen=True)
class EmptyTask:
    """A task that does nothing: what remains of its wall time is the executor's overhead."""

    i: int
    forks = False

    @property
    def keys(self):
        return (f"empty|{self.i}",)

    def run(self):
        return [{"key": self.keys[0]}]


@dataclass(frozen=True)
class ComputeTask:
    """Arithmetic only (the kernel's logistic loop over 4096 values, in L1 cache): what two
    processes of pure computation get from this machine's two cores is the ceiling of any
    executor's speed-up here (cores shared by the host, other tenants)."""

    i: int
    repeats: int = 60_000
    forks = False

    @property
    def keys(self):
        return (f"compute|{self.i}",)

    def run(self):
        import numpy as np

        from cpg.model import _kernel

        u = np.linspace(-10.0, 10.0, 4096)
        out = np.empty_like(u)
        for _ in range(self.repeats):
            _kernel.logistic_loop(u, out)
        return [{"key": self.keys[0], "sum": float(out.sum())}]


def timed_run(make_tasks, collect, workers: int, scheduler: str | None, imports: tuple[str, ...] = (),
              forking: bool = False):
    """(wall, start-up, rows, CPU): the start-up is the executor's start with every worker
    started and ``imports`` imported in each (Executor.start_workers; with ``forking`` in a Dask
    worker's helper process too), inside the wall."""
    from cpg.edge import BatchRunner, Executor

    t0, c0 = time.perf_counter(), cpu_s()
    with Executor(workers, scheduler) as ex:
        ex.start_workers(imports, forking)
        t_up = time.perf_counter() - t0
        runner = BatchRunner(ex, desc=f"{scheduler or 'pool'} x{workers}")
        rows = runner(make_tasks())
        runner.close()
    return time.perf_counter() - t0, t_up, collect(rows), cpu_s() - c0


def cpu_s() -> float:
    """CPU seconds of this process and of its finished (reaped) child processes: the pool's
    workers and their helper processes, once the executor has closed (not a local cluster's:
    its workers are children of its nannies)."""
    t = os.times()
    return t.user + t.system + t.children_user + t.children_system


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--net-trials", type=int, default=200, help="command times per pair of the network table")
    ap.add_argument("--robot-trials", type=int, default=4, help="command times per pair of the robot table")
    ap.add_argument("--robot-chunk", type=int, default=2, help="trials per task of the robot table")
    ap.add_argument("--repeats", type=int, default=3, help="runs of each case, interleaved; the shortest counts")
    ap.add_argument("--skip-dask", action="store_true")
    ap.add_argument("--skip-network", action="store_true", help="only the robot table, the overhead, the projection")
    ap.add_argument("--compute-tasks", type=int, default=8,
                    help="tasks of arithmetic only (the machine's own 2-process scaling); 0: none")
    args = ap.parse_args()

    from cpg.sweeps import MapGrid, map_plan, map_tasks
    from cpg.transitions import TransitionRun
    from robots.experiments import TrialChecks, command_times, table_tasks

    net_pairs = [("walk", "pace"), ("bound", "trot"), ("trot", "walk"), ("pronk", "bound")]
    run = TransitionRun(late_after_s=10.0)

    def net_tasks():
        tasks = []
        for pair in net_pairs:
            plan, times = map_plan(*pair, None, MapGrid(args.net_trials))
            tasks += map_tasks(plan, times, run, 10.0, 100, label="paper")
        return tasks

    robot_pairs = [("bound", "trot"), ("bound", "walk"), ("bound", "pace"), ("bound", "pronk")]
    checks = TrialChecks("fitted")

    def robot_tasks():  # Table 6's tasks hold 20 trials (500 tasks); here --robot-chunk (8 tasks by default,
        # so that two workers' last tasks end close together; a trial's row does not depend on its chunk)
        return table_tasks(robot_pairs, command_times(args.robot_trials), checks, chunk_trials=args.robot_chunk)

    def flatten(rows):
        return [r for part in rows for r in part]

    cases = [("pool", 1, None), ("pool", 2, None)] + ([] if args.skip_dask else [("local-cluster", 2, "local-cluster")])
    print(f"load average at start {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores, {args.repeats} runs a case")
    results, cpus, batches_s, walls_s = {}, {}, {}, {}
    batches = [("network", net_tasks), ("robot", robot_tasks)][1 if args.skip_network else 0:]
    if args.compute_tasks:
        batches.insert(0, ("compute", lambda: [ComputeTask(i) for i in range(args.compute_tasks)]))
    imports = {"compute": ("cpg.model._kernel",), "network": ("cpg.sweeps.outcome_maps",), "robot": ("robots.experiments.trials",)}
    for name, make in batches:
        n_trials = sum(len(t.keys) for t in make())
        base_rows = None
        runs: dict = {}
        for rep in range(args.repeats):
            for label, workers, scheduler in cases:
                wall, up, rows, cpu = timed_run(make, flatten, workers, scheduler, imports[name], name == "robot")
                if base_rows is not None and rows != base_rows:
                    raise SystemExit(f"{name} {label} x{workers}: rows differ from the 1-process run")
                base_rows = base_rows or rows
                runs.setdefault((label, workers), []).append((wall - up, wall, up, cpu))
        for label, workers, scheduler in cases:
            batch, wall, up, cpu = min(runs[(label, workers)])  # the run whose batch took least
            results[(name, label, workers)] = (wall, up)
            best_wall = min(w for _, w, _, _ in runs[(label, workers)])
            cpus[(name, label, workers)] = cpu = min(c for _, _, _, c in runs[(label, workers)])
            batches_s[(name, label, workers)] = batch
            walls_s[(name, label, workers)] = best_wall
            base, base_cpu = batches_s[(name, "pool", 1)], cpus[(name, "pool", 1)]
            spread = ", ".join(f"{b:.1f}" for b, _, _, _ in runs[(label, workers)])
            print(f"{name:8} {label:14} {workers} worker(s): batch {batch:7.1f} s on started workers "
                  f"({n_trials / batch:6.2f} trials/s, speed-up {base / batch:4.2f}; runs: {spread} s), "
                  f"{up:4.1f} s start-up; with it {best_wall:6.1f} s, speed-up "
                  f"{walls_s[(name, 'pool', 1)] / best_wall:4.2f}; rows equal")
            if scheduler is not None:  # a cluster's workers are its nannies' children, not reaped here
                continue
            print(f"{'':8} {'':14} CPU {cpu / n_trials * 1000:7.1f} ms per trial (all processes, start-up too), "
                  f"{base_cpu / cpu:4.2f} of the 1-process run's CPU efficiency: {workers} cores free would give "
                  f"{workers * base_cpu / cpu:4.2f}x; the processes busy {cpu / (workers * wall):4.2f} of the wall")
        if name != "compute" and ("compute", "pool", 2) in results:
            ceiling = batches_s[("compute", "pool", 1)] / batches_s[("compute", "pool", 2)]
            speed_up = base / batches_s[(name, "pool", 2)]
            print(f"{name:8} 2-process speed-up {speed_up:4.2f} against arithmetic's {ceiling:4.2f} in this run: "
                  f"{speed_up / ceiling:4.2f} of the machine's")
        if not args.skip_dask:
            pool2 = batches_s[(name, "pool", 2)]
            print(f"{name:8} local-cluster / pool with 2 workers: batch {batches_s[(name, 'local-cluster', 2)] / pool2:4.2f}, "
                  f"with start-up {walls_s[(name, 'local-cluster', 2)] / walls_s[(name, 'pool', 2)]:4.2f}")
    for label, workers, scheduler in cases[1:]:
        n_empty = 200
        wall, up, _, _ = timed_run(lambda: [EmptyTask(i) for i in range(n_empty)], flatten, workers, scheduler)
        results[("empty", label)] = (wall - up) / n_empty * workers
        print(f"overhead per task, {label} with {workers} workers: {(wall - up) / n_empty * 1000:.1f} ms wall "
              f"({n_empty} empty tasks, after {up:.1f} s start-up)")
    from robots.experiments import drive
    from robots.sim import Go1Simulation, SimConfig

    t0 = time.perf_counter()
    sim = Go1Simulation("bound", "fitted", SimConfig(trace_s=11.0))
    drive(sim, 10.0)
    sim.close()
    settle_s = time.perf_counter() - t0
    wall1, up1 = results[("robot", "pool", 1)]
    tasks = robot_tasks()
    n_robot = sum(len(t.keys) for t in tasks)
    per_trial = (wall1 - up1 - len(tasks) * settle_s) / n_robot
    overhead = results.get(("empty", "pool"), 0.0)
    print(f"robot trial (until 10 s after the switch, fitted mapping, bound's four pairs), 1 process: "
          f"{per_trial:.2f} s each; a task's 10 s settle: {settle_s:.2f} s; overhead per task {overhead * 1000:.1f} ms")
    total, per_task = 20 * 500, 20
    task_s = settle_s + per_task * per_trial + overhead
    for workers in (1, 2, 16, 64):
        print(f"projected Table 6 at 500 a pair ({total} trials, {total // per_task} tasks) on {workers:2d} workers: "
              f"{(math.ceil(total // per_task / workers) * task_s + up1) / 3600:6.2f} h")


if __name__ == "__main__":
    main()
