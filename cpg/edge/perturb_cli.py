"""``python -m cpg perturb``: the perturbation test of Fig. "5gaits and perturbations"(f) over
many seeds, one task a seed, through the executor and the store (I/O edge, beside cli.py)."""

from __future__ import annotations

from .batch_args import BatchArgs, end_batch_parser, open_batch
from ..paper.constants import GAIT_NAMES

PERTURB_ARGS = BatchArgs("cpg perturb", ("seeds", "gaits", "end", "noise_interval", "dt"))


def add_perturb_parser(sub) -> None:
    from .argtypes import add_dt, add_list, choice_of, positive, seed_list

    p = sub.add_parser("perturb", help="the perturbation test (Fig. 5(f)) over seeds: does each gait keep its rhythm?")
    add_list(p, "--seeds", seed_list, split=False, default=list(range(20)), metavar="LO:HI|S1,S2,..",
                   help="random seeds, one task each (default 0:20)")
    add_list(p, "--gaits", choice_of(GAIT_NAMES, "gait"), default=list(GAIT_NAMES), help="e.g. bound pace")
    p.add_argument("--end", type=positive, default=25.0, help="end of each run, s (>= 18; default 25)")
    p.add_argument("--noise-interval", type=positive, default=0.01,
                   help="time between two noise draws, s (>= dt; default 0.01)")
    add_dt(p)
    end_batch_parser(p, cmd_perturb, "JSON file: per-gait summary and every row")


def cmd_perturb(args) -> int:
    from ..sweeps.experiments import check_perturbation_settings, perturbation_summary, perturbation_tasks
    from .files import write_json

    PERTURB_ARGS.load(args)
    settings = {"end_s": args.end, "noise_interval_s": args.noise_interval, "dt_s": args.dt}
    check_perturbation_settings(args.end, args.noise_interval, args.dt)  # one line before the progress bar
    params = PERTURB_ARGS.params(args)
    with open_batch(args, params, "perturbation seeds") as runner:
        rows = [r for part in runner(perturbation_tasks(args.seeds, args.gaits, **settings)) for r in part]
    summary = perturbation_summary(rows)
    print(f"perturbation test (Fig. 5(f)): {len(args.seeds)} seed(s), runs of {args.end:g} s; kept = same gait "
          f"before and after, every lag within 0.05 cycle")
    print(f"{'gait':<6} {'kept':>9}  {'median lag change':>17}  {'largest':>7}  gaits seen after")
    for gait, s in summary.items():
        med = "-" if s["lag_change_median"] is None else f"{s['lag_change_median']:.4f}"
        top = "-" if s["lag_change_max"] is None else f"{s['lag_change_max']:.4f}"
        print(f"{gait:<6} {s['kept']:>4}/{s['seeds']:<4}  {med:>17}  {top:>7}  {', '.join(s['after_labels'])}")
    write_json(args.json, {"params": params, "summary": summary, "rows": rows})
    return 0
