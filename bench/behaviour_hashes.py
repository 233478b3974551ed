"""Hashes of what the project computes, to show a restructuring changed no number.

Run it before and after a change that must keep behaviour, and compare the two outputs
line by line (``diff``): every line is ``name sha256[:16]``.

    python bench/behaviour_hashes.py > before.txt      # on the old tree
    python bench/behaviour_hashes.py > after.txt       # on the new tree
    diff before.txt after.txt                          # nothing: behaviour unchanged

What is hashed: the five gaits' traces from ``python -m cpg simulate`` (single) and from
the batched kernel; a transition trace and its JSON; the 20-transition table at 25 trials
a pair; a live network through a switch, a Wait & Power Pair pulse and coupling edits; a
fitted-mapping Go1 run; a guided slope run with the reflex and a figure-eight run; and the
dashboard's readout after a scripted sequence of page commands (no browser: the loop fed
through its command queue). Wall-clock fields (real-time factor, lag, elapsed) are left out.
"""

from __future__ import annotations

import hashlib
import json
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
WALL_KEYS = {"rtf", "lag_s", "elapsed_s", "wall_s", "wall_time", "taken_s", "message_s", "cpu_s", "code_version",
             "command"}
"""Keys of wall-clock readings and of where a run was written (not numbers of the model)."""


def digest(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()[:16]


def without_wall(value):
    """``value`` with every wall-clock key dropped (recursively)."""
    if isinstance(value, dict):
        return {k: without_wall(v) for k, v in value.items() if k not in WALL_KEYS}
    if isinstance(value, (list, tuple)):
        return [without_wall(v) for v in value]
    return value


def json_digest(path: Path) -> str:
    return digest(json.dumps(without_wall(json.loads(path.read_text())), sort_keys=True).encode())


def cli(*args: str) -> None:
    subprocess.run([sys.executable, "-m", *args], cwd=ROOT, check=True, capture_output=True)


def main() -> None:
    out = Path(tempfile.mkdtemp(prefix="hashes-"))
    lines: list[str] = []

    def say(name: str, value: str) -> None:
        lines.append(f"{name} {value}")
        print(f"{name} {value}", flush=True)

    # -- command lines (their surface does not change in a restructuring)
    for gait in ("walk", "trot", "pace", "bound", "pronk"):
        cli("cpg", "simulate", "--gait", gait, "--duration", "2", "--out", str(out / f"{gait}.csv"))
        say(f"cli.simulate.{gait}", digest((out / f"{gait}.csv").read_bytes()))
    cli("cpg", "transition", "--from", "bound", "--to", "trot", "--command-time", "10",
        "--out", str(out / "bt.csv"), "--json", str(out / "bt.json"))
    say("cli.transition.bound_trot.csv", digest((out / "bt.csv").read_bytes()))
    say("cli.transition.bound_trot.json", json_digest(out / "bt.json"))
    cli("cpg", "table", "--trials", "25", "--workers", "2", "--json", str(out / "table.json"))
    say("cli.table.25", json_digest(out / "table.json"))
    cli("robots", "run", "--gait", "trot", "--duration", "5", "--mapping", "fitted", "--json", str(out / "r.json"))
    say("cli.robots.trot_fitted", json_digest(out / "r.json"))
    cli("robots", "run", "--from", "bound", "--to", "trot", "--command-time", "3", "--duration", "6",
        "--mapping", "fitted", "--json", str(out / "rt.json"))
    say("cli.robots.bound_trot", json_digest(out / "rt.json"))
    cli("robots", "run", "--gait", "trot", "--mapping", "fitted", "--terrain", "slope", "--steer", "hold",
        "--reflex", "--duration", "8", "--json", str(out / "slope.json"))
    say("cli.robots.slope_reflex", json_digest(out / "slope.json"))
    cli("robots", "run", "--gait", "trot", "--mapping", "fitted", "--track", "figure8", "--duration", "8",
        "--json", str(out / "track.json"))
    say("cli.robots.figure8", json_digest(out / "track.json"))

    # -- the library
    import cpg

    from cpg import LiveNetwork

    net = LiveNetwork("bound")
    xs = [net.advance(3.0, record_every=10)[1]]
    net.command("trot", cpg.plan_for("bound", "trot"))
    xs.append(net.advance(3.0, record_every=10)[1])
    net.command("pronk")
    xs.append(net.advance(1.0, record_every=10)[1])
    net.set_couplings(cpg.Couplings(gamma=-0.5, delta=-0.2))
    xs.append(net.advance(1.0, record_every=10)[1])
    say("live.bound_trot_pulse_switch_couplings", digest(np.concatenate(xs).tobytes()))

    # -- the dashboard's loop, fed through its command queue (no browser, no publisher)
    from dataclasses import asdict

    from app.protocol import commands as cmd
    from app.simulation import SimulationLoop
    from app.protocol import Settings

    loop = SimulationLoop(Settings(), cmd.Commands())
    try:
        q = loop.commands
        loop.advance_for_wall(2.0)
        q.put(cmd.SetMapping("fitted"))
        q.put(cmd.Transition("trot", "switch"))
        loop.apply_commands()
        loop.advance_for_wall(3.0)
        q.put(cmd.SetCouplings({**asdict(cpg.Couplings()), "gamma": -0.55}))
        q.put(cmd.Perturb("constant"))
        loop.apply_commands()
        loop.advance_for_wall(2.0)
        q.put(cmd.Transition("bound", "switch"))
        loop.apply_commands()
        loop.advance_for_wall(2.0)
        readout = loop._update_readout()
        fields = without_wall({k: v for k, v in vars(readout).items() if k != "message"})
        say("app.simulation.loop.readout", digest(repr(sorted(fields.items())).encode()))
        say("app.simulation.loop.network_x", digest(np.asarray(loop.sim.network.x).tobytes()))
    finally:
        loop.stop()


if __name__ == "__main__":
    main()
