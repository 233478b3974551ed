"""Wall time of stopping: the live map's worker stopped in the middle of a long map
(app.simulation.intervals.LiveIntervals.stop) and the dashboard's command line after Ctrl-C
(SIGINT to ``python -m app``, until the process has exited and its whole process group, the
map worker and multiprocessing's resource tracker, is gone).

The tests (tests/test_app_intervals.py, tests/test_app_cli.py) assert what stopping does:
the thread ended, the worker process gone, exit code 0, nothing of the group left. How long
it takes is measured here, on this machine, and printed; nothing is asserted.

    python bench/bench_shutdown.py [--repeats 3] [--skip-cli] [--skip-map]
"""

from __future__ import annotations

import argparse
import multiprocessing
import os
import signal
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def bench_map_stop(repeats: int) -> None:
    """LiveIntervals.stop() with its worker a couple of seconds into a map of minutes."""
    import numpy as np

    from cpg.transitions import LiveNetwork, SourceStart, plan_for

    from app.protocol import MapRequest
    from app.simulation import LiveIntervals

    net = LiveNetwork("walk")
    net.advance(3.0, record_every=1000)
    start = SourceStart(np.array(net.stepper.state[0]), net.stepper.params, net.stepper.step_index)
    plan = plan_for(net.gait, "trot", "wait_switch")
    request = MapRequest(start, net.gait, "trot", plan.strategy, plan.window, plan.pulse, net.pulse_curve,
                         net.couplings, float(net.hip.drive))
    stops, gone = [], []
    for _ in range(repeats):
        worker = LiveIntervals(lambda p: None, stages=(2048,)).start()  # one stage of many chunks
        worker.request(request)
        deadline = time.time() + 120
        while time.time() < deadline and not multiprocessing.active_children():
            time.sleep(0.05)
        pids = {p.pid for p in multiprocessing.active_children()}
        time.sleep(2.0)  # inside the first chunks
        t0 = time.perf_counter()
        worker.stop()
        stops.append(time.perf_counter() - t0)
        while pids & {p.pid for p in multiprocessing.active_children()} and time.perf_counter() - t0 < 120:
            time.sleep(0.01)
        gone.append(time.perf_counter() - t0)
    print(f"live map stop() mid-map: {_figures(stops)}; worker process gone after {_figures(gone)}")


def bench_cli_ctrl_c(repeats: int) -> None:
    """SIGINT to `python -m app` once it serves: to its exit, and to its process group gone."""
    from app.server import free_port

    exits, groups = [], []
    for _ in range(repeats):
        port = free_port()
        proc = subprocess.Popen([sys.executable, "-m", "app", "--port", str(port)], cwd=ROOT,
                                env=dict(os.environ, PYTHONPATH=str(ROOT)), stdout=subprocess.PIPE,
                                stderr=subprocess.DEVNULL, text=True, start_new_session=True)
        try:
            for line in proc.stdout:  # until it serves (its first line says so)
                if "serving" in line or "http://" in line:
                    break
            time.sleep(2.0)  # the loop and the map worker running
            t0 = time.perf_counter()
            proc.send_signal(signal.SIGINT)
            proc.stdout.read()
            proc.wait(timeout=300)
            exits.append(time.perf_counter() - t0)
            while time.perf_counter() - t0 < 300:
                try:
                    os.killpg(proc.pid, 0)
                except ProcessLookupError:
                    break
                time.sleep(0.01)
            groups.append(time.perf_counter() - t0)
            if proc.returncode != 0:
                print(f"  (exit code {proc.returncode})")
        finally:
            if proc.poll() is None:
                os.killpg(proc.pid, signal.SIGKILL)
                proc.wait()
    print(f"dashboard Ctrl-C: exit after {_figures(exits)}; process group gone after {_figures(groups)}")


def _figures(values: list[float]) -> str:
    return (f"median {statistics.median(values):.2f} s, min {min(values):.2f} s, max {max(values):.2f} s "
            f"over {len(values)}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--skip-cli", action="store_true", help="only the live map's stop()")
    parser.add_argument("--skip-map", action="store_true", help="only the command line's Ctrl-C")
    args = parser.parse_args()
    if not 1 <= args.repeats <= 20:
        parser.error(f"--repeats {args.repeats}: allowed range is [1, 20]")
    if not args.skip_map:
        bench_map_stop(args.repeats)
    if not args.skip_cli:
        bench_cli_ctrl_c(args.repeats)


if __name__ == "__main__":
    main()
