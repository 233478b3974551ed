"""The execution layer: where the tasks of every batch run (issue 10), and the runner that
goes through the trial store. I/O edge, beside :mod:`cpg.edge.store` (the numerical modules only
see a :data:`cpg.sweeps.tasks.Runner`).

One executor, three places, all behind ``concurrent.futures``:

* local processes (default): ``ProcessPoolExecutor`` with ``workers`` processes, started by
  ``spawn`` (clean single-threaded interpreters);
* ``--scheduler tcp://HOST:PORT`` (or the environment's ``DASK_SCHEDULER_ADDRESS``): a running
  Dask cluster (``dask scheduler``, ``dask worker``), through ``distributed.Client.get_executor``;
* ``--scheduler local-cluster``: a ``distributed.LocalCluster`` of ``workers`` single-threaded
  worker processes on this machine.

A task gives the same rows bit for bit wherever it runs (:mod:`cpg.sweeps.tasks`). A task that forks
(the robot's trials start as forked copies of a settled PyBullet world) must not fork a
multi-threaded process (a Dask worker has an event loop and a thread pool; only the forking
thread survives in the child, with whatever locks the others held): where more than one
thread runs, :func:`run_task` runs it in a single-threaded helper interpreter of that worker
(``subprocess``, started once per worker; multiprocessing cannot start children from Dask's
daemonic workers), which then forks per trial.
"""

from __future__ import annotations

import concurrent.futures as cf
import logging
import multiprocessing
import os
import pickle
import subprocess
import sys
import threading
import time
from typing import Sequence

from .store import StoreError, TrialStore, json_ready

SCHEDULER_ENV = "DASK_SCHEDULER_ADDRESS"
LOCAL_CLUSTER = "local-cluster"
CONNECT_TIMEOUT_S = 5.0


def scheduler_spec(text: str | None) -> str | None:
    """None (local processes), "local-cluster" or "tcp://HOST:PORT", checked (one-line ValueError)."""
    if text is None or text == "":
        return None
    text = text.strip()
    if text == LOCAL_CLUSTER:
        return text
    rest = text[len("tcp://"):] if text.startswith("tcp://") else None
    host, _, port = (rest or "").rpartition(":")
    if rest is None or not host or not port.isdigit() or not 1 <= int(port) <= 65535:
        raise ValueError(f"scheduler {text!r}: allowed are tcp://HOST:PORT (port 1-65535) of a running dask "
                         f"scheduler, or {LOCAL_CLUSTER}")
    return text


class Executor:
    """Runs tasks in local processes, on a Dask cluster, or on a local Dask cluster (see the module).
    ``scheduler`` None takes ``DASK_SCHEDULER_ADDRESS`` if set. Use as a context manager."""

    def __init__(self, workers: int = 2, scheduler: str | None = None, connect_timeout_s: float = CONNECT_TIMEOUT_S,
                 niceness: int = 0):
        if int(workers) != workers or workers < 1:
            raise ValueError(f"workers {workers}: must be a whole number >= 1")
        self.niceness = int(niceness)
        """Local processes run this much nicer than this one (the dashboard's map worker
        yields to the physics thread and the browser)."""
        self.workers = int(workers)
        self.scheduler = scheduler_spec(scheduler if scheduler is not None else os.environ.get(SCHEDULER_ENV))
        self.connect_timeout_s = connect_timeout_s
        self._pool = self._client = self._cluster = None
        self._started: _RecordingSpawnContext | None = None
        self.threads = 1
        """numba threads per worker: a worker is one core (``--workers`` counts cores)."""

    def __enter__(self) -> "Executor":
        if self.scheduler is None:
            self._started = _RecordingSpawnContext()
            self._pool = cf.ProcessPoolExecutor(self.workers, mp_context=self._started,
                                                initializer=os.nice if self.niceness else None,
                                                initargs=(self.niceness,) if self.niceness else ())
            return self
        import dask
        import distributed

        if self.scheduler == LOCAL_CLUSTER:
            try:
                # No dashboard, so no use for the workers' statistical profiler: it samples every
                # thread's stack each 10 ms, and cost the arithmetic tasks of bench_executor.py 8-15 %
                # of their time in a worker (1.32-2.01 s against 1.18-1.31 s without it, measured).
                with dask.config.set({"distributed.worker.profile.enabled": False}):
                    self._cluster = distributed.LocalCluster(n_workers=self.workers, threads_per_worker=1,
                                                             processes=True, dashboard_address=None,
                                                             silence_logs=logging.ERROR)
            except (OSError, RuntimeError, TimeoutError) as exc:
                raise ValueError(f"scheduler {LOCAL_CLUSTER}: could not start {self.workers} workers "
                                 f"({type(exc).__name__}: {exc})") from None
            address = self._cluster.scheduler_address
        else:
            address = self.scheduler
        try:
            self._client = distributed.Client(address, timeout=self.connect_timeout_s, set_as_default=False)
        except (OSError, TimeoutError) as exc:
            self._close_cluster()
            raise ValueError(f"scheduler {address}: unreachable within {self.connect_timeout_s:g} s "
                             f"({type(exc).__name__}); allowed: the address of a running dask scheduler, "
                             f"{LOCAL_CLUSTER}, or none for local processes") from None
        try:
            self._client.wait_for_workers(1, timeout=self.connect_timeout_s)
        except (OSError, TimeoutError):
            self._client.close()
            self._close_cluster()
            raise ValueError(f"scheduler {address}: no worker joined within {self.connect_timeout_s:g} s; "
                             "start workers with: dask worker " + address) from None
        from .store import code_version

        here = code_version()
        other = {w: v for w, v in self._client.run(code_version).items() if v != here}
        if other:  # rows would carry this side's version: say so
            w, v = next(iter(other.items()))
            print(f"note: {len(other)} worker(s) run other code than this command ({w}: {v}; here: {here})",
                  file=sys.stderr)
        self._pool = self._client.get_executor(pure=False)
        return self

    def describe(self) -> str:
        if self._client is None:
            return f"{self.workers} local process(es)"
        n = len(self._client.scheduler_info().get("workers", {}))
        where = "local dask cluster" if self._cluster is not None else f"dask {self.scheduler}"
        return f"{where} ({n} workers)"

    def start_workers(self, imports: Sequence[str] = ("cpg.model.integrate",), forking: bool = False,
                      timeout_s: float = 120.0) -> int:
        """Start every worker now and import ``imports`` in each (with cpg.model.integrate, numpy, numba
        and the kernel's cached machine code: about 1 s a process here), instead of during the
        first tasks of a batch; with ``forking``, also the helper process where a multi-threaded
        worker (Dask's) runs forking tasks (:func:`run_isolated`), the imports done there too.
        Returns the number of workers. A benchmark separates this start-up from the batch's
        throughput with it; a batch does not need it."""
        args = (tuple(imports), bool(forking))
        if self._client is not None:
            futures = [self._client.submit(_worker_ready, *args, workers=[w], allow_other_workers=False, pure=False)
                       for w in self._client.scheduler_info()["workers"]]
            return len([f.result(timeout_s) for f in futures])  # one per worker (pids may repeat across hosts)
        # The pool starts a process per submit() while none is idle; a fast process may take
        # two of a round, so rounds go on until every process has answered.
        pids: set[int] = set()
        deadline = time.monotonic() + timeout_s
        while len(pids) < self.workers:
            if time.monotonic() > deadline:
                raise TimeoutError(f"{len(pids)} of {self.workers} workers started within {timeout_s:g} s")
            pids |= {f.result(timeout_s) for f in [self._pool.submit(_worker_ready, *args)
                                                   for _ in range(self.workers)]}
        return len(pids)

    def submit(self, task) -> cf.Future:
        """run_task(task) on a worker."""
        return self._pool.submit(run_task, task, self.threads)

    def _close_cluster(self) -> None:
        if self._cluster is not None:
            self._cluster.close()
            self._cluster = None

    def abort(self, timeout_s: float = 5.0) -> None:
        """Stop now, without waiting for running tasks: queued ones are cancelled and the local
        processes terminated (a Dask client is closed; the cluster's tasks are its own). The
        dashboard's map worker ends this way when the server stops mid-map."""
        if self._client is None and self._pool is not None:
            # ProcessPoolExecutor has no public way to stop running work before Python 3.14
            # (terminate_workers): the pool's context recorded every process it started. A
            # submit() in another thread may be starting a process now, under the pool's lock;
            # shutdown() takes that lock, so once it returns every process the pool will ever have
            # is in the record (an idle worker left running would keep the interpreter's exit
            # waiting for it).
            self._pool.shutdown(wait=False, cancel_futures=True)
            processes = self._started.processes()
            for process in processes:
                process.terminate()
            for process in processes:
                process.join(timeout_s)
            self._pool = None
        else:
            self.__exit__(None, None, None)

    def __exit__(self, *exc) -> None:
        if self._client is None and self._pool is None:
            return
        if self._client is None:
            if self._pool is not None:
                self._pool.shutdown(wait=exc[0] is None, cancel_futures=True)
        else:
            self._pool.shutdown(wait=False)
            self._client.close()
            self._close_cluster()


class _RecordingSpawnContext(multiprocessing.context.SpawnContext):
    """The "spawn" start method, recording every process it makes (for :meth:`Executor.abort`)."""

    def __init__(self):
        super().__init__()
        self._made: list = []
        self._lock = threading.Lock()

    def Process(self, *args, **kwargs):  # noqa: N802 (the multiprocessing name)
        process = super().Process(*args, **kwargs)
        with self._lock:
            self._made.append(process)
        return process

    def processes(self) -> list:
        """Every process made so far that has started (and not been reaped)."""
        with self._lock:
            return [p for p in self._made if p.pid is not None]


class _Imports:
    """A task of no trials that imports modules (the helper's share of :func:`_worker_ready`)."""

    keys: tuple[str, ...] = ()
    forks = True  # runs where this worker's forking tasks run

    def __init__(self, names: tuple[str, ...]):
        self.names = names

    def run(self) -> list[dict]:
        import importlib

        for name in self.names:
            importlib.import_module(name)
        return []


def _worker_ready(imports: tuple[str, ...], forking: bool = False) -> int:
    """Worker side of :meth:`Executor.start_workers`: import the modules (with ``forking``, also
    where this worker runs forking tasks), return this process's id."""
    task = _Imports(imports)
    if forking:
        run_task(task)
    task.run()
    return os.getpid()


def run_task(task, threads: int = 1) -> list[dict]:
    """Worker side: the task's rows. A forking task in a multi-threaded process goes to the
    worker's single-threaded helper interpreter (:func:`run_isolated`); for the others numba's thread
    count is set to ``threads`` (it does not change the numbers: trials are independent)."""
    if task.forks:  # no numba thread pool started here: the task forks this process
        return run_isolated(task) if threading.active_count() > 1 else task.run()
    import numba

    numba.set_num_threads(max(1, min(int(threads), numba.config.NUMBA_NUM_THREADS)))
    return task.run()


class _Helper:
    """A single-threaded Python process (this interpreter, this sys.path) that runs tasks sent to
    it, one at a time, and stays for the next (imports and caches are paid once per worker, as in
    a pool process). Tasks and rows travel as length-prefixed pickles over two pipes of their own
    (not stdout: Bullet writes to fd 1)."""

    def __init__(self):
        to_child_r, self._to_child = os.pipe()
        self._from_child, from_child_w = os.pipe()
        env = dict(os.environ, PYTHONPATH=os.pathsep.join(p for p in sys.path if p))
        code = f"from cpg.edge.executor import _helper_main; _helper_main({to_child_r}, {from_child_w})"
        self.proc = subprocess.Popen([sys.executable, "-c", code], pass_fds=(to_child_r, from_child_w), env=env,
                                     stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL)
        os.close(to_child_r)
        os.close(from_child_w)

    def alive(self) -> bool:
        return self.proc.poll() is None

    def run(self, task) -> list[dict]:
        try:
            _send(self._to_child, pickle.dumps(task))
            kind, value = pickle.loads(_receive(self._from_child))
        except (OSError, EOFError) as exc:
            self.proc.wait()  # its stderr went to the worker's
            raise RuntimeError(f"isolated task process ended (code {self.proc.returncode}): {exc}") from None
        if kind == "error":
            raise RuntimeError(value)
        return value


_helper: _Helper | None = None
_helper_lock = threading.Lock()


def run_isolated(task) -> list[dict]:
    """task.run() in this worker's single-threaded helper process (:class:`_Helper`, started on
    first use, restarted if it died), its rows returned."""
    global _helper
    with _helper_lock:
        if _helper is None or not _helper.alive():
            _helper = _Helper()
        return _helper.run(task)


def _send(fd: int, data: bytes) -> None:
    view = memoryview(len(data).to_bytes(8, "little") + data)
    while view:
        view = view[os.write(fd, view):]


def _receive(fd: int) -> bytes:
    def exactly(n: int) -> bytes:
        parts, left = [], n
        while left:
            chunk = os.read(fd, min(left, 1 << 20))
            if not chunk:
                raise EOFError("pipe closed")
            parts.append(chunk)
            left -= len(chunk)
        return b"".join(parts)

    return exactly(int.from_bytes(exactly(8), "little"))


def _helper_main(read_fd: int, write_fd: int) -> None:
    """The helper's loop: a task in, its rows (or its error) out, until the pipe closes."""
    while True:
        try:
            task = pickle.loads(_receive(read_fd))
        except EOFError:
            return
        try:
            reply = ("ok", task.run())
        except Exception as exc:  # noqa: BLE001 - reported to the worker
            reply = ("error", f"{type(exc).__name__}: {exc}")
        _send(write_fd, pickle.dumps(reply))


class BatchRunner:
    """The command lines' :data:`cpg.sweeps.tasks.Runner`: tasks whose trials are all in the store are
    not run again (their stored rows are returned); the others go through the executor, and
    each finished task's rows are appended to the store at once. A tqdm bar on stderr counts
    trials with the remaining time. With ``executor`` None only the store is read
    (``--from-store``): a missing trial is a StoreError naming how many lack, unless ``partial``
    (then each task gives the rows the store has, and :attr:`missing` counts the others).

    A task that raises on its worker (or whose worker died) gives ``task.failed_rows(message)``
    if it has that method (not stored, so ``--resume`` runs it again); otherwise the error is
    raised.
    """

    def __init__(self, executor: Executor | None, store: TrialStore | None = None, stored: dict | None = None,
                 desc: str = "trials", path: str | None = None, partial: bool = False):
        self.executor, self.store, self.desc, self.path = executor, store, desc, path
        self.partial = bool(partial) and executor is None
        self.missing = 0  # trials the store lacks (partial reading)
        self.stored = stored if stored is not None else (store.rows if store is not None else {})
        self.ran = 0  # trials run (not from the store)
        self._bar = None

    def __call__(self, tasks: Sequence) -> list[list[dict]]:
        from tqdm import tqdm

        out: list[list[dict] | None] = [None] * len(tasks)
        todo = []
        for i, task in enumerate(tasks):
            if all(k in self.stored for k in task.keys):
                out[i] = [_without_code(self.stored[k]) for k in task.keys]
            else:
                todo.append(i)
        if self.executor is None:
            if self.partial:
                for i in todo:
                    out[i] = [_without_code(self.stored[k]) for k in tasks[i].keys if k in self.stored]
                    self.missing += sum(k not in self.stored for k in tasks[i].keys)
                return out  # type: ignore[return-value]
            if todo:
                missing = sum(sum(k not in self.stored for k in tasks[i].keys) for i in todo)
                total = sum(len(t.keys) for t in tasks)
                raise StoreError(f"store {self.path!r}: lacks {missing} of the {total} trials of this batch; "
                                 f"finish it with --store {self.path} --resume")
            return out  # type: ignore[return-value]
        if self._bar is None:
            self._bar = tqdm(total=0, desc=self.desc, unit="trial", file=sys.stderr, dynamic_ncols=True)
        bar = self._bar
        bar.total += sum(len(t.keys) for t in tasks)
        bar.update(sum(len(tasks[i].keys) for i in range(len(tasks)) if out[i] is not None))
        futures = {self.executor.submit(tasks[i]): i for i in todo}
        try:
            for fut in cf.as_completed(futures):
                i = futures[fut]
                task = tasks[i]
                try:
                    rows = [json_ready(r) for r in fut.result()]
                except Exception as exc:  # noqa: BLE001 - a task's failure is the task's trials' failure
                    if not hasattr(task, "failed_rows"):
                        raise
                    out[i] = [json_ready(r) for r in task.failed_rows(f"{type(exc).__name__}: {exc}")]
                else:
                    if [r["key"] for r in rows] != list(task.keys):
                        raise RuntimeError(f"task returned rows of other keys than its trials ({task.keys[:1]} ...)")
                    if self.store is not None:
                        self.store.append(rows)
                    out[i] = rows
                    self.ran += len(rows)
                bar.update(len(task.keys))
        except BaseException:
            for fut in futures:
                fut.cancel()
            raise
        return out  # type: ignore[return-value]

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()


def _without_code(row: dict) -> dict:
    return {k: v for k, v in row.items() if k != "code"}
