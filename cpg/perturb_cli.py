"""``python -m cpg perturb``: the perturbation test of Fig. "5gaits and perturbations"(f) over
many seeds, one task a seed, through the executor and the store (I/O edge, beside cli.py)."""

from __future__ import annotations

from .constants import DEFAULT_DT_S, GAIT_NAMES

PERTURB_ARGS = ("seeds", "gaits", "end", "noise_interval", "dt")


def add_perturb_parser(sub) -> None:
    from .argtypes import dt, positive, seed_list
    from .executor import add_execution_args

    p = sub.add_parser("perturb", help="the perturbation test (Fig. 5(f)) over seeds: does each gait keep its rhythm?")
    p.add_argument("--seeds", type=seed_list, default=list(range(20)), metavar="LO:HI|S1,S2,..",
                   help="random seeds, one task each (default 0:20)")
    p.add_argument("--gaits", nargs="+", choices=GAIT_NAMES, default=list(GAIT_NAMES))
    p.add_argument("--end", type=positive, default=25.0, help="end of each run, s (>= 18; default 25)")
    p.add_argument("--noise-interval", type=positive, default=0.01,
                   help="time between two noise draws, s (>= dt; default 0.01)")
    p.add_argument("--dt", type=dt, default=DEFAULT_DT_S, help=f"RK4 step, s (default {DEFAULT_DT_S:g})")
    p.add_argument("--json", help="JSON file: per-gait summary and every row")
    add_execution_args(p)
    p.set_defaults(func=cmd_perturb)


def perturb_params(args) -> dict:
    return {"command": "cpg perturb", "seeds": list(args.seeds), "gaits": list(args.gaits), "end": args.end,
            "noise_interval": args.noise_interval, "dt": args.dt}


def cmd_perturb(args) -> int:
    from .executor import load_stored_args, open_batch
    from .experiments import check_perturbation_settings, perturbation_summary, perturbation_tasks
    from .files import write_json
    from .store import StoreError

    if args.from_store:
        params = load_stored_args(args, PERTURB_ARGS)
        if params.get("command") != "cpg perturb":
            raise StoreError(f"store {args.from_store!r}: made by {params.get('command')!r}, not cpg perturb")
        for name in PERTURB_ARGS:
            setattr(args, name, params[name])
    settings = {"end_s": args.end, "noise_interval_s": args.noise_interval, "dt_s": args.dt}
    check_perturbation_settings(args.end, args.noise_interval, args.dt)  # one line before the progress bar
    with open_batch(args, perturb_params(args), "perturbation seeds") as runner:
        rows = [r for part in runner(perturbation_tasks(args.seeds, args.gaits, **settings)) for r in part]
    summary = perturbation_summary(rows)
    print(f"perturbation test (Fig. 5(f)): {len(args.seeds)} seed(s), runs of {args.end:g} s; kept = same gait "
          f"before and after, every lag within 0.05 cycle")
    print(f"{'gait':<6} {'kept':>9}  {'median lag change':>17}  {'largest':>7}  gaits seen after")
    for gait, s in summary.items():
        med = "-" if s["lag_change_median"] is None else f"{s['lag_change_median']:.4f}"
        top = "-" if s["lag_change_max"] is None else f"{s['lag_change_max']:.4f}"
        print(f"{gait:<6} {s['kept']:>4}/{s['seeds']:<4}  {med:>17}  {top:>7}  {', '.join(s['after_labels'])}")
    write_json(args.json, {"params": perturb_params(args), "summary": summary, "rows": rows})
    return 0
