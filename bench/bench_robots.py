"""Speed of one Go1 at 1 kHz physics with the network at dt 1e-4, headless, one core.

Baselines from the same run: PyBullet's ``stepSimulation`` alone on the same robot in the
same state (a saveState of the trotting robot, stepped with no controller, then restored),
and a replay of the full loop's torques from the same state (one setJointMotorControlArray
and one stepSimulation per step: the same motion, PyBullet only).
Rounds alternate baseline and full loop (network + mapping + PD + physics + metrics) so
both see the same load on a shared machine; the medians over rounds are reported.
Target (issue 3): the full loop at least 8 times faster than real time.

    python bench/bench_robots.py [--seconds 10] [--rounds 5] [--mapping fitted] [--gait trot]
"""

from __future__ import annotations

import argparse
import statistics
import time

from robots.sim import Go1Simulation
from robots.engine.pybullet import p  # the baselines are PyBullet's own calls


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seconds", type=float, default=10.0, help="simulated seconds of each kind, over all rounds")
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--mapping", default="fitted")
    ap.add_argument("--gait", default="trot")
    args = ap.parse_args()
    if args.seconds <= 0 or args.rounds < 1:
        raise SystemExit("error: --seconds must be > 0 and --rounds >= 1")

    sim = Go1Simulation(args.gait, args.mapping)
    c = sim.world.client_id  # the baselines need the PyBullet world (SimConfig.engine "pybullet")
    sim.advance(2.0)  # past the start ramp; library built, kernel compiled
    span_s = args.seconds / args.rounds
    steps = int(round(span_s * sim.physics_hz))
    bare_us, full_us, replay_us = [], [], []
    robot, driven = sim.world.robot, sim.world.driven
    for _ in range(args.rounds):
        saved = p.saveState(physicsClientId=c)
        t0 = time.perf_counter()
        for _ in range(steps):
            p.stepSimulation(physicsClientId=c)
        bare_us.append((time.perf_counter() - t0) / steps * 1e6)
        p.restoreState(stateId=saved, physicsClientId=c)
        sim.torque_log = []
        t0 = time.perf_counter()
        sim.advance(steps * sim.physics_dt_s)
        full_us.append((time.perf_counter() - t0) / steps * 1e6)
        log, sim.torque_log = sim.torque_log, None
        # Replay: the same motion from the same state, PyBullet calls only.
        after = p.saveState(physicsClientId=c)
        p.restoreState(stateId=saved, physicsClientId=c)
        t0 = time.perf_counter()
        for tau in log:
            p.setJointMotorControlArray(robot, driven, p.TORQUE_CONTROL, forces=tau, physicsClientId=c)
            p.stepSimulation(physicsClientId=c)
        replay_us.append((time.perf_counter() - t0) / steps * 1e6)
        p.restoreState(stateId=after, physicsClientId=c)
        p.removeState(saved, physicsClientId=c)
        p.removeState(after, physicsClientId=c)
    fallen = sim.fallen()
    sim.close()

    bare, full, replay = statistics.median(bare_us), statistics.median(full_us), statistics.median(replay_us)
    step_us = 1e6 / 1000.0
    print(f"{args.gait}, {args.mapping} mapping, 1 kHz physics, network dt 1e-4 s, "
          f"{args.rounds} rounds x {span_s:g} s (medians)")
    print(f"bare PyBullet stepSimulation: {bare:7.1f} us/step  {1e6 / bare:8.0f} steps/s  "
          f"{step_us / bare:6.1f} x real time")
    print(f"replayed torques, same motion:{replay:7.1f} us/step  {1e6 / replay:8.0f} steps/s  "
          f"{step_us / replay:6.1f} x real time")
    print(f"full loop:                    {full:7.1f} us/step  {1e6 / full:8.0f} steps/s  "
          f"{step_us / full:6.1f} x real time")
    print(f"full / bare rate: {bare / full:.2f}   full / replay rate: {replay / full:.2f}   "
          f"network + mapping + PD + metrics per step: {full - replay:.1f} us")
    print(f"per round, bare us/step: {', '.join(f'{v:.0f}' for v in bare_us)}; "
          f"full: {', '.join(f'{v:.0f}' for v in full_us)}")
    print(("fell during the run; " if fallen else "")
          + "target: full loop >= 8 x real time" + ("  -- met" if step_us / full >= 8 else "  -- NOT met"))


if __name__ == "__main__":
    main()
