"""The batch flags of every batch command (``cpg table / windows / gamma-sweep / study``,
``robots table / study / speeds``): one home (I/O edge, beside cli.py).

* :func:`add_execution_args`: ``--workers``, ``--scheduler``, ``--store``, ``--resume``,
  ``--from-store`` (:func:`end_batch_parser`: with ``--json``); :class:`open_batch` turns them into the :class:`cpg.edge.executor.BatchRunner`;
* :class:`BatchArgs`: the parameters of a batch a store keeps (its header's ``params``), and
  ``--from-store`` putting them back into the args, so the batch is redrawn with the store's
  parameters;
* :func:`add_grid_arg` and :func:`grid_of`: ``--grid NAME=LO:HI:N`` of the studies (cpg.sweeps.studies),
  :func:`need_pairs`: their ``--pairs``;
"""

from __future__ import annotations

import sys
from dataclasses import dataclass
from typing import Sequence

from .executor import LOCAL_CLUSTER, SCHEDULER_ENV, BatchRunner, Executor
from .store import StoreError, TrialStore, json_ready, read_store, stored_params


def add_execution_args(p, workers_default: int = 2) -> None:
    """--workers, --scheduler, --store, --resume, --from-store on an argparse (sub)parser."""
    from .argtypes import count

    p.add_argument("--workers", type=count, default=workers_default,
                   help=f"local processes, or local-cluster workers (default {workers_default})")
    p.add_argument("--scheduler", default=None,
                   help=f"where tasks run: tcp://HOST:PORT of a dask scheduler, or {LOCAL_CLUSTER} "
                        f"(default: ${SCHEDULER_ENV} if set, else local processes)")
    p.add_argument("--store", default=None, help="append every finished trial to this JSON-lines store")
    p.add_argument("--resume", action="store_true", help="with --store: continue that store, run only what it lacks")
    p.add_argument("--from-store", default=None, metavar="FILE",
                   help="redraw from this store with its parameters, running nothing")


def end_batch_parser(p, func, json_help: str | None = None) -> None:
    """The last flags of a ``python -m cpg`` batch command: --json FILE and the execution flags;
    ``func`` runs the command."""
    p.add_argument("--json", help=json_help)
    add_execution_args(p)
    p.set_defaults(func=func)


@dataclass(frozen=True)
class BatchArgs:
    """The parameters of one batch command that a store keeps: ``command`` (its name, e.g.
    "cpg table"), the args ``names`` (in the header's order) and ``fixed`` (name, value) items
    after them (e.g. the chunk the numbers depend on); ``optional`` (name, default) items are
    kept only where the args differ from the default (stores made before they existed still load)."""

    command: str
    names: tuple[str, ...]
    fixed: tuple[tuple[str, object], ...] = ()
    optional: tuple[tuple[str, object], ...] = ()

    def params(self, args, **values) -> dict:
        """The store header's ``params``: the args (``values`` given here instead, e.g. the pairs
        a default stands for) and the fixed items."""
        out: dict = {"command": self.command}
        for name in self.names:
            out[name] = json_ready(values[name] if name in values else getattr(args, name))
        out.update(self.fixed)
        for name, default in self.optional:
            value = values[name] if name in values else getattr(args, name, default)
            if value != default:
                out[name] = json_ready(value)
        return out

    def load(self, args) -> None:
        """With ``--from-store``: the store's parameters into args, pairs as tuples (StoreError if
        the store is not one of this command's); without, nothing."""
        if not args.from_store:
            return
        params = stored_params(args.from_store)
        missing = [n for n in self.names if n not in params]
        if missing:
            raise StoreError(f"store {args.from_store!r}: made by another command (no parameter {missing[0]})")
        if params.get("command") != self.command:
            raise StoreError(f"store {args.from_store!r}: made by {params.get('command')!r}, not {self.command}")
        for name in self.names:
            setattr(args, name, params[name])
        for name, default in self.optional:
            setattr(args, name, params.get(name, default))
        if "pairs" in self.names:
            args.pairs = [tuple(p) for p in args.pairs]


def need_pairs(args) -> None:
    """A study needs its ``--pairs`` (ValueError otherwise)."""
    if not args.pairs:
        raise ValueError("--pairs: give at least one FROM:TO (e.g. bound:trot)")


def add_grid_arg(p, axes: Sequence[str]) -> None:
    """--grid NAME=LO:HI:N (repeatable) with NAME one of axes (cpg.sweeps.studies.parse_axis)."""
    p.add_argument("--grid", action="append", default=[], metavar="NAME=LO:HI:N",
                   help=f"an axis, NAME=LO:HI:N or NAME=V1,V2,... (window: LO-HI,...); NAME one of "
                        f"{', '.join(axes)}; repeat for more axes")


def grid_of(args, axes: Sequence[str] | None = None, choices: dict | None = None) -> list[dict]:
    """The grid points of ``--grid`` (cpg.sweeps.studies.grid_points; ValueError on a bad axis)."""
    from ..sweeps.studies import NETWORK_AXES, grid_points, parse_grid

    return grid_points(parse_grid(args.grid, NETWORK_AXES if axes is None else axes, choices))


class open_batch:
    """Context manager giving the :class:`BatchRunner` the command-line args ask for; ``params``
    are the batch's parameters (the store's header). Checks the flags (ValueError, one line).
    ``partial``: with ``--from-store``, the trials the store has so far are enough (a run still
    going on, or stopped before its end); without, a missing trial is an error."""

    def __init__(self, args, params: dict, desc: str, partial: bool = False):
        self.args, self.params, self.desc, self.partial = args, params, desc, bool(partial)
        self.executor = self.store = self.runner = None

    def __enter__(self) -> BatchRunner:
        a = self.args
        if a.resume and not a.store:
            raise ValueError("--resume: needs --store FILE (the store to continue)")
        if a.from_store and (a.store or a.resume):
            raise ValueError("--from-store: runs nothing, so --store and --resume are not allowed with it")
        if self.partial and not a.from_store:
            raise ValueError("--partial: reads a store as far as it goes, so it needs --from-store FILE")
        if a.from_store:
            _, rows, _ = read_store(a.from_store)
            self.runner = BatchRunner(None, stored=rows, desc=self.desc, path=a.from_store, partial=self.partial)
            return self.runner
        self.executor = Executor(a.workers, a.scheduler).__enter__()  # an unreachable scheduler: before any file
        if a.store:
            try:
                self.store = TrialStore(a.store, self.params, resume=a.resume)
            except BaseException:
                self.executor.__exit__(None, None, None)
                raise
            if self.store.stored_code not in (None, self.store.code):
                print(f"note: store {a.store} was begun by code {self.store.stored_code}, this is {self.store.code}",
                      file=sys.stderr)
        self.runner = BatchRunner(self.executor, self.store, desc=self.desc, path=a.store)
        return self.runner

    def __exit__(self, *exc) -> None:
        if self.runner is not None:
            self.runner.close()
        if self.executor is not None:
            self.executor.__exit__(*exc)
        if self.store is not None:
            self.store.close()
