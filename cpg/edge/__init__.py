"""The batch edge, the only part of :mod:`cpg` that does I/O: the command lines (:mod:`.cli`,
:mod:`.batch_cli`, :mod:`.study_cli`, :mod:`.perturb_cli`; their argument types in
:mod:`.argtypes` and batch flags in :mod:`.batch_args`), their files and text (:mod:`.files`,
:mod:`.reports`), the one executor (:mod:`.executor`: local processes or Dask) and the one trial
store (:mod:`.store`). No numerical module imports it."""

from __future__ import annotations

from .argtypes import add_list, count, number, OneLineParser, pair, port
from .batch_args import add_execution_args, add_grid_arg, BatchArgs, grid_of, need_pairs, open_batch
from .batch_cli import TABLE_CHUNK
from .executor import BatchRunner, Executor
from .store import json_ready, parse_store, store_text

__all__ = [
    "BatchArgs", "BatchRunner", "Executor", "OneLineParser", "TABLE_CHUNK",
    "add_execution_args", "add_grid_arg", "add_list", "count", "grid_of", "json_ready",
    "need_pairs", "number", "open_batch", "pair", "parse_store", "port", "store_text",
]
