"""The compiled kernel (cpg.model._kernel) against this machine's limit, measured in one run.

(a) the limit: logistic evaluations per second of one core, the kernel's own logistic in a
    numba loop over a contiguous array (same fast-math flags, one thread);
(b) the kernel: logistic evaluations per second of one thread on a batched integration
    (8 logistic evaluations per derivative, 4 derivatives per RK4 step), and (b) / (a);
    also all threads (per core = divided by the threads);
(c) one trial as the live network steps it (spans of 10 ms, x and F(x1) every 10 steps;
    the compiled window search of a waiting transition).

With ``--baseline REV`` the kernel of git revision REV (its cpg/model/_kernel.py, loaded beside
this one) is measured in the same rounds, so before / after ratios come from one run.
Rates are the best of ``--rounds`` interleaved rounds (the machine may be shared), timed in
CPU seconds of the calling thread, except the all-threads run (wall seconds).

    python bench/bench_kernel.py [--trials 512] [--steps 2000] [--rounds 3] [--baseline 3813863]
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import pathlib
import subprocess
import sys
import tempfile
import time

import numba
import numpy as np

from cpg.model import _kernel
from cpg.paper import initial_state
from cpg.model import rk4_step
from cpg.model import gait_params

ROOT = pathlib.Path(__file__).resolve().parents[1]
DT_S = 1e-4
LOGISTIC_PER_STEP = 8 * 4  # 8 neurons, 4 derivatives per RK4 step


def load_kernel(revision: str, tmp: str):
    """cpg/model/_kernel.py of a git revision, imported as cpg._kernel_<rev> (its relative imports see cpg)."""
    text = subprocess.run(["git", "show", f"{revision}:cpg/model/_kernel.py"], cwd=ROOT, check=True,
                          capture_output=True, text=True).stdout
    path = pathlib.Path(tmp) / f"kernel_{revision}.py"
    path.write_text(text)
    name = f"cpg._kernel_{revision}"
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module


def best_time(fn, rounds: int = 1, clock=time.thread_time) -> float:
    """Shortest of ``rounds`` calls of fn: by default CPU seconds of this thread (a shared,
    loaded machine takes the core away now and then; that time does not count)."""
    best = float("inf")
    for _ in range(rounds):
        t0 = clock()
        fn()
        best = min(best, clock() - t0)
    return best


def limit_rate(n_values: int = 4096, repeats: int = 200) -> float:
    """(a): logistic evaluations per second of one core (cpg.model._kernel.logistic_loop)."""
    u = np.random.default_rng(0).uniform(-10.0, 10.0, n_values)
    out = np.empty_like(u)
    _kernel.logistic_loop(u, out)
    wall = best_time(lambda: [_kernel.logistic_loop(u, out) for _ in range(repeats)], 3)
    return n_values * repeats / wall


class Batch:
    """A batched run of one kernel module: n trials of walk with spread clock origins."""

    def __init__(self, kernel, n_trials: int, n_steps: int):
        self.kernel, self.n_steps = kernel, n_steps
        params = gait_params("walk", n_trials, clock_origin_s=np.linspace(0.0, 0.5, n_trials))
        self.state0 = np.repeat(initial_state()[None], n_trials, axis=0)
        self.args = kernel.kernel_args(params)
        self.params = params
        self.run(kernel.advance_serial, 2)  # compile / load the cache

    def run(self, entry, n_steps: int | None = None) -> np.ndarray:
        s = self.state0.copy()
        bad = np.full((s.shape[0], 2), -1, dtype=np.int64)
        entry(s, 0.0, DT_S, self.n_steps if n_steps is None else n_steps, 0, np.empty((0, s.shape[0], 8)), bad,
              *self.args)
        return s

    def rate(self, entry, clock=time.thread_time) -> float:
        """Logistic evaluations per second."""
        wall = best_time(lambda: self.run(entry), clock=clock)
        return self.state0.shape[0] * self.n_steps * LOGISTIC_PER_STEP / wall


class OneTrial:
    """One trial stepped as cpg.transitions.live does: spans of 100 steps, x and F(x1) every 10 steps."""

    def __init__(self, kernel, spans: int):
        self.kernel, self.spans = kernel, spans
        params = gait_params("walk", 1)
        self.args = kernel.kernel_args(params)
        self.state = initial_state()[None].copy()
        self.bad = np.full((1, 2), -1, dtype=np.int64)
        self.records = np.empty((10, 1, 9))
        self.run()
        self.search()

    def run(self) -> None:
        for k in range(self.spans):
            self.kernel.advance_serial(self.state, k * 100 * DT_S, DT_S, 100, 10, self.records, self.bad, *self.args)

    def search(self) -> int:
        # walk's F(x1) never reaches 0: the search runs all its steps (as a Wait strategy waiting)
        return self.kernel.steps_until_window(self.state, 0.0, DT_S, 100 * self.spans, 0.0, 0.0, self.bad, *self.args)

    def real_time_factors(self) -> tuple[float, float]:
        simulated_s = self.spans * 100 * DT_S
        return simulated_s / best_time(self.run), simulated_s / best_time(self.search)


def reference_error(n_trials: int = 16, n_steps: int = 50) -> float:
    """Largest relative difference of the kernel from the numpy RK4 (cpg.model.integrate.rk4_step)."""
    batch = Batch(_kernel, n_trials, n_steps)
    fast = batch.run(_kernel.advance_serial)
    ref = batch.state0
    for k in range(n_steps):
        ref = rk4_step(ref, batch.params, k * DT_S, DT_S)
    return float(np.max(np.abs(fast - ref) / np.maximum(np.abs(ref), 1e-12)))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=512, help="trials of the batched run")
    ap.add_argument("--steps", type=int, default=2000, help="RK4 steps of the batched run (dt = 1e-4 s)")
    ap.add_argument("--spans", type=int, default=100, help="10 ms spans of the single-trial run")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--baseline", help="git revision whose cpg/model/_kernel.py to measure beside this one")
    args = ap.parse_args(argv)
    print(f"load average at start {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores, "
          f"numba {numba.__version__}, {numba.get_num_threads()} threads, {args.trials} trials x {args.steps} steps")
    with tempfile.TemporaryDirectory() as tmp:
        kernels = {"this": _kernel}
        if args.baseline:
            kernels[args.baseline] = load_kernel(args.baseline, tmp)
        batches = {name: Batch(k, args.trials, args.steps) for name, k in kernels.items()}
        singles = {name: OneTrial(k, args.spans) for name, k in kernels.items()}
        best: dict[str, float] = {}

        def keep(key: str, value: float) -> None:
            best[key] = max(best.get(key, 0.0), value)

        for _ in range(args.rounds):
            keep("limit", limit_rate())
            for name, k in kernels.items():
                keep(f"{name} serial", batches[name].rate(k.advance_serial))
                keep(f"{name} parallel", batches[name].rate(k.advance_parallel, time.perf_counter))
                stepped, searched = singles[name].real_time_factors()
                keep(f"{name} one trial", stepped)
                keep(f"{name} search", searched)
        if args.baseline:
            a, b = batches["this"].run(_kernel.advance_serial), batches[args.baseline].run(kernels[args.baseline].advance_serial)
            print(f"this kernel against {args.baseline}: largest |difference| {np.max(np.abs(a - b)):.2e}")
    print(f"this kernel against the numpy reference: largest relative difference {reference_error():.2e}")
    limit = best["limit"]
    threads = numba.get_num_threads()
    print(f"(a) limit, logistic_loop on one core: {limit / 1e6:7.1f} M logistic/s")
    for name in kernels:
        serial, parallel = best[f"{name} serial"], best[f"{name} parallel"]
        print(f"(b) kernel {name:>9}: one thread {serial / 1e6:6.1f} M/s = {serial / limit:4.2f} of (a); "
              f"{threads} threads {parallel / 1e6:6.1f} M/s = {parallel / threads / limit:4.2f} of (a) per core")
    for name in kernels:
        print(f"(c) one trial {name:>9}: stepping {best[f'{name} one trial']:7.0f}x real time, "
              f"window search {best[f'{name} search']:7.0f}x real time")
    if args.baseline:
        base = args.baseline
        print(f"this / {base}: batched one thread {best['this serial'] / best[f'{base} serial']:4.2f}x, "
              f"{threads} threads {best['this parallel'] / best[f'{base} parallel']:4.2f}x, "
              f"one trial {best['this one trial'] / best[f'{base} one trial']:4.2f}x, "
              f"search {best['this search'] / best[f'{base} search']:4.2f}x")
    return 0


if __name__ == "__main__":
    sys.exit(main())
