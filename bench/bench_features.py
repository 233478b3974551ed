"""Real-time factor of a Go1 run with each feature of issue 13 on, beside the plain run, in one process.

Every configuration is a :class:`robots.guided.GuidedLoop` (the plain one has no feature on), built
and advanced past its start first; then rounds alternate over all configurations, each advancing
``--seconds / --rounds`` simulated seconds, so all see the same load on a shared machine. Reported:
the median real-time factor over rounds (simulated seconds per wall second, and per second of this
process's CPU time, which other processes' load disturbs less) and its ratio to the plain run's.

"camera" is the plain run plus an onboard camera frame (``getCameraImage``, TinyRenderer, the
resolution of ``--camera``) at the follower's rate (CONTROL_PERIOD_S, 20 Hz; the authors' camera
ran at 50 Hz), over a floor with the figure-eight drawn as visual shapes: what following the line
with the camera would add.

    python bench/bench_features.py [--seconds 10] [--rounds 5] [--mapping fitted] [--gait trot] [--camera 64x48]
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

from robots.guided import CONTROL_PERIOD_S, Guidance, GuidedLoop, make_simulation
from robots.sim import p
from robots.track import Figure8Track

CONFIGS = {
    "plain": Guidance(),
    "steer 0.5": Guidance(turn=0.5),
    "heading hold": Guidance(hold_heading=True),
    "backward": Guidance(network="backward"),
    "terrain slope": Guidance(terrain="slope"),
    "terrain steps": Guidance(terrain="steps"),
    "terrain rough": Guidance(terrain="rough"),
    "reflex (slope)": Guidance(terrain="slope", reflex="measured"),
    "track figure8": Guidance(track="figure8"),
    "camera": Guidance(),
}


def draw_track(client: int, track: Figure8Track, every_m: float = 0.1) -> None:
    """The track as dark visual-only boxes on the floor (the camera's line)."""
    shape = p.createVisualShape(p.GEOM_BOX, halfExtents=[0.03, 0.03, 0.001], rgbaColor=[0.05, 0.05, 0.05, 1],
                                physicsClientId=client)
    points = track.points_m[:: max(1, int(round(every_m / (track.s_m[1] - track.s_m[0]))))]
    positions = [[float(x), float(y), 0.001] for x, y in points]
    for start in range(0, len(positions), 64):
        p.createMultiBody(0, -1, shape, batchPositions=positions[start:start + 64], physicsClientId=client)


def camera_frame(sim, width: int, height: int) -> np.ndarray:
    """One RGB frame from a camera on the trunk's front, looking ahead and down."""
    pos, quat = sim.world.base_pose()
    rot = np.array(p.getMatrixFromQuaternion(quat)).reshape(3, 3)
    eye = np.array(pos) + rot @ np.array([0.28, 0.0, 0.05])
    target = eye + rot @ np.array([1.0, 0.0, -0.8])
    view = p.computeViewMatrix(eye.tolist(), target.tolist(), (rot @ np.array([0, 0, 1.0])).tolist())
    proj = p.computeProjectionMatrixFOV(70, width / height, 0.05, 5.0)
    img = p.getCameraImage(width, height, view, proj, renderer=p.ER_TINY_RENDERER, physicsClientId=sim.client_id)
    return np.reshape(img[2], (height, width, 4))


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seconds", type=float, default=10.0, help="simulated seconds of each configuration")
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--mapping", default="fitted")
    ap.add_argument("--gait", default="trot")
    ap.add_argument("--camera", default="64x48", help="camera resolution WxH")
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
            draw_track(sim.client_id, Figure8Track())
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
                    camera_frame(loop.sim, width, height)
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
    print(f"{'configuration':<16} {'x real time':>11} {'/ plain':>8} {'per CPU s':>10} {'/ plain':>8}   notes")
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
        print(f"{name:<16} {wall:11.2f} {wall / plain_wall:8.2f} {cpu:10.2f} {cpu / plain_cpu:8.2f}   {', '.join(notes)}")
    for loop in loops.values():
        loop.sim.close()


if __name__ == "__main__":
    main()
