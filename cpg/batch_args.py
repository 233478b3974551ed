"""The batch parameters of ``python -m cpg table``, ``windows`` and ``gamma-sweep`` as a store
keeps them (I/O edge, beside cli.py).

``table_params(args)`` is the store header's ``params``; ``--from-store`` puts them back into
``args`` (:func:`apply_table_params`), so the table is redrawn with the store's parameters.
"""

from __future__ import annotations

from .strategies import TRANSITION_PAIRS

TABLE_CHUNK = 100
"""Command times per task in ``cpg table`` (the batch the numbers depend on, see cpg.outcome_maps)."""

TABLE_ARGS = ("trials", "pairs", "variants", "settle", "after", "late", "pulse_curve", "entry_margin", "dt")


def table_params(args) -> dict:
    return {
        "command": "cpg table", "trials": args.trials,
        "pairs": [list(p) for p in (args.pairs or TRANSITION_PAIRS)],
        "variants": list(args.variants or ["paper", "switch", "found"]),
        "settle": args.settle, "after": args.after, "late": args.late, "pulse_curve": args.pulse_curve,
        "entry_margin": args.entry_margin, "dt": args.dt, "chunk": TABLE_CHUNK,
    }


def apply_table_params(args) -> None:
    """--from-store: the store's parameters into args (StoreError if it is not a cpg table store)."""
    from .executor import load_stored_args
    from .store import StoreError

    params = load_stored_args(args, TABLE_ARGS)
    if params.get("command") != "cpg table":
        raise StoreError(f"store {args.from_store!r}: made by {params.get('command')!r}, not cpg table")
    for name in TABLE_ARGS:
        setattr(args, name, params[name])
    args.pairs = [tuple(p) for p in args.pairs]


WINDOWS_ARGS = ("source", "target", "strategy", "trials", "settle", "after", "late", "pulse_curve", "dt")


def windows_params(args) -> dict:
    return {"command": "cpg windows", **{name: getattr(args, name) for name in WINDOWS_ARGS}, "chunk": 100}


def apply_windows_params(args) -> None:
    """--from-store: the store's parameters into args (StoreError if it is not a windows store)."""
    from .executor import load_stored_args
    from .store import StoreError

    params = load_stored_args(args, WINDOWS_ARGS)
    if params.get("command") != "cpg windows":
        raise StoreError(f"store {args.from_store!r}: made by {params.get('command')!r}, not cpg windows")
    for name in WINDOWS_ARGS:
        setattr(args, name, params[name])


def gamma_params(args, gammas) -> dict:
    return {"command": "cpg gamma-sweep", "gammas": [float(g) for g in gammas], "duration": args.duration,
            "analyse": args.analyse, "dt": args.dt, "chunk": 10}


def apply_gamma_params(args) -> None:
    from .executor import load_stored_args
    from .store import StoreError

    params = load_stored_args(args, ("gammas", "duration", "analyse", "dt"))
    if params.get("command") != "cpg gamma-sweep":
        raise StoreError(f"store {args.from_store!r}: made by {params.get('command')!r}, not cpg gamma-sweep")
    args.gammas, args.duration, args.analyse, args.dt = (params[n] for n in ("gammas", "duration", "analyse", "dt"))
