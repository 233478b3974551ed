"""Command line of the CPG library: ``python -m cpg <command>`` (console script ``cpg``).

Commands: simulate, transition, table, windows, classify, symmetry, gamma-sweep, study, perturb.
Bad input ends with one line naming the value and what is allowed, exit code 2.
"""

from __future__ import annotations

import argparse
import math
import sys
from typing import Sequence

import numpy as np

from .argtypes import InputError, OneLineParser, count, dt, non_negative, number, pair, positive
from .constants import COUPLING_LIMIT, DEFAULT_DT_S, GAIT_NAMES, MAX_DT_S
from .files import finite_or_none, read_csv, write_csv, write_json
from .executor import add_execution_args
from .reports import describe_gait, format_matrix
from .perturb_cli import add_perturb_parser
from .study_cli import add_study_parser
from .strategies import (
    COMMAND_START_S,
    DEFAULT_PULSE_CURVE,
    EARLY_CHECK_S,
    LATE_CHECK_S,
    PULSE_CURVES,
    NO_WAIT_STRATEGIES,
    PAPER_TRANSITIONS,
    STRATEGY_NAMES,
    TRANSITION_PAIRS,
)


# ---------------------------------------------------------------------------
# Helpers


def _progress_bar(total: int, desc: str, unit: str = "trial"):
    """A tqdm bar on stderr and a progress(done, total) callback that drives it."""
    from tqdm import tqdm

    bar = tqdm(total=total, desc=desc, unit=unit, file=sys.stderr, leave=False, dynamic_ncols=True)

    def update(done: int, new_total: int) -> None:
        if bar.total != new_total:
            bar.total = new_total
        bar.update(done - bar.n)

    return bar, update


# ---------------------------------------------------------------------------
# Commands


def cmd_simulate(args) -> int:
    from .classify import classify
    from .integrate import simulate
    from .network import gait_params

    run = simulate(gait_params(args.gait), args.duration, args.dt, record_every=1)
    x = run.x[:, 0, :]
    write_csv(args.out, run.t_s, x)
    reading = classify(run.t_s, x)
    print(f"{args.gait}: {run.t_s.size} rows to {args.out}; classifier: {reading.label}"
          + (f", period {reading.period_s:.4f} s" if math.isfinite(reading.period_s) else ""))
    return 0


def _plan_from_args(args):
    from .plans import plan_for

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
    from .transitions import TransitionRun
    from .transition_trace import run_transition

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


def cmd_table(args) -> int:
    from .batch_args import TABLE_CHUNK, apply_table_params, table_params
    from .executor import open_batch
    from .success_table import VARIANT_TITLES, success_table
    from .transitions import TransitionRun

    if args.from_store:
        apply_table_params(args)
    variants = args.variants or ["paper", "switch", "found"]
    pairs = TRANSITION_PAIRS if not args.pairs else args.pairs
    if not args.entry_margin < 1.0:
        raise InputError(f"entry margin = {args.entry_margin}: allowed range is [0, 1)")
    if not args.late > args.after:
        raise InputError(f"--late {args.late} s: must be > --after {args.after} s")
    run = TransitionRun(dt_s=args.dt, after_s=args.after, late_after_s=args.late)
    with open_batch(args, table_params(args), "table") as runner:
        table = success_table(n_trials=args.trials, pairs=pairs, variants=variants, settle_s=args.settle, run=run,
                              entry_margin=args.entry_margin, pulse_curve=args.pulse_curve, runner=runner,
                              chunk=TABLE_CHUNK)
    data = table.to_dict()
    data["paper_claim"] = "every transition succeeds with its strategy (section 'Gait transition strategy')"
    data["command"] = "python -m cpg " + " ".join(sys.argv[1:])
    write_json(args.json, data)
    claim = np.where(np.eye(len(GAIT_NAMES), dtype=bool), np.nan, 1.0)
    print(f"Success rates: {args.trials} command times per transition, outcome {args.after:g} s (early) and "
          f"{args.late:g} s (late) after the target takes effect; Power Pair edges: {table.settings['pulse_curve']}")
    print(format_matrix(claim, "paper's claim (S.1-S.4): every transition succeeds"))
    for v in variants:
        print()
        print(format_matrix(table.matrix(v), VARIANT_TITLES[v] + f", early ({args.after:g} s)"))
        print(format_matrix(table.matrix(v, late=True), VARIANT_TITLES[v] + f", late ({args.late:g} s)"))
        settling = [e for e in table.entries if e.variant == v and e.n_settling]
        if settling:
            print("settling (unstable early, the target late): "
                  + ", ".join(f"{e.source}->{e.target} {e.n_settling}" for e in settling))
    if "found" in variants:
        print()
        print("windows of F(x1): paper vs found (from the no-wait outcome map)")
        for key, found in table.settings.get("found_windows", {}).items():
            s, t = key.split("->")
            paper = PAPER_TRANSITIONS[(s, t)].window
            f = "none" if found is None else f"[{found['low']:.3f}, {found['high']:.3f}]" + (" wraps" if found["wraps"] else "")
            print(f"  {key:<14} paper [{paper[0]:.3f}, {paper[1]:.3f}]   found {f}")
    return 0


def cmd_windows(args) -> int:
    from .outcome_maps import find_window
    from .transitions import TransitionRun
    from .outcomes import verdict_counts

    from .batch_args import apply_windows_params, windows_params
    from .executor import open_batch

    if args.from_store:
        apply_windows_params(args)
    if args.source is None or args.target is None:
        raise InputError("--from and --to: both are needed (or --from-store FILE)")
    if args.source == args.target:
        raise InputError(f"--from {args.source} --to {args.target}: the gaits must differ")
    paper = PAPER_TRANSITIONS[(args.source, args.target)]
    run = TransitionRun(dt_s=args.dt, after_s=args.after, late_after_s=args.late)
    with open_batch(args, windows_params(args), f"{args.source}->{args.target}") as runner:
        best, ivs, m = find_window(args.source, args.target, n_commands=args.trials, runner=runner,
                                   strategy=args.strategy, settle_s=args.settle, run=run,
                                   pulse_curve=args.pulse_curve, label="windows")
    strategy = m.strategy
    late = m.late_success
    print(f"{args.source} -> {args.target} by {strategy} without waiting: {m.n_trials} commands, "
          f"success {100 * m.success_rate:.1f}% at {args.after:g} s, {100 * late.mean():.1f}% at {args.late:g} s; "
          f"outcomes {m.counts()}; verdicts {verdict_counts(m.verdicts)}")
    print(f"paper's strategy {paper.strategy}, window {list(paper.window) if paper.window else 'none'}")
    if not ivs:
        print("no successful interval of F(x1)")
    for iv in ivs:
        mark = "  <- best" if iv is best else ""
        print(f"  F in [{iv.low:.3f}, {iv.high:.3f}]{' (wraps through 2=0)' if iv.wraps else ''}: "
              f"{iv.n_success}/{iv.n_samples} succeed ({100 * iv.success_fraction:.0f}%){mark}")
    data = m.to_dict(trials=True)
    data["intervals"] = [iv.to_dict() for iv in ivs]
    data["best"] = None if best is None else best.to_dict()
    data["paper_window"] = list(paper.window) if paper.window else None
    write_json(args.json, data)
    return 0


def cmd_classify(args) -> int:
    from .classify import classify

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


def cmd_gamma_sweep(args) -> int:
    from .batch_args import apply_gamma_params, gamma_params
    from .constants import GAMMA_SWEEP_CLAIM
    from .executor import open_batch
    from .experiments import gamma_tasks, sweep_from_rows

    if args.from_store:
        apply_gamma_params(args)
    if args.gammas:
        gammas = np.array(args.gammas, float)
    else:
        lo, hi = GAMMA_SWEEP_CLAIM.gamma_range
        gammas = np.round(np.linspace(lo, hi, args.n), 6)
    # checked before the progress bar starts, so that the error stays one line
    bad = gammas[np.abs(gammas) > COUPLING_LIMIT]
    if bad.size:
        raise InputError(f"gamma = {bad[0]}: allowed range is [{-COUPLING_LIMIT:g}, {COUPLING_LIMIT:g}]")
    if not args.duration > args.analyse:
        raise InputError(f"duration = {args.duration} s: must be > the analysed span {args.analyse} s")
    with open_batch(args, gamma_params(args, gammas), "gamma sweep") as runner:
        rows = runner(gamma_tasks(gammas, duration_s=args.duration, analyse_s=args.analyse, dt_s=args.dt))
    sweep = sweep_from_rows([r for part in rows for r in part])
    claim = GAMMA_SWEEP_CLAIM
    print(f"gamma sweep with walk settings ({gammas.size} values, last {args.analyse:g} s of {args.duration:g} s)")
    print(f"paper: phase {claim.stable_phase_range[0]}-{claim.stable_phase_range[1]} where stable; "
          f"no stable limit cycle at gamma = {', '.join(str(g) for g in claim.unstable_gammas)}")
    print(" gamma   x5 shift  lag 5<-1  stable  hip rhythm")
    for g, s, l, st, h in zip(sweep.gammas, sweep.shift_5, sweep.lag_5_behind_1, sweep.stable, sweep.hip_label):
        print(f"{g:6.3f}   {s:8.3f}  {l:8.3f}  {str(bool(st)):6}  {h}")
    st = sweep.stable
    if st.any():
        print(f"measured: shift {sweep.shift_5[st].min():.3f}-{sweep.shift_5[st].max():.3f} where stable; "
              f"unstable at gamma = {', '.join(f'{g:g}' for g in sweep.gammas[~st]) or 'none'}")
    write_json(args.json, sweep.to_dict())
    return 0


# ---------------------------------------------------------------------------
# Parser


def build_parser() -> argparse.ArgumentParser:
    parser = OneLineParser(prog="cpg", description="The eight-neuron CPG of Liu et al.: "
                                     "simulate gaits and transitions, reproduce the paper's sweeps.")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND", parser_class=OneLineParser)

    def add_dt(p):
        p.add_argument("--dt", type=dt, default=DEFAULT_DT_S, help=f"RK4 step in s, (0, {MAX_DT_S:g}] (default {DEFAULT_DT_S:g})")

    def add_pulse_curve(p):
        p.add_argument("--pulse-curve", choices=tuple(PULSE_CURVES), default=None,
                       help=f"shape of the Power Pair edges (default {DEFAULT_PULSE_CURVE}: the authors' code; "
                            "paper_text: Appendix C's text)")

    def add_checks(p):
        p.add_argument("--after", type=positive, default=EARLY_CHECK_S,
                       help=f"early outcome this long after the target takes effect, s (default {EARLY_CHECK_S:g})")
        p.add_argument("--late", type=positive, default=LATE_CHECK_S,
                       help=f"late outcome, s (> --after; default {LATE_CHECK_S:g})")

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
    p.add_argument("--neurons", type=int, nargs="+", help="stimulated hip neurons (1-4) with --pulse")
    p.add_argument("--literal-clock", action="store_true", help="keep t absolute in the sinusoid (no clock restart)")
    add_pulse_curve(p)
    add_checks(p)
    p.add_argument("--out", help="CSV trace file")
    p.add_argument("--json", help="JSON result file (strategy, command_time, execution_time, outcome, ...)")
    p.set_defaults(func=cmd_transition)

    p = sub.add_parser("table", help="the 20-transition success table (three variants)")
    p.add_argument("--trials", type=count, default=500, help="command times per transition (default 500)")
    p.add_argument("--variants", nargs="+", choices=("paper", "switch", "found"))
    p.add_argument("--settle", type=non_negative, default=COMMAND_START_S,
                   help=f"source gait settling time before the first command, s (default {COMMAND_START_S:g})")
    add_checks(p)
    add_pulse_curve(p)
    p.add_argument("--pairs", type=pair, nargs="+", metavar="FROM:TO", help="only these transitions, e.g. walk:trot")
    p.add_argument("--entry-margin", type=non_negative, default=0.0,
                   help="(c): move a found window's entry end inwards by this fraction of its width")
    add_dt(p)
    p.add_argument("--json", help="JSON file with every entry")
    add_execution_args(p)
    p.set_defaults(func=cmd_table)

    p = sub.add_parser("windows", help="successful intervals of F(x1) from an outcome map")
    p.add_argument("--from", dest="source", choices=GAIT_NAMES, help="gait before (needed unless --from-store)")
    p.add_argument("--to", dest="target", choices=GAIT_NAMES, help="gait after (needed unless --from-store)")
    p.add_argument("--strategy", choices=NO_WAIT_STRATEGIES, default=None,
                   help="strategy without waiting (default: the paper's, without its wait)")
    p.add_argument("--trials", type=count, default=500)
    p.add_argument("--settle", type=non_negative, default=COMMAND_START_S)
    add_checks(p)
    add_pulse_curve(p)
    add_dt(p)
    p.add_argument("--json", help="JSON file with the map and intervals")
    add_execution_args(p)
    p.set_defaults(func=cmd_windows)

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

    p = sub.add_parser("gamma-sweep", help="hip-knee phase against gamma, walk settings (Fig. 'phase relation')")
    p.add_argument("--n", type=count, default=101, help="number of gamma values from 0 to -1 (default 101)")
    p.add_argument("--gammas", type=number, nargs="+", help="explicit gamma values instead of --n")
    p.add_argument("--duration", type=positive, default=20.0)
    p.add_argument("--analyse", type=positive, default=5.0, help="analysed span at the end, s")
    add_dt(p)
    p.add_argument("--json")
    add_execution_args(p)
    p.set_defaults(func=cmd_gamma_sweep)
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
