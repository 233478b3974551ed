"""Real-time factor of a Go1 run with each feature of issue 13 on, beside the plain run, in one process.

Every configuration is a :class:`robots.experiments.guided.GuidedLoop` (the plain one has no feature on), built
and advanced past its start first; then rounds alternate over all configurations, each advancing
``--seconds / --rounds`` simulated seconds, so all see the same load on a shared machine. Reported:
the median real-time factor over rounds (simulated seconds per wall second, and per second of this
process's CPU time, which other processes' load disturbs less) and its ratio to the plain run's.

"track figure8 (camera)" follows the figure-eight with the onboard camera
(robots.features.camera.CameraFollower: a frame at robots.features.camera.CAMERA_SIZE_PX every CONTROL_PERIOD_S, 20 Hz,
and its line reading). "camera" is the plain run plus a frame alone (``getCameraImage``,
TinyRenderer, the resolution of ``--camera``) at the same rate over the drawn line
(robots.features.camera.draw_track), without steering: the rendering's own cost at that resolution.

    python bench/bench_features.py [--seconds 10] [--rounds 5] [--mapping fitted] [--gait trot] [--camera 64x48]
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

from robots.features import CAMERA_SIZE_PX, camera_frame, draw_track
from robots.experiments import CONTROL_PERIOD_S, Guidance, GuidedLoop, make_simulation
from robots.features import Figure8Track

CONFIGS = {
    "plain": Guidance(),
    "steer 0.5": Guidance(turn=0.5),
    "heading hold": Guidance(hold_heading=True),
    "backward": Guidance(network="backward"),
    "terrain slope": Guidance(terrain="slope"),
    "terrain steps": Guidance(terrain="steps"),
    "terrain rough": Guidance(terrain="rough"),
    "reflex (slope)": Guidance(terrain="slope", reflex="measured"),
    "track figure8 (pose)": Guidance(track="figure8"),
    "track figure8 (camera)": Guidance(track="figure8", follow="camera"),
    "camera": Guidance(),
}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seconds", type=float, default=10.0, help="simulated seconds of each configuration")
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--mapping", default="fitted")
    ap.add_argument("--gait", default="trot")
    ap.add_argument("--camera", default="x".join(map(str, CAMERA_SIZE_PX)), help="camera resolution WxH")
    args = ap.parse_args()
    try:
        width, height = (int(v) for v in args.camera.lower().split("x"))
    except ValueError:
        raise SystemExit(f"error: --camera {args.camera!r}: give WxH, e.g. 64x48") from None
    if args.seconds <= 0 or args.rounds < 1 or width < 1 or height < 1:
        raise SystemExit("error: --seconds must be > 0, --rounds >= 1, the camera at least 1x1")

    loops = {}
    for name, guidance in CONFIGS.items():
        sim = make_simulation(args.gait, args.mapping, guidance)
        if name == "camera":
            draw_track(sim.world, Figure8Track())
        loops[name] = GuidedLoop(sim, guidance)
        loops[name].advance(2.0, stop_on_fall=False)  # past the soft start; kernel and library built
    span_s = args.seconds / args.rounds
    tick_s = CONTROL_PERIOD_S
    factors = {name: [] for name in loops}  # per round: (wall, cpu) real-time factors
    frame_ms = []
    for _ in range(args.rounds):
        for name, loop in loops.items():
            t0, c0 = time.perf_counter(), time.process_time()
            if name == "camera":
                for _ in range(int(round(span_s / tick_s))):
                    f0 = time.perf_counter()
                    camera_frame(loop.sim, (width, height))
                    frame_ms.append((time.perf_counter() - f0) * 1e3)
                    loop.advance(tick_s, stop_on_fall=False)
            else:
                loop.advance(span_s, stop_on_fall=False)
            factors[name].append((span_s / (time.perf_counter() - t0), span_s / (time.process_time() - c0)))

    def medians(name: str) -> tuple[float, float]:
        return tuple(statistics.median(v[i] for v in factors[name]) for i in (0, 1))

    plain_wall, plain_cpu = medians("plain")
    print(f"{args.gait}, {args.mapping} mapping, 1 kHz physics, {args.rounds} rounds x {span_s:g} s "
          f"(medians; camera {width}x{height} at {1 / tick_s:g} Hz)")
    print(f"{'configuration':<24} {'x real time':>11} {'/ plain':>8} {'per CPU s':>10} {'/ plain':>8}   notes")
    for name in factors:
        loop = loops[name]
        notes = []
        if loop.sim.fallen():
            notes.append("fell")
        if loop.completed_s is not None:
            notes.append(f"track completed at {loop.completed_s:.1f} s")
        if name == "camera":
            notes.append(f"one frame {statistics.median(frame_ms):.2f} ms")
        wall, cpu = medians(name)
        print(f"{name:<24} {wall:11.2f} {wall / plain_wall:8.2f} {cpu:10.2f} {cpu / plain_cpu:8.2f}   {', '.join(notes)}")
    for loop in loops.values():
        loop.sim.close()


if __name__ == "__main__":
    main()
