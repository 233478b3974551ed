"""Benchmarks of the network integrators, printed as ratios against baselines run in the same process.

    python bench/bench_cpg.py           # full run (includes the 20 x 500 table, a few minutes)
    python bench/bench_cpg.py --quick   # smaller run (table of 20 x 25)

Prints trial-seconds per second (simulated seconds of one trial per wall second) of

* the compiled batched RK4 kernel (cpg.model.integrate.integrate, all cores),
* the numpy RK4 reference (cpg.model.integrate.integrate_reference, batched),
* scipy.integrate.solve_ivp (RK45, one trial at a time, the vector field in numpy),

the real-time factor of one streaming trial (cpg.model.stream.Stepper, spans of 10 ms at
dt = 1e-4; target >= 100x) and of cpg.transitions.live.LiveNetwork while a Wait strategy waits, and the wall time of the 20-transition table with the
paper's strategies (500 command times each, outcome 4 s after the switch; target < 3 min), and
the same with the late check at 10 s.
"""

from __future__ import annotations

import argparse
import os
import sys
import time

import numpy as np
from scipy.integrate import solve_ivp

from cpg.paper import initial_state
from cpg.model import integrate, integrate_reference
from cpg.transitions import LiveNetwork
from cpg.model import gait_params, vector_field
from cpg.model import Stepper
from cpg.sweeps import success_table
from cpg.transitions import TransitionRun
from cpg.transitions import plan_for

DT = 1e-4


def timed(fn):
    t0 = time.perf_counter()
    out = fn()
    return time.perf_counter() - t0, out


def bench_kernel(n_trials: int, span_s: float) -> float:
    params = gait_params("walk", n_trials)
    state = np.repeat(initial_state()[None], n_trials, axis=0)
    integrate(state, params, 0.0, DT, 10)  # compile / load the cache
    wall, _ = timed(lambda: integrate(state, params, 0.0, DT, int(round(span_s / DT))))
    return n_trials * span_s / wall


def bench_numpy(n_trials: int, span_s: float) -> float:
    params = gait_params("walk", n_trials)
    state = np.repeat(initial_state()[None], n_trials, axis=0)
    wall, _ = timed(lambda: integrate_reference(state, params, 0.0, DT, int(round(span_s / DT)), record_every=0))
    return n_trials * span_s / wall


def bench_scipy(span_s: float) -> float:
    params = gait_params("walk", 1)

    def rhs(t, y):
        return vector_field(y.reshape(1, 3, 8), params, t).ravel()

    wall, sol = timed(lambda: solve_ivp(rhs, (0.0, span_s), initial_state().ravel(), method="RK45",
                                        rtol=1e-6, atol=1e-9))
    if not sol.success:
        raise RuntimeError(sol.message)
    return span_s / wall


def bench_stream(span_s: float) -> float:
    stepper = Stepper("walk", dt_s=DT)
    stepper.advance(0.01)  # warm-up
    n = int(round(span_s / 0.01))
    wall, _ = timed(lambda: [stepper.advance(0.01) for _ in range(n)])
    return span_s / wall


def bench_stream_waiting(span_s: float) -> float:
    """Real-time factor of cpg.transitions.live.LiveNetwork while a Wait strategy waits (F(x1) checked every step)."""
    net = LiveNetwork("walk", dt_s=DT)
    net.advance(1.0, record_every=10)
    never = plan_for("walk", "pace", "wait_switch", window=(0.0, 0.0))  # walk's F(x1) never reaches 0

    def run():
        done = 0.0
        while done < span_s:
            net.command("pace", never)  # waits at most two walk cycles, then cancels
            while net.status == "waiting":
                net.advance(0.01, record_every=10)
                done += 0.01

    wall, _ = timed(run)
    return span_s / wall


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="smaller run: short spans, table of 20 x 25")
    args = parser.parse_args(argv)
    quick = args.quick
    print(f"cores: {os.cpu_count()}, dt = {DT:g} s, quick = {quick}")

    kernel = bench_kernel(n_trials=64, span_s=1.0 if quick else 4.0)
    numpy_ref = bench_numpy(n_trials=64, span_s=0.05 if quick else 0.2)
    scipy_rk45 = bench_scipy(span_s=0.5 if quick else 2.0)
    print(f"compiled kernel (64 trials batched): {kernel:9.1f} trial-s/s")
    print(f"numpy RK4 reference (64 batched):    {numpy_ref:9.1f} trial-s/s   kernel / numpy = {kernel / numpy_ref:6.1f}x")
    print(f"scipy solve_ivp RK45 (one trial):    {scipy_rk45:9.1f} trial-s/s   kernel / scipy = {kernel / scipy_rk45:6.1f}x")

    rtf = bench_stream(span_s=2.0 if quick else 10.0)
    print(f"streaming one trial, spans of 10 ms: {rtf:9.1f}x real time   (target >= 100x: {'met' if rtf >= 100 else 'MISSED'})")
    waiting = bench_stream_waiting(span_s=1.0 if quick else 5.0)
    print(f"  the same while a Wait strategy waits: {waiting:9.1f}x real time   stream / waiting = {rtf / waiting:5.1f}x")

    n_trials = 25 if quick else 500
    last = [time.perf_counter()]

    def progress(done, total):
        now = time.perf_counter()
        if now - last[0] > 10:
            print(f"  table: {done}/{total} trials", file=sys.stderr)
            last[0] = now

    wall, table = timed(lambda: success_table(n_trials=n_trials, variants=["paper"], progress=progress,
                                              run=TransitionRun()))
    trials = sum(e.n_trials for e in table.entries)
    sim_s = sum(e.n_trials for e in table.entries) * (4.0 + 1.0)
    print(f"table 20 x {n_trials} (paper's strategies, early check 4 s after the switch): {wall:7.1f} s wall, "
          f"{trials / wall:6.1f} trials/s, about {sim_s / wall:6.0f} trial-s/s")
    if not quick:
        print(f"  target < 180 s: {'met' if wall < 180 else 'MISSED'}")
    else:
        print(f"  20 x 500 extrapolated: {wall * 500 / n_trials:7.1f} s")
    late_wall, late_table = timed(lambda: success_table(n_trials=n_trials, variants=["paper"], progress=progress))
    print(f"the same with the late check at 10 s (the default of `cpg table`): {late_wall:7.1f} s wall, "
          f"late / early = {late_wall / wall:4.2f}x")
    print(f"  mean success with the paper's strategies: {100 * np.nanmean(table.matrix('paper')):.1f}% early, "
          f"{100 * np.nanmean(late_table.matrix('paper', late=True)):.1f}% late")
    return 0


if __name__ == "__main__":
    sys.exit(main())
