"""Command line: ``python -m robots run | table | study | speeds``."""

from __future__ import annotations

import argparse
import json
import sys

from cpg.edge import argtypes
from cpg.edge import OneLineParser, add_list, count, number, pair
from cpg.edge import add_execution_args, add_grid_arg
from cpg.paper import DEFAULT_PULSE_CURVE

from .tables import STUDY_AXES, cmd_speeds, cmd_study, cmd_table
from ..engine import DEFAULT_ENGINE, ENGINES
from ..model.constants import GAITS_AND_STAND, MAPPING_NAMES
from .trials import CHUNK_TRIALS


def _bad(message: str) -> "SystemExit":
    print(f"error: {message}", file=sys.stderr)
    return SystemExit(2)


def add_pulse_curve(p) -> None:
    argtypes.add_pulse_curve(p, DEFAULT_PULSE_CURVE, "edges of the Power Pair pulse")


def add_engine(p) -> None:
    p.add_argument("--engine", default=DEFAULT_ENGINE,
                   help=f"physics engine, one of {', '.join(ENGINES)} (default {DEFAULT_ENGINE}: pybullet where installed)")


def add_checks(p) -> None:
    argtypes.add_checks(p, number, "early check: the network's gait this long after the switch", "late check")


def add_guidance(p) -> None:
    """The flags of a guided run (robots.experiments.guided, issue 13); values are checked by robots.experiments.guided.Guidance."""
    p.add_argument("--terrain", default="flat", help="flat, slope, steps or rough (robots.model.terrain; default flat)")
    p.add_argument("--steer", default=None,
                   help="a constant turn input in [-1, 1] (positive: left), or 'hold' for heading feedback")
    p.add_argument("--backward", action="store_true",
                   help="the backward network setting: gamma and delta exchanged (-0.1, -0.6)")
    p.add_argument("--reflex", nargs="?", const="measured", default=None,
                   help="the slope reflex switching trot and walk: 'measured' (our thresholds, the default) "
                        "or 'authors' (uphill 5, downhill -0.5 N m)")
    p.add_argument("--track", default=None, help="follow a track: figure8 (stops when completed)")
    p.add_argument("--follow", default=None,
                   help="with --track: what steers along it, pose (the base pose, default) or camera "
                        "(the onboard camera reading the drawn line)")


def guidance_of(args):
    """The robots.experiments.guided.Guidance of the parsed flags (ValueError with one line on a bad value)."""
    from .guided import Guidance

    turn, hold = None, False
    if args.steer is not None:
        if args.steer == "hold":
            hold = True
        else:
            try:
                turn = float(args.steer)
            except ValueError:
                raise ValueError(f"steer {args.steer!r}: give a number in [-1, 1] or 'hold'") from None
    if args.follow is not None and args.track is None:
        raise ValueError(f"follow {args.follow!r}: needs a track (--track figure8)")
    return Guidance(turn=turn, hold_heading=hold, network="backward" if args.backward else "forward",
                    terrain=args.terrain, reflex=args.reflex, track=args.track, follow=args.follow or "pose")


def build_parser() -> argparse.ArgumentParser:
    parser = OneLineParser(prog="python -m robots", description="The Go1 in PyBullet driven by the eight neurons.")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=OneLineParser)

    r = sub.add_parser("run", help="one run: a gait, or a transition with --from/--to/--command-time")
    r.add_argument("--gait", default="trot", help=f"one of {', '.join(GAITS_AND_STAND)} (default trot)")
    r.add_argument("--mapping", default="linear", help=f"one of {', '.join(MAPPING_NAMES)} (default linear)")
    r.add_argument("--duration", type=number, default=None,
                   help="simulated seconds (default 20 for a gait; a transition runs to its late check)")
    r.add_argument("--from", dest="source", help="transition: gait before")
    r.add_argument("--to", dest="target", help="transition: gait after")
    r.add_argument("--command-time", type=number, default=None, help="transition: command time in s")
    r.add_argument("--settle", type=number, default=3.0, help="speed statistics after this time (s)")
    r.add_argument("--json", help="write the figures and the sampled arrays to this file")
    r.add_argument("--physics-hz", type=number, default=1000.0)
    add_engine(r)
    add_checks(r)
    add_pulse_curve(r)
    add_guidance(r)

    t = sub.add_parser("table", help="Table 6: success rate of the 20 transitions")
    t.add_argument("--trials", type=count, default=100, help="command times per transition, spread over 10-11 s")
    t.add_argument("--mapping", default="linear", help=f"one of {', '.join(MAPPING_NAMES)}")
    add_engine(t)
    add_checks(t)
    add_pulse_curve(t)
    add_list(t, "--pairs", pair, default=None, metavar="FROM:TO", help="e.g. bound:trot walk:pace (default all 20)")
    t.add_argument("--json", help="write every trial to this file")
    t.add_argument("--chunk", type=count, default=CHUNK_TRIALS, help=f"trials per task (default {CHUNK_TRIALS})")
    t.add_argument("--partial", action="store_true",
                   help="with --from-store: the table of the trials the store has so far (a run not finished)")
    add_execution_args(t)

    st = sub.add_parser("study", help="Table 6's trials over a grid (mapping, pulse edges, strategy, window, pulse)")
    add_list(st, "--pairs", pair, default=None, metavar="FROM:TO", help="e.g. bound:trot walk:pace")
    add_grid_arg(st, STUDY_AXES)
    st.add_argument("--trials", type=count, default=20, help="command times per pair and grid point over 10-11 s")
    st.add_argument("--mapping", default="fitted", help=f"one of {', '.join(MAPPING_NAMES)} where the grid sets none")
    add_engine(st)
    add_checks(st)
    add_pulse_curve(st)
    st.add_argument("--chunk", type=count, default=CHUNK_TRIALS, help=f"trials per task (default {CHUNK_TRIALS})")
    st.add_argument("--json", help="write every grid point's rates and every trial to this file")
    add_execution_args(st)

    s = sub.add_parser("speeds", help="Table 5: speed of the five gaits for each mapping")
    s.add_argument("--duration", type=number, default=20.0)
    s.add_argument("--settle", type=number, default=3.0)
    add_engine(s)
    add_list(s, "--mappings", str, default=list(MAPPING_NAMES), help=f"e.g. linear fitted (default: {' '.join(MAPPING_NAMES)})")
    s.add_argument("--json", help="write the figures to this file")
    add_execution_args(s)
    return parser


def _print_summary(result, engine: str = "") -> None:
    engine = f"  engine={engine}" if engine else ""
    s = result.summary
    head = result.gait if result.source is None else f"{result.source} -> {result.target} at {result.command_time_s} s"
    print(f"{head}  mapping={result.mapping}  duration={result.duration_s} s{engine}")
    print(f"  forward speed   {s['mean_speed_m_per_s']:.3f} m/s  (std {s['std_speed_m_per_s']:.3f}, after {s['settle_s']} s)")
    print(f"  COM height      {s['mean_com_height_m']:.3f} m  (std {s['std_com_height_m']:.4f})")
    print(f"  max |roll|      {s['max_abs_roll_rad']:.3f} rad   max |pitch| {s['max_abs_pitch_rad']:.3f} rad")
    print(f"  heading drift   {s['heading_drift_rad']:.3f} rad   distance {s['distance_m']:.2f} m")
    fall = f"yes at {s['fall_time_s']:.2f} s" if s["fallen"] else "no"
    print(f"  fall            {fall}")
    print(f"  network gait    {result.final_gait}")
    if result.verdict is not None:
        switch = "never" if result.switch_time_s is None else f"{result.switch_time_s:.4f} s"
        edges = f" ({result.pulse_curve} pulse edges)" if result.pulse_curve else ""
        print(f"  switch          {switch}{edges}")
        print(f"  early / late    {result.early_gait or '-'} / {result.late_gait or '-'}")
        print(f"  transition      {result.verdict}")
    if result.error:
        print(f"  stopped         {result.error}")


def cmd_run(args) -> int:
    from .runs import RunSpec, run

    if args.duration is None and args.source is None:
        args.duration = 20.0
    try:
        if args.source is None and args.command_time is not None:
            raise ValueError("--command-time needs --from and --to")
        spec = RunSpec(args.gait, args.mapping, args.duration, args.source, args.target, args.command_time,
                       settle_s=args.settle, stop_on_fall=False, physics_hz=args.physics_hz,
                       pulse_curve=args.pulse_curve, after_s=args.after, late_after_s=args.late,
                       engine=args.engine)
        guidance = guidance_of(args)
        if guidance.any and args.source is not None:
            raise ValueError("--terrain/--steer/--backward/--reflex/--track: give --gait, not --from/--to")
    except ValueError as exc:
        raise _bad(str(exc))
    if guidance.any:
        return _run_guided(args, guidance)
    result, samples = run(spec, keep_samples=bool(args.json))
    _print_summary(result, spec.engine)
    if args.json:
        with open(args.json, "w") as fh:
            json.dump({"result": result.as_dict(), "samples": samples}, fh)
        print(f"wrote {args.json}")
    return 1 if result.error else 0


def _run_guided(args, guidance) -> int:
    from .guided import figures_lines, run_guided

    try:
        result, figures, samples = run_guided(
            args.gait, args.mapping, args.duration, guidance, settle_s=args.settle, stop_on_fall=False,
            physics_hz=args.physics_hz, keep_samples=bool(args.json), engine=args.engine)
    except ValueError as exc:
        raise _bad(str(exc))
    _print_summary(result, args.engine)
    print("\n".join(figures_lines(figures)))
    if args.json:
        with open(args.json, "w") as fh:
            json.dump({"result": result.as_dict(), "guided": figures.as_dict(), "samples": samples}, fh)
        print(f"wrote {args.json}")
    return 1 if result.error else 0


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    if args.command == "run":
        return cmd_run(args)
    if args.command == "table":
        return cmd_table(args, _bad)
    if args.command == "study":
        return cmd_study(args, _bad)
    if args.command == "speeds":
        return cmd_speeds(args, _bad)
    return 2
