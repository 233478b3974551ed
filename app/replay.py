"""Main thread: ``python -m app replay``: a run of the Go1 written as one self-contained HTML file.

The Go1 runs headless (``robots.sim.Go1Simulation``, the fitted mapping, as the dashboard),
one gait or a transition commanded at ``--command-time``; its base pose, joint angles and the
network cube's neuron colours are recorded at the scene's rate (the publisher's 40 Hz). The
recorded frames are then played into a viser scene (a server on 127.0.0.1, a free port, no
client) through viser's scene serializer, and ``StateSerializer.as_html()`` writes the file:
viser's own client with the recording inside, which plays offline in any browser (issue 25,
item 2). We write no player.
"""

from __future__ import annotations

import argparse
import contextlib
import math
import sys
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from cpg.edge import OneLineParser, number
from cpg.paper import GAIT_NAMES

from .view.publisher import POSE_EVERY_S

REPLAY_HZ = 1.0 / POSE_EVERY_S
"""Frames a second of a replay: the scene's rate on the dashboard (40 Hz)."""
MAX_SECONDS = 600.0
"""Longest replay (s): the file grows by about its size for 20 s every 20 s."""
MAPPING = "fitted"
"""The joint mapping of a replay: the dashboard's default, the paper's mapping-function library."""
CAMERA_OFFSET_M = np.array([-1.2, -1.6, 0.8])
"""Where the camera sits relative to the robot's base (behind and to the right, above)."""
CAMERA_EVERY_S = 0.5
"""The camera follows the robot in steps this far apart (a moving camera at every frame
costs two messages a frame and leaves the viewer no time to orbit)."""


@dataclass
class Recording:
    """The frames of a headless run at REPLAY_HZ (index 0: t = 0)."""

    t_s: list[float] = field(default_factory=list)
    base_position_m: list[np.ndarray] = field(default_factory=list)
    base_quat_xyzw: list[np.ndarray] = field(default_factory=list)
    joint_angles_rad: list[dict[str, float]] = field(default_factory=list)
    neuron_x: list[np.ndarray] = field(default_factory=list)
    note: str | None = None
    """Why the run ended early (a fall is recorded, a blow-up ends it), if it did."""

    def add(self, state) -> None:
        self.t_s.append(float(state.t_s))
        self.base_position_m.append(np.asarray(state.base_position_m, float).copy())
        self.base_quat_xyzw.append(np.asarray(state.base_quat_xyzw, float).copy())
        self.joint_angles_rad.append(dict(state.joint_angles_rad))
        self.neuron_x.append(np.asarray(state.neuron_x, float).copy())

    def __len__(self) -> int:
        return len(self.t_s)


def check_replay(seconds: float, gait: str | None, source: str | None, target: str | None,
                 command_time_s: float | None) -> None:
    """One-line ValueError naming the bad value and what is allowed."""
    if not (isinstance(seconds, (int, float)) and math.isfinite(seconds) and 0 < seconds <= MAX_SECONDS):
        raise ValueError(f"--seconds {seconds!r}: allowed range is (0, {MAX_SECONDS:g}]")
    if (source is None) != (target is None):
        raise ValueError("--from and --to: give both (a transition) or neither (--gait)")
    if source is None:
        if command_time_s is not None:
            raise ValueError("--command-time: only with --from and --to")
        if gait is not None and gait not in GAIT_NAMES:
            raise ValueError(f"--gait {gait!r}: allowed are {', '.join(GAIT_NAMES)}")
        return
    if gait is not None:
        raise ValueError("--gait: give either --gait or --from and --to, not both")
    for flag, name in (("--from", source), ("--to", target)):
        if name not in GAIT_NAMES:
            raise ValueError(f"{flag} {name!r}: allowed are {', '.join(GAIT_NAMES)}")
    if source == target:
        raise ValueError(f"--from {source} --to {target}: allowed are two different gaits")
    if command_time_s is None or not (math.isfinite(command_time_s) and 0 <= command_time_s < seconds):
        raise ValueError(f"--command-time {command_time_s!r} s: allowed range is [0, {seconds:g}) "
                         "(before the end of the replay)")


def record_run(seconds: float, gait: str = "walk", target: str | None = None,
               command_time_s: float | None = None, rate_hz: float = REPLAY_HZ) -> Recording:
    """Run the Go1 headless for ``seconds`` in ``gait`` (commanding ``target`` at
    ``command_time_s`` if given) and record a frame every 1/rate_hz s of simulated time."""
    from robots.sim import Go1Simulation

    recording = Recording()
    sim = Go1Simulation(gait=gait, mapping=MAPPING)
    try:
        hz = sim.physics_hz
        frame_steps = max(1, int(round(hz / rate_hz)))
        end = int(round(seconds * hz))
        cmd = None if target is None else int(math.ceil(command_time_s * hz - 1e-6))
        recording.add(sim.state())
        while sim.step_count < end:
            k = sim.step_count
            if cmd is not None and k >= cmd:
                sim.network.command(target)
                cmd = None
            stop = min((k // frame_steps + 1) * frame_steps, end)
            if cmd is not None:
                stop = min(stop, cmd)
            try:
                sim.advance((stop - k) / hz)
            except FloatingPointError as exc:  # robots.sim.SimulationBlowUpError: nothing more to show
                recording.note = f"the simulation ended at {sim.t_s:.2f} s: {exc}"
                break
            if sim.step_count % frame_steps == 0 or sim.step_count == end:
                recording.add(sim.state())
        if recording.note is None and sim.fallen():
            recording.note = "the robot fell (recorded as it happened)"
    finally:
        sim.close()
    return recording


def replay_html(recording: Recording, urdf, rate_hz: float = REPLAY_HZ) -> str:
    """The recording played into a viser scene and serialized as one standalone HTML document."""
    import viser

    from .server import free_port
    from .view.scene import NetworkView, RobotView, add_ground, configure_lighting

    with contextlib.redirect_stdout(sys.stderr):  # viser's banner: stdout keeps the one line of the result
        server = viser.ViserServer(host="127.0.0.1", port=free_port(), label="cpg8 replay", verbose=False)
    try:
        server.scene.set_up_direction("+z")
        # no environment map: its image would come from the network; the hemisphere fill instead
        configure_lighting(server, shadows=False, environment_light=False)
        add_ground(server)
        robot = RobotView(server, urdf)
        network = NetworkView(server)
        first = recording.base_position_m[0]
        server.initial_camera.look_at = tuple(first)
        server.initial_camera.position = tuple(first + CAMERA_OFFSET_M)
        robot.set_base(first, recording.base_quat_xyzw[0])
        robot.set_joints(recording.joint_angles_rad[0])
        network.follow(first)
        network.set_potentials(recording.neuron_x[0])
        serializer = server.get_scene_serializer()
        camera_every = max(1, int(round(CAMERA_EVERY_S * rate_hz)))
        for k in range(1, len(recording)):
            serializer.insert_sleep(recording.t_s[k] - recording.t_s[k - 1])
            base = recording.base_position_m[k]
            with server.atomic():
                robot.set_base(base, recording.base_quat_xyzw[k])
                robot.set_joints(recording.joint_angles_rad[k])
                network.follow(base)
                network.set_potentials(recording.neuron_x[k])
                if k % camera_every == 0:
                    server.initial_camera.look_at = tuple(base)
                    server.initial_camera.position = tuple(base + CAMERA_OFFSET_M)
        serializer.insert_sleep(1.0 / rate_hz)
        return serializer.as_html()
    finally:
        with contextlib.redirect_stdout(sys.stderr):
            server.stop()


def parse_args(argv=None) -> argparse.Namespace:
    parser = OneLineParser(
        prog="python -m app replay",
        description="Run the Go1 headless and write the run as one self-contained HTML file that plays "
                    "offline in any browser (viser's scene serializer).",
    )
    parser.add_argument("--gait", default=None, help=f"one gait for the whole run: {', '.join(GAIT_NAMES)} "
                                                     "(default walk)")
    parser.add_argument("--from", dest="source", default=None, help="a transition's source gait (with --to)")
    parser.add_argument("--to", dest="target", default=None, help="a transition's target gait (with --from)")
    parser.add_argument("--command-time", dest="command_time_s", type=number, default=None,
                        help="when the target is commanded (s), in [0, --seconds)")
    parser.add_argument("--seconds", type=number, default=20.0,
                        help=f"length of the run (s), in (0, {MAX_SECONDS:g}] (default 20)")
    parser.add_argument("--out", type=Path, required=True, help="the HTML file to write")
    return parser.parse_args(argv)


def main(argv=None) -> int:
    args = parse_args(argv)
    try:
        check_replay(args.seconds, args.gait, args.source, args.target, args.command_time_s)
    except ValueError as exc:
        print(f"python -m app replay: error: {exc}", file=sys.stderr)
        return 2
    out: Path = args.out
    if out.is_dir() or not out.parent.is_dir():
        print(f"python -m app replay: error: --out {str(out)!r}: must be a file in an existing directory",
              file=sys.stderr)
        return 2
    from .view.meshes import cached_urdf, load_urdf

    gait = args.source or args.gait or "walk"
    what = f"{args.source} -> {args.target} at {args.command_time_s:g} s" if args.source else gait
    print(f"replay: running {what} for {args.seconds:g} s (headless)", file=sys.stderr, flush=True)
    recording = record_run(args.seconds, gait, args.target, args.command_time_s)
    if recording.note:
        print(f"replay: {recording.note}", file=sys.stderr)
    urdf = load_urdf(cached_urdf())
    html = replay_html(recording, urdf)
    try:
        out.write_text(html, encoding="utf-8")
    except OSError as exc:
        print(f"python -m app replay: error: --out {str(out)!r}: cannot write ({exc.strerror})", file=sys.stderr)
        return 2
    size = out.stat().st_size
    print(f"replay: wrote {out} ({size / 1e6:.2f} MB, {len(recording)} frames at {REPLAY_HZ:g} Hz, "
          f"{recording.t_s[-1]:.2f} s)", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
