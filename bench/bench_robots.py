"""Speed of one Go1 at 1 kHz physics with the network at dt 1e-4, headless, one core.

Prints the real-time factor of the full loop (network + mapping + PD + physics) and,
as the baseline from the same run, of PyBullet's stepSimulation alone on the same
robot. Target (issue 3): the full loop at least 8 times faster than real time.

    python bench/bench_robots.py [--seconds 10] [--mapping linear]
"""

from __future__ import annotations

import argparse
import time

from robots.sim import Go1Simulation


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seconds", type=float, default=10.0)
    ap.add_argument("--mapping", default="linear")
    ap.add_argument("--gait", default="trot")
    args = ap.parse_args()

    sim = Go1Simulation(args.gait, args.mapping)
    sim.advance(0.5)  # compile and warm up
    n = int(args.seconds * sim.physics_hz)
    import pybullet as p

    t0 = time.perf_counter()
    for _ in range(n):
        p.stepSimulation(physicsClientId=sim.client_id)
    bare = args.seconds / (time.perf_counter() - t0)
    sim.reset()
    sim.advance(0.5)
    t0 = time.perf_counter()
    sim.advance(args.seconds)
    full = args.seconds / (time.perf_counter() - t0)
    sim.close()
    print(f"PyBullet stepSimulation alone: {bare:6.1f} x real time")
    print(f"full loop ({args.gait}, {args.mapping}): {full:6.1f} x real time  ({full / bare:.2f} of bare PyBullet)")
    print("target: >= 8 x real time" + ("  -- met" if full >= 8 else "  -- NOT met"))


if __name__ == "__main__":
    main()
