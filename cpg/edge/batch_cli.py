"""``python -m cpg table``, ``windows`` and ``gamma-sweep``: the batches of the paper's sweeps
run through the executor and the store (I/O edge, beside cli.py), and the parameters of each
that a store keeps (:class:`cpg.edge.batch_args.BatchArgs`)."""

from __future__ import annotations

import sys

import numpy as np

from .argtypes import (
    InputError, add_checks, add_dt, add_kernel, add_list, add_pulse_curve, add_refine, choice_of, count, map_stride,
    non_negative, number, pair, positive,
)
from .batch_args import BatchArgs, end_batch_parser, open_batch
from ..paper.constants import COUPLING_LIMIT, GAIT_NAMES
from .files import write_json
from .reports import format_matrix
from ..paper.strategies import COMMAND_START_S, NO_WAIT_STRATEGY_NAMES, PAPER_TRANSITIONS, TRANSITION_PAIRS

TABLE_CHUNK = 100
"""Command times per task in ``cpg table`` (the batch the numbers depend on, see cpg.sweeps.outcome_maps)."""

TABLE_ARGS = BatchArgs("cpg table", ("trials", "pairs", "variants", "settle", "after", "late", "pulse_curve",
                                     "entry_margin", "dt"), fixed=(("chunk", TABLE_CHUNK),),
                         optional=(("kernel", "exact"),))
WINDOWS_ARGS = BatchArgs("cpg windows", ("source", "target", "strategy", "trials", "settle", "after", "late",
                                         "pulse_curve", "dt"), fixed=(("chunk", 100),),
                           optional=(("kernel", "exact"), ("refine", 1)))
GAMMA_ARGS = BatchArgs("cpg gamma-sweep", ("gammas", "duration", "analyse", "dt"), fixed=(("chunk", 10),))


def cmd_table(args) -> int:
    from ..sweeps.success_table import VARIANT_TITLES, VARIANTS, success_table
    from ..transitions.runner import TransitionRun

    TABLE_ARGS.load(args)
    variants = args.variants or list(VARIANTS)
    pairs = TRANSITION_PAIRS if not args.pairs else args.pairs
    if not args.entry_margin < 1.0:
        raise InputError(f"entry margin = {args.entry_margin}: allowed range is [0, 1)")
    if not args.late > args.after:
        raise InputError(f"--late {args.late} s: must be > --after {args.after} s")
    run = TransitionRun(dt_s=args.dt, after_s=args.after, late_after_s=args.late, kernel=args.kernel)
    with open_batch(args, TABLE_ARGS.params(args, pairs=pairs, variants=variants), "table") as runner:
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
    from ..sweeps.outcome_maps import MapGrid, find_window
    from ..transitions.runner import TransitionRun
    from ..transitions.outcomes import verdict_counts

    WINDOWS_ARGS.load(args)
    if args.source is None or args.target is None:
        raise InputError("--from and --to: both are needed (or --from-store FILE)")
    if args.source == args.target:
        raise InputError(f"--from {args.source} --to {args.target}: the gaits must differ")
    paper = PAPER_TRANSITIONS[(args.source, args.target)]
    run = TransitionRun(dt_s=args.dt, after_s=args.after, late_after_s=args.late, kernel=args.kernel)
    params = WINDOWS_ARGS.params(args, refine=map_stride(args))
    with open_batch(args, params, f"{args.source}->{args.target}") as runner:
        best, ivs, m = find_window(args.source, args.target, args.strategy, MapGrid(args.trials, None, args.settle),
                                   args.pulse_curve, run=run, runner=runner, label="windows",
                                   stride=map_stride(args))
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


def cmd_gamma_sweep(args) -> int:
    from ..paper.constants import GAMMA_SWEEP_CLAIM
    from ..sweeps.experiments import gamma_tasks, sweep_from_rows

    GAMMA_ARGS.load(args)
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
    with open_batch(args, GAMMA_ARGS.params(args, gammas=gammas), "gamma sweep") as runner:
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
# Parsers


def add_table_parser(sub) -> None:
    """The parser of ``cpg table``."""
    from ..sweeps.success_table import VARIANTS

    p = sub.add_parser("table", help="the 20-transition success table (three variants)")
    p.add_argument("--trials", type=count, default=500, help="command times per transition (default 500)")
    add_list(p, "--variants", choice_of(VARIANTS, "variant"), help="table variants (default all): paper switch found")
    p.add_argument("--settle", type=non_negative, default=COMMAND_START_S,
                   help=f"source gait settling time before the first command, s (default {COMMAND_START_S:g})")
    add_checks(p)
    add_pulse_curve(p)
    add_list(p, "--pairs", pair, metavar="FROM:TO", help="only these transitions, e.g. walk:trot bound:trot")
    p.add_argument("--entry-margin", type=non_negative, default=0.0,
                   help="(c): move a found window's entry end inwards by this fraction of its width")
    add_dt(p)
    add_kernel(p)
    end_batch_parser(p, cmd_table, "JSON file with every entry")


def add_windows_parser(sub) -> None:
    """The parser of ``cpg windows``."""
    p = sub.add_parser("windows", help="successful intervals of F(x1) from an outcome map")
    p.add_argument("--from", dest="source", choices=GAIT_NAMES, help="gait before (needed unless --from-store)")
    p.add_argument("--to", dest="target", choices=GAIT_NAMES, help="gait after (needed unless --from-store)")
    p.add_argument("--strategy", choices=NO_WAIT_STRATEGY_NAMES, default=None,
                   help="strategy without waiting (default: the paper's, without its wait)")
    p.add_argument("--trials", type=count, default=500)
    p.add_argument("--settle", type=non_negative, default=COMMAND_START_S)
    add_checks(p)
    add_pulse_curve(p)
    add_dt(p)
    add_kernel(p)
    add_refine(p)
    end_batch_parser(p, cmd_windows, "JSON file with the map and intervals")


def add_gamma_parser(sub) -> None:
    """The parser of ``cpg gamma-sweep``."""
    p = sub.add_parser("gamma-sweep", help="hip-knee phase against gamma, walk settings (Fig. 'phase relation')")
    p.add_argument("--n", type=count, default=101, help="number of gamma values from 0 to -1 (default 101)")
    add_list(p, "--gammas", number, help="explicit gamma values instead of --n, e.g. -0.6 -0.53")
    p.add_argument("--duration", type=positive, default=20.0)
    p.add_argument("--analyse", type=positive, default=5.0, help="analysed span at the end, s")
    add_dt(p)
    end_batch_parser(p, cmd_gamma_sweep)
