"""Command line of the CPG library: ``python -m cpg <command>`` (console script ``cpg``).

Commands: simulate, transition, classify, symmetry here; table, windows, gamma-sweep in
:mod:`cpg.edge.batch_cli`, study in :mod:`cpg.edge.study_cli`, perturb in :mod:`cpg.edge.perturb_cli`.
Bad input ends with one line naming the value and what is allowed, exit code 2.
"""

from __future__ import annotations

import argparse
import math
import sys
from typing import Sequence

from .argtypes import (
    InputError, OneLineParser, add_checks, add_dt, add_list, add_pulse_curve, non_negative, positive, whole,
)
from .batch_cli import add_gamma_parser, add_table_parser, add_windows_parser
from ..paper.constants import GAIT_NAMES
from ..sweeps.tasks import finite_or_none
from .files import read_csv, write_csv, write_json
from .perturb_cli import add_perturb_parser
from .reports import describe_gait
from .study_cli import add_study_parser
from ..paper.strategies import STRATEGY_NAMES


# ---------------------------------------------------------------------------
# Commands


def cmd_simulate(args) -> int:
    from ..analysis.classify import classify
    from ..model.integrate import simulate
    from ..model.network import gait_params

    run = simulate(gait_params(args.gait), args.duration, args.dt, record_every=1)
    x = run.x[:, 0, :]
    write_csv(args.out, run.t_s, x)
    reading = classify(run.t_s, x)
    print(f"{args.gait}: {run.t_s.size} rows to {args.out}; classifier: {reading.label}"
          + (f", period {reading.period_s:.4f} s" if math.isfinite(reading.period_s) else ""))
    return 0


def _plan_from_args(args):
    from ..transitions.plans import plan_for

    if args.neurons is not None and args.pulse is None:
        raise InputError(f"--neurons {' '.join(map(str, args.neurons))}: allowed only with --pulse")
    pulse = None
    if args.pulse is not None:
        pulse = list(args.pulse)
        if args.neurons is not None:
            pulse.append(tuple(args.neurons))
    return plan_for(args.source, args.target, args.strategy, pulse=pulse, window=args.window,
                    pulse_curve=args.pulse_curve)


def cmd_transition(args) -> int:
    from ..transitions.runner import TransitionRun
    from ..transitions.trace import run_transition

    if args.source == args.target:
        raise InputError(f"--from {args.source} --to {args.target}: the gaits must differ")
    if args.duration is not None and not args.command_time < args.duration:
        raise InputError(
            f"command time = {args.command_time} s: must be < duration = {args.duration} s"
        )
    if not args.late > args.after:
        raise InputError(f"--late {args.late} s: must be > --after {args.after} s")
    plan = _plan_from_args(args)
    run = TransitionRun(dt_s=args.dt, after_s=args.after, late_after_s=args.late, clock_restart=not args.literal_clock)
    result = run_transition(args.source, args.target, args.command_time, plan=plan, run=run, duration_s=args.duration)
    if args.out:
        write_csv(args.out, result.t_s, result.x)
    pulse = None
    if plan.pulse is not None:
        p = plan.pulse
        pulse = {"gain_ratio": p.gain_ratio, "duration_s": p.duration_s, "rise_fraction": p.rise_fraction,
                 "fall_fraction": p.fall_fraction, "neurons": list(p.neurons), "curve": p.curve}
    r = result.reading
    data = {
        "source": plan.source, "target": plan.target, "strategy": plan.strategy,
        "window": list(plan.window) if plan.window else None, "pulse": pulse,
        "command_time": result.command_time_s,
        "execution_time": finite_or_none(result.execution_time_s),
        "switch_time": finite_or_none(result.switch_time_s),
        "F_at_command": finite_or_none(result.f_at_command),
        "F_at_execution": finite_or_none(result.f_at_execution),
        "outcome": result.outcome, "success": result.success,
        "early_outcome": result.early_outcome, "late_outcome": result.late_outcome,
        "after_s": args.after, "late_after_s": args.late, "verdict": result.verdict,
        "lags": None if r is None else [finite_or_none(v) for v in r.lags],
        "period_s": None if r is None else finite_or_none(r.period_s),
        "duration": float(result.t_s[-1]), "dt": args.dt, "clock_restart": not args.literal_clock,
    }
    write_json(args.json, data)
    ex = "never (window not reached)" if data["execution_time"] is None else f"{data['execution_time']:.4f} s"

    def check(label, after):
        return f"{label or 'beyond the trace'} at {after:g} s"

    curve = f", {plan.pulse.curve} pulse curve" if plan.pulse is not None else ""
    print(f"{plan.source} -> {plan.target} by {plan.strategy}{curve}: command {args.command_time:.4f} s "
          f"(F = {result.f_at_command:.3f}), executed {ex}; "
          f"{check(result.early_outcome, args.after)}, {check(result.late_outcome, args.late)} "
          f"after the target took effect: {result.verdict}")
    return 0


def cmd_classify(args) -> int:
    from ..analysis.classify import classify

    t, x = read_csv(args.file)
    if args.last is not None:
        sel = t >= t[-1] - args.last
        t, x = t[sel], x[sel]
    r = classify(t, x)
    lags = ", ".join("nan" if math.isnan(v) else f"{v:.3f}" for v in r.lags)
    print(f"{r.label}: lags of neurons 2-4 behind 1 ({lags}) cycles, period {r.period_s:.4f} s, "
          f"nearest {r.nearest or '-'} at {r.distance:.3f} cycle, stable {r.stable}, cycles {r.n_cycles}")
    write_json(args.json, {
        "label": r.label, "nearest": r.nearest, "distance": finite_or_none(r.distance),
        "lags": [finite_or_none(v) for v in r.lags], "period_s": finite_or_none(r.period_s),
        "stable": r.stable, "n_cycles": r.n_cycles,
    })
    return 0


def cmd_symmetry(args) -> int:
    text, data = describe_gait(args.gait, dt_s=args.dt)
    print(text)
    write_json(args.json, data)
    return 0


# ---------------------------------------------------------------------------
# Parser


def build_parser() -> argparse.ArgumentParser:
    parser = OneLineParser(prog="cpg", description="The eight-neuron CPG of Liu et al.: "
                                     "simulate gaits and transitions, reproduce the paper's sweeps.")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND", parser_class=OneLineParser)

    p = sub.add_parser("simulate", help="run one gait from Table 'initial state' and write x1..x8 as CSV")
    p.add_argument("--gait", choices=GAIT_NAMES, default="walk")
    p.add_argument("--duration", type=positive, default=2.0, help="simulated time in s (default 2)")
    add_dt(p)
    p.add_argument("--out", required=True, help="CSV file: header t,x1,...,x8, one row per step from t = 0")
    p.set_defaults(func=cmd_simulate)

    p = sub.add_parser("transition", help="one gait transition with its trace and outcome")
    p.add_argument("--from", dest="source", choices=GAIT_NAMES, required=True)
    p.add_argument("--to", dest="target", choices=GAIT_NAMES, required=True)
    p.add_argument("--command-time", type=non_negative, default=1.0, help="when the command is given, s")
    p.add_argument("--duration", type=positive, default=None,
                   help="end of the trace, s (> command time; default: the late check)")
    add_dt(p)
    p.add_argument("--strategy", choices=STRATEGY_NAMES, default=None, help="default: the paper's for this pair")
    p.add_argument("--window", type=non_negative, nargs=2, metavar=("LO", "HI"), help="F(x1) window of a Wait strategy")
    p.add_argument("--pulse", type=positive, nargs=4, metavar=("R_P", "T_P", "ETA_R", "ETA_F"), help="Power Pair pulse")
    add_list(p, "--neurons", whole, help="stimulated hip neurons (1-4) with --pulse, e.g. 1 3")
    p.add_argument("--literal-clock", action="store_true", help="keep t absolute in the sinusoid (no clock restart)")
    add_pulse_curve(p)
    add_checks(p)
    p.add_argument("--out", help="CSV trace file")
    p.add_argument("--json", help="JSON result file (strategy, command_time, execution_time, outcome, ...)")
    p.set_defaults(func=cmd_transition)

    add_table_parser(sub)
    add_windows_parser(sub)

    p = sub.add_parser("classify", help="classify the rhythm of a CSV trace (hip neurons 1-4)")
    p.add_argument("file", help="CSV with header t,x1,...,x8")
    p.add_argument("--last", type=positive, default=None, help="use only the last LAST seconds")
    p.add_argument("--json")
    p.set_defaults(func=cmd_classify)

    p = sub.add_parser("symmetry", help="Table 'subgroup' beside the symmetries measured on a gait")
    p.add_argument("--gait", choices=GAIT_NAMES, required=True)
    add_dt(p)
    p.add_argument("--json")
    p.set_defaults(func=cmd_symmetry)

    add_gamma_parser(sub)
    add_study_parser(sub)
    add_perturb_parser(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except (ValueError, FloatingPointError, OSError, MemoryError) as exc:
        # Library and input errors: one line, no traceback (FloatingPointError: non-finite state).
        message = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        print(f"cpg {args.command}: error: {message}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"cpg {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
