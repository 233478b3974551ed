"""``python -m cpg study``: outcome maps and success rates over a grid (:mod:`cpg.sweeps.studies`) x
command times, run through the executor and the store (I/O edge, beside cli.py)."""

from __future__ import annotations

import json
import sys

from .batch_args import BatchArgs, add_grid_arg, end_batch_parser, need_pairs, open_batch
from ..paper.strategies import COMMAND_START_S
from ..sweeps.studies import NETWORK_AXES

STUDY_CHUNK = 100
"""Command times per task (as cpg table)."""
STUDY_ARGS = BatchArgs("cpg study", ("pairs", "grid", "trials", "settle", "after", "late", "dt", "pulse_curve"),
                       fixed=(("chunk", STUDY_CHUNK),),
                       optional=(("kernel", "exact"), ("refine", 1)))


def add_study_parser(sub) -> None:
    from .argtypes import (
        add_checks, add_dt, add_kernel, add_list, add_pulse_curve, add_refine, count, non_negative, pair,
    )

    p = sub.add_parser("study", help="outcome maps over a grid of couplings, pulse, strategy, window x command times")
    add_list(p, "--pairs", pair, metavar="FROM:TO", help="transitions, e.g. bound:trot walk:pace")
    add_grid_arg(p, NETWORK_AXES)
    p.add_argument("--trials", type=count, default=200, help="command times per pair and grid point (default 200)")
    p.add_argument("--settle", type=non_negative, default=COMMAND_START_S,
                   help=f"source gait settling time before the first command, s (default {COMMAND_START_S:g})")
    add_checks(p)
    add_dt(p)
    add_kernel(p)
    add_refine(p)
    add_pulse_curve(p, what="Power Pair edges where the grid sets none")
    end_batch_parser(p, cmd_study, "JSON file: every grid point's rates, outcome map and F(x1) intervals")


def cmd_study(args) -> int:
    from ..sweeps.study_results import interval_text, study_results, study_setups

    STUDY_ARGS.load(args)
    need_pairs(args)
    if not args.late > args.after:
        raise ValueError(f"--late {args.late} s: must be > --after {args.after} s")
    from .argtypes import map_stride

    params = STUDY_ARGS.params(args, refine=map_stride(args))
    setups = study_setups(params)  # every plan and run checked before anything runs
    with open_batch(args, params, "study") as runner:
        if map_stride(args) == 1:  # every trial of every setup in one batch
            rows = [r for part in runner([task for s in setups for task in s.tasks]) for r in part]
        else:
            rows = [r for s in setups for r in s.rows(runner)]
    results = study_results(setups, {r["key"]: r for r in rows})
    print(f"study: {len(setups) // len(args.pairs)} grid point(s) x {len(args.pairs)} pair(s) x {args.trials} command "
          f"times; checks {args.after:g} s (early) and {args.late:g} s (late) after the target takes effect")
    print(f"{'pair':<13} {'grid point':<34} {'early %':>8} {'late %':>7} {'settling':>8}  best F(x1) interval")
    for p in results:
        r = p.rates
        print(f"{p.pair_text:<13} {p.label:<34} {100 * r['early_rate']:8.1f} {100 * r['late_rate']:7.1f} "
              f"{r['verdicts'].get('settling', 0):8d}  {interval_text(p.best)}")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump({"params": params, "command": "python -m cpg " + " ".join(sys.argv[1:]),
                       "points": [p.to_dict() for p in results]}, fh, indent=1, default=lambda v: None)
            fh.write("\n")
        print(f"wrote {args.json}")
    return 0
