"""Tasks of a batch: the unit that the executor (:mod:`cpg.edge.executor`) sends somewhere to run.

Pure: a task is a frozen, picklable description of some trials (``keys``, one string per
trial, unique within its batch) and a ``run()`` that computes their rows (plain JSON-ready
dicts, each with its ``"key"``). Whatever runs a task, the same task gives the same rows
bit for bit: a task fixes everything its numbers depend on (for the network, the chunk of
command times batched together). A ``Runner`` takes a list of tasks and returns their rows
in the same order; :func:`run_serially` is the in-process one that the library functions
use when no runner is given, :class:`cpg.edge.executor.BatchRunner` the one of the command lines.
"""

from __future__ import annotations

import math
from typing import Callable, Protocol, Sequence

from ..model.integrate import Progress


class Task(Protocol):
    keys: tuple[str, ...]
    """One key per trial, in the order of the rows run() returns."""
    forks: bool
    """run() forks its process (os.fork): it must run in a single-threaded process."""

    def run(self) -> list[dict]: ...


Runner = Callable[[Sequence[Task]], list[list[dict]]]
"""Runs tasks (anywhere) and returns each task's rows, in the order of the tasks."""


def run_serially(tasks: Sequence[Task], progress: Progress | None = None) -> list[list[dict]]:
    """Every task in this process, one after the other; ``progress(trials done, trials)``."""
    total = sum(len(t.keys) for t in tasks)
    out, done = [], 0
    for task in tasks:
        out.append(task.run())
        done += len(task.keys)
        if progress is not None:
            progress(done, total)
    return out


def finite_or_none(value) -> float | None:
    """A float for JSON: NaN and infinities become None (read back with :func:`none_to_nan`)."""
    if value is None:
        return None
    v = float(value)
    return v if math.isfinite(v) else None


def none_to_nan(value) -> float:
    return math.nan if value is None else float(value)
