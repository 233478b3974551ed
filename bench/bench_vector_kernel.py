"""The vector kernel (``kernel="vector"``) against the exact kernel and the numpy reference, in one run.

(a) exp_vector (cpg.model._kernel) against np.exp: the largest relative error and ulps over
    the arguments -|u| the logistic sees on the five gaits' traces (u = f_ci + b y - b z of
    eq. (stein model), from (b)'s reference states) and over the whole clamp range [-708, 0];
(b) 20 s traces of the five gaits (dt = 1e-4 s, one batch of five trials, x every 10 ms and the
    final state): the largest relative difference |kernel - ref| / |ref| of each kernel to the
    numpy RK4 (cpg.model.integrate.rk4_step);
(c) throughput, one thread (CPU seconds of the calling thread, best of ``--rounds``
    interleaved rounds): logistic evaluations per second of the batched run of
    bench/bench_kernel.py with each kernel, and vector / exact; also both logistic loops;
(d) ``cpg table --trials N`` (all three variants, 20 pairs) with each kernel, in this process
    through the same tasks: every trial's early and late label and execution time compared,
    the differing trials listed, and the wall time of each.

    python bench/bench_vector_kernel.py [--table-trials 50] [--skip-table] [--rounds 3]
"""

from __future__ import annotations

import argparse
import os
import pathlib
import sys
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))  # this tree's cpg, not an installed one

import numba  # noqa: E402
import numpy as np  # noqa: E402

from bench_kernel import Batch, best_time, limit_rate  # noqa: E402
from cpg.model import _kernel  # noqa: E402
from cpg.model import integrate, rk4_step  # noqa: E402
from cpg.model import driving_signal, gait_params, stack_params  # noqa: E402
from cpg.paper import initial_state  # noqa: E402
from cpg.paper import GAIT_NAMES  # noqa: E402
from cpg.paper import LATE_CHECK_S  # noqa: E402

DT_S = 1e-4
TRACE_S = 20.0
SAMPLE_EVERY = 100  # steps: x every 10 ms


def ulps(value: np.ndarray, ref: np.ndarray) -> np.ndarray:
    return np.abs(value - ref) / np.spacing(np.abs(ref))


def exp_error(lo: float, n: int = 4_000_001) -> tuple[float, float]:
    """(largest relative error, largest error in ulps) of exp_vector against np.exp over [lo, 0]."""
    x = np.linspace(lo, 0.0, n)
    out = np.empty_like(x)
    _kernel.exp_loop(x, out)
    ref = np.exp(x)
    return float(np.max(np.abs(out - ref) / ref)), float(np.max(ulps(out, ref)))


def five_gaits():
    params = stack_params([gait_params(g, 1) for g in GAIT_NAMES])
    return params, np.repeat(initial_state()[None], len(GAIT_NAMES), axis=0)


def reference_trace(params, state0, n_steps: int) -> tuple[np.ndarray, np.ndarray, float]:
    """numpy RK4: (x every SAMPLE_EVERY steps (m, 5, 8), final state, largest |u| seen at the samples)."""
    s = state0.copy()
    rows, u_max = [], 0.0
    b = params.stein.adaptation
    for k in range(n_steps):
        s = rk4_step(s, params, k * DT_S, DT_S)
        if (k + 1) % SAMPLE_EVERY == 0:
            rows.append(s[:, 0, :].copy())
            u = driving_signal(s, params, (k + 1) * DT_S) + b * s[:, 1, :] - b * s[:, 2, :]
            u_max = max(u_max, float(np.max(np.abs(u))))
    return np.array(rows), s, u_max


def relative(a: np.ndarray, ref: np.ndarray) -> float:
    return float(np.max(np.abs(a - ref) / np.maximum(np.abs(ref), 1e-12)))


def table_rows(trials: int, kernel: str) -> tuple[dict, float]:
    """Every trial's row of ``cpg table --trials N`` (the CLI's run and tasks) with ``kernel``, by key."""
    from cpg.edge import TABLE_CHUNK
    from cpg.sweeps import success_table
    from cpg.sweeps import run_serially
    from cpg.transitions import TransitionRun

    rows: dict = {}

    def runner(tasks):
        out = run_serially(tasks)
        for part in out:
            for r in part:
                rows[r["key"]] = r
        return out

    t0 = time.perf_counter()
    success_table(n_trials=trials, run=TransitionRun(late_after_s=LATE_CHECK_S, kernel=kernel), runner=runner,
                  chunk=TABLE_CHUNK)
    return rows, time.perf_counter() - t0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--table-trials", type=int, default=50, help="command times per transition of (d)")
    ap.add_argument("--skip-table", action="store_true", help="leave (d) out")
    ap.add_argument("--trials", type=int, default=512, help="trials of (c)'s batched run")
    ap.add_argument("--steps", type=int, default=2000, help="RK4 steps of (c)'s batched run")
    ap.add_argument("--rounds", type=int, default=3)
    args = ap.parse_args(argv)
    print(f"load average at start {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores, numba {numba.__version__}, "
          f"{numba.get_num_threads()} threads", flush=True)

    params, state0 = five_gaits()
    n_steps = int(round(TRACE_S / DT_S))
    ref_x, ref_final, u_max = reference_trace(params, state0, n_steps)
    print(f"(a) the logistic's argument on the five gaits' 20 s traces: |u| <= {u_max:.3f}")
    for lo in (-u_max, -708.0):
        rel, ulp = exp_error(lo)
        print(f"(a) exp_vector vs np.exp over [{lo:.3f}, 0]: largest relative error {rel:.2e} = {ulp:.1f} ulp",
              flush=True)
    for kernel in ("exact", "vector"):
        final, rec = integrate(state0, params, 0.0, DT_S, n_steps, SAMPLE_EVERY, parallel=False, kernel=kernel)
        per_gait = [relative(np.concatenate([rec[:, g], final[g:g + 1, 0]]),
                             np.concatenate([ref_x[:, g], ref_final[g:g + 1, 0]])) for g in range(len(GAIT_NAMES))]
        print(f"(b) {kernel:>6} kernel vs numpy rk4_step, 20 s: largest relative difference "
              f"{max(max(per_gait), relative(final, ref_final)):.2e} ("
              + ", ".join(f"{g} {e:.1e}" for g, e in zip(GAIT_NAMES, per_gait)) + ")", flush=True)

    batch = Batch(_kernel, args.trials, args.steps)
    batch.run(_kernel.advance_serial_vector, 2)  # compile / load the cache
    u = np.random.default_rng(0).uniform(-10.0, 10.0, 4096)
    out = np.empty_like(u)
    _kernel.logistic_loop_vector(u, out)
    best: dict[str, float] = {}
    for _ in range(args.rounds):
        for name, entry in (("exact", _kernel.advance_serial), ("vector", _kernel.advance_serial_vector)):
            best[name] = max(best.get(name, 0.0), batch.rate(entry))
        best["limit"] = max(best.get("limit", 0.0), limit_rate())
        wall = best_time(lambda: [_kernel.logistic_loop_vector(u, out) for _ in range(200)], 3)
        best["limit vector"] = max(best.get("limit vector", 0.0), 4096 * 200 / wall)
    limit = best["limit"]
    print(f"(c) logistic loops, one thread: libm exp {limit / 1e6:.1f} M/s, exp_vector "
          f"{best['limit vector'] / 1e6:.1f} M/s ({best['limit vector'] / limit:.2f}x)")
    for name in ("exact", "vector"):
        print(f"(c) {name:>6} kernel, {args.trials} trials x {args.steps} steps, one thread: "
              f"{best[name] / 1e6:.1f} M logistic/s = {best[name] / limit:.2f} of the libm logistic loop")
    print(f"(c) vector / exact kernel throughput: {best['vector'] / best['exact']:.2f}x", flush=True)

    if args.skip_table:
        return 0
    rows, walls = {}, {}
    for kernel in ("exact", "vector"):
        rows[kernel], walls[kernel] = table_rows(args.table_trials, kernel)
        print(f"(d) cpg table --trials {args.table_trials} with the {kernel} kernel: {len(rows[kernel])} trials "
              f"in {walls[kernel]:.1f} s wall", flush=True)
    a, b = rows["exact"], rows["vector"]
    assert a.keys() == b.keys(), "the two tables ran different trials"
    fields = ("early_outcome", "late_outcome", "execution_time_s")
    differ = [k for k in a if any(a[k][f] != b[k][f] for f in fields)]
    print(f"(d) trials whose early label, late label or execution time differ: {len(differ)} of {len(a)}")
    for k in differ:
        print("    " + k + ": " + "; ".join(f"{f} {a[k][f]!r} -> {b[k][f]!r}" for f in fields if a[k][f] != b[k][f]))
    print(f"(d) vector / exact wall time of the table: {walls['vector'] / walls['exact']:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
