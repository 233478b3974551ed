"""``python -m cpg study``: outcome maps and success rates over a grid (:mod:`cpg.studies`) x
command times, run through the executor and the store (I/O edge, beside cli.py)."""

from __future__ import annotations

import json
import sys

from .batch_args import BatchArgs, add_grid_arg, end_batch_parser, grid_of, need_pairs, open_batch
from .constants import DEFAULT_DT_S
from .strategies import COMMAND_START_S, DEFAULT_PULSE_CURVE, EARLY_CHECK_S, LATE_CHECK_S, PULSE_CURVES
from .studies import NETWORK_AXES

STUDY_CHUNK = 100
"""Command times per task (as cpg table)."""
STUDY_ARGS = BatchArgs("cpg study", ("pairs", "grid", "trials", "settle", "after", "late", "dt", "pulse_curve"),
                       fixed=(("chunk", STUDY_CHUNK),))


def add_study_parser(sub) -> None:
    from .argtypes import count, dt, non_negative, pair, positive

    p = sub.add_parser("study", help="outcome maps over a grid of couplings, pulse, strategy, window x command times")
    p.add_argument("--pairs", type=pair, nargs="+", metavar="FROM:TO", help="transitions (e.g. bound:trot)")
    add_grid_arg(p, NETWORK_AXES)
    p.add_argument("--trials", type=count, default=200, help="command times per pair and grid point (default 200)")
    p.add_argument("--settle", type=non_negative, default=COMMAND_START_S,
                   help=f"source gait settling time before the first command, s (default {COMMAND_START_S:g})")
    p.add_argument("--after", type=positive, default=EARLY_CHECK_S, help=f"early check, s (default {EARLY_CHECK_S:g})")
    p.add_argument("--late", type=positive, default=LATE_CHECK_S, help=f"late check, s (default {LATE_CHECK_S:g})")
    p.add_argument("--dt", type=dt, default=DEFAULT_DT_S, help=f"RK4 step, s (default {DEFAULT_DT_S:g})")
    p.add_argument("--pulse-curve", choices=tuple(PULSE_CURVES), default=None,
                   help=f"Power Pair edges where the grid sets none (default {DEFAULT_PULSE_CURVE})")
    end_batch_parser(p, cmd_study, "JSON file: every grid point's rates, outcome map and F(x1) intervals")


def cmd_study(args) -> int:
    from .outcome_maps import map_from_rows, map_tasks
    from .outcomes import verdict_counts
    from .plans import command_grid, command_span_s
    from .studies import point_couplings, point_gaits, point_label, point_plan, rate_summary
    from .transitions import TransitionRun
    from .windows import best_window

    STUDY_ARGS.load(args)
    need_pairs(args)
    if not args.late > args.after:
        raise ValueError(f"--late {args.late} s: must be > --after {args.after} s")
    points = grid_of(args)
    setups, tasks = [], []  # every plan and run checked before anything runs
    for pair in args.pairs:
        times = command_grid(args.trials, args.settle, command_span_s(pair[0]))
        for point in points:
            plan = point_plan(*pair, point, args.pulse_curve)
            run = TransitionRun(dt_s=args.dt, after_s=args.after, late_after_s=args.late,
                                couplings=point_couplings(point), **point_gaits(*pair, point))
            part = map_tasks(plan, times, run, args.settle, STUDY_CHUNK, label=point_label(point))
            setups.append((pair, point, plan, run, len(tasks), len(tasks) + len(part)))
            tasks += part
    with open_batch(args, STUDY_ARGS.params(args), "study") as runner:
        rows = runner(tasks)
    print(f"study: {len(points)} grid point(s) x {len(args.pairs)} pair(s) x {args.trials} command times; "
          f"checks {args.after:g} s (early) and {args.late:g} s (late) after the target takes effect")
    print(f"{'pair':<13} {'grid point':<34} {'early %':>8} {'late %':>7} {'settling':>8}  best F(x1) interval")
    out = []
    for pair, point, plan, run, a, b in setups:
        m = map_from_rows(plan, [r for part in rows[a:b] for r in part], args.settle, run)
        ivs = m.intervals()
        best = best_window(ivs)
        summary = rate_summary(m.success, m.late_success, verdict_counts(m.verdicts))
        iv = "-" if best is None else f"[{best.low:.3f}, {best.high:.3f}]{' wraps' if best.wraps else ''} " \
                                      f"{100 * best.success_fraction:.0f}%"
        print(f"{pair[0] + '->' + pair[1]:<13} {point_label(point):<34} {100 * summary['early_rate']:8.1f} "
              f"{100 * summary['late_rate']:7.1f} {summary['verdicts'].get('settling', 0):8d}  {iv}")
        out.append({"pair": list(pair), "point": {k: list(v) if isinstance(v, tuple) else v for k, v in point.items()},
                    "label": point_label(point), **summary, "strategy": plan.strategy,
                    "window": list(plan.window) if plan.window else None,
                    "best_interval": None if best is None else best.to_dict(),
                    "intervals": [iv.to_dict() for iv in ivs], "map": m.to_dict(trials=True)})
    if args.json:
        with open(args.json, "w") as fh:
            json.dump({"params": STUDY_ARGS.params(args), "command": "python -m cpg " + " ".join(sys.argv[1:]),
                       "points": out}, fh, indent=1, default=lambda v: None)
            fh.write("\n")
        print(f"wrote {args.json}")
    return 0
