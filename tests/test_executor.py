"""The execution layer and the store (issue 10), with real parts: the command lines as
subprocesses, a real Dask scheduler and two real workers on 127.0.0.1 (free ports, killed at
the end), real PyBullet. Small batches: 4 pairs x 6 command times, short checks."""

import json
import os
import re
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

from conftest import ROOT, require

PAIRS = ["walk:pace", "bound:trot", "trot:walk", "pronk:bound"]  # the four strategies
CPG_TABLE = ["-m", "cpg", "table", "--trials", "6", "--pairs", *PAIRS, "--settle", "3", "--after", "2", "--late", "3"]
ROBOT_TABLE = ["-m", "robots", "table", "--trials", "6", "--pairs", ",".join(PAIRS), "--mapping", "fitted",
               "--after", "0.5", "--late", "1.0"]
ENV = dict(os.environ, PYTHONPATH=str(ROOT))
PROGRESS_ENV = dict(ENV, TQDM_MININTERVAL="0", TQDM_MINITERS="1")
"""The batch's progress bar (tqdm, on stderr) redrawn at every update: each finished task shows."""
TASK_TRIALS = {"cpg": 6, "robots": 3}
"""Trials a task holds in the resume test: the network's maps run in tasks of up to 100 command
times (one task a map of 6), the robot table with --chunk 3 (each source's 6 trials in two)."""


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _cli(*args, check=True, timeout=600, env=ENV):
    proc = subprocess.run([sys.executable, *args], cwd=ROOT, env=env, capture_output=True, text=True, timeout=timeout)
    if check and proc.returncode != 0:
        raise AssertionError(f"{args} exit {proc.returncode}: {proc.stderr[-2000:]}")
    return proc


def _rows(path) -> dict:
    from cpg.edge.store import read_store

    header, rows, _ = read_store(str(path))
    return {k: {n: v for n, v in r.items() if n != "code"} for k, r in rows.items()}


def _progress(stderr: str, total: int) -> list[int]:
    """Trials done as the progress bar showed them, each time it moved (its bar of ``total``)."""
    shown = [int(done) for done, of in re.findall(r"\| *(\d+)/(\d+) \[", stderr) if int(of) == total]
    return [n for k, n in enumerate(shown) if k == 0 or n != shown[k - 1]]


def _one_line_error(proc, *words):
    lines = proc.stderr.strip().splitlines()
    assert proc.returncode == 2 and len(lines) == 1, (proc.returncode, proc.stderr[-1500:])
    assert "Traceback" not in proc.stderr and all(w in lines[0] for w in words), lines[0]


@pytest.fixture(scope="module")
def dask_scheduler():
    """A dask scheduler and two single-threaded dask workers (with nannies, as deployed)."""
    require("distributed")
    dask = require(executable=str(Path(sys.executable).parent / "dask"))
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    procs = [subprocess.Popen([dask, "scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"],
                              cwd=ROOT, env=ENV, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                              start_new_session=True)]
    try:
        for _ in range(2):
            procs.append(subprocess.Popen([dask, "worker", address, "--nthreads", "1", "--host", "127.0.0.1",
                                           "--no-dashboard"], cwd=ROOT, env=ENV, stdout=subprocess.DEVNULL,
                                          stderr=subprocess.DEVNULL, start_new_session=True))
        import distributed

        with distributed.Client(address, timeout=60) as client:
            client.wait_for_workers(2, timeout=120)
        yield address
    finally:
        for proc in reversed(procs):
            try:
                os.killpg(proc.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
            proc.wait()


@pytest.fixture(scope="module")
def local_runs(tmp_path_factory):
    """The network and the robot table run uninterrupted in local processes, into stores."""
    require("robots.engine.pybullet")
    d = tmp_path_factory.mktemp("local")
    out = {}
    for name, cmd in (("cpg", CPG_TABLE), ("robots", ROBOT_TABLE)):
        store = d / f"{name}.jsonl"
        proc = _cli(*cmd, "--workers", "2", "--store", str(store))
        out[name] = (store, proc.stdout)
    return out


@pytest.mark.parametrize("name", ["cpg", "robots"])
def test_dask_cluster_gives_the_local_rows_bit_for_bit(name, local_runs, dask_scheduler, tmp_path):
    store, _ = local_runs[name]
    cmd = CPG_TABLE if name == "cpg" else ROBOT_TABLE
    remote = tmp_path / "remote.jsonl"
    _cli(*cmd, "--scheduler", dask_scheduler, "--store", str(remote))
    local_rows, remote_rows = _rows(store), _rows(remote)
    assert len(local_rows) >= 24 and remote_rows == local_rows
    if name == "robots":  # every trial was commanded (10 + 1/3 s lies between physics steps)
        assert all(r["switch_time_s"] is not None and r["switch_time_s"] >= r["command_time_s"]
                   for r in local_rows.values())
        assert {round(r["command_time_s"], 4) for r in local_rows.values()} >= {10.3333, 10.8333}
        # Each row records the input as resolved, as the store's header does (a Switch trial too).
        from cpg.edge.store import read_store

        header, _, _ = read_store(str(store))
        assert header["params"]["pulse_curve"] == "authors"
        assert {r["pulse_curve"] for r in local_rows.values()} == {"authors"}


@pytest.mark.parametrize("name", ["cpg", "robots"])
def test_sigkill_then_resume_gives_the_uninterrupted_rows(name, local_runs, tmp_path):
    store, stdout = local_runs[name]
    cmd = CPG_TABLE if name == "cpg" else [*ROBOT_TABLE, "--chunk", "3"]  # rows of other chunks: the same
    killed = tmp_path / "killed.jsonl"
    proc = subprocess.Popen([sys.executable, *cmd, "--workers", "2", "--store", str(killed)], cwd=ROOT, env=ENV,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    deadline = time.monotonic() + 300
    whole = TASK_TRIALS[name]
    while time.monotonic() < deadline and proc.poll() is None:
        if killed.exists() and killed.read_bytes().count(b"\n") >= 2 + whole:  # header, a whole task and a row
            break
        time.sleep(0.02)
    assert proc.poll() is None, "the run ended before it could be killed"
    os.killpg(proc.pid, signal.SIGKILL)  # the command and its worker processes
    proc.wait()
    partial = _rows(killed)
    full = _rows(store)
    assert whole + 1 <= len(partial) < len(full)
    assert all(full[k] == row for k, row in partial.items())
    # The rows of a task are appended together, one task after the other: the first rows of
    # the store are whole tasks, a killed task's rows at most the last few.
    stored_tasks = len(partial) // whole * whole  # the trials of the tasks the store holds whole
    if name == "cpg":  # a task: one map, its keys "variant|source->target|command time"
        prefixes = [k.rsplit("|", 1)[0] for k in partial]
        assert all(len(set(prefixes[i:i + whole])) == 1 for i in range(0, stored_tasks, whole)), prefixes
    with open(killed, "ab") as fh:  # as if the crash had torn the row being written
        fh.write(b'{"key":"torn|row","sour')
    if name == "robots":  # the store so far: a table of what it has, or one line naming what lacks
        so_far = _cli("-m", "robots", "table", "--from-store", str(killed), "--partial").stdout
        assert f"partial: {len(partial)} of {len(full)} trials in the store; per pair " in so_far
        assert sum(int(part.rsplit(" ", 1)[1]) for part in so_far.split("per pair ")[1].splitlines()[0].split(", ")) \
            == len(partial)
        _one_line_error(_cli("-m", "robots", "table", "--from-store", str(killed), check=False),
                        f"lacks {len(full) - len(partial)} of the {len(full)} trials")
    resumed = _cli(*cmd, "--workers", "2", "--store", str(killed), "--resume", env=PROGRESS_ENV)
    assert _rows(killed) == full
    # The resumed run appended exactly the missing trials, after the stored ones (the torn line cut off) ...
    lines = killed.read_bytes().split(b"\n")
    assert lines[-1] == b"" and len(lines) == 2 + len(full)
    keys = [json.loads(line)["key"] for line in lines[1:-1]]
    assert keys[:len(partial)] == list(partial) and sorted(keys[len(partial):]) == sorted(set(full) - set(partial))
    # ... and ran only the tasks the store lacked a trial of: its progress starts at the stored
    # whole tasks' trials (read, not run) and moves a task at a time to the end.
    done = _progress(resumed.stderr, len(full))
    assert done and done[0] == stored_tasks > 0 and done[-1] == len(full), (stored_tasks, done, resumed.stderr[-1500:])
    assert all(b - a == whole for a, b in zip(done, done[1:])), done
    print(f"\n{name}: killed with {len(partial)} of {len(full)} trials stored; resumed, ran {done[-1] - done[0]}")
    if name == "cpg":  # the same table, and the same again from the store alone
        assert resumed.stdout == stdout
        assert _cli("-m", "cpg", "table", "--from-store", str(killed)).stdout == stdout


def test_a_store_of_other_parameters_is_refused(local_runs):
    store, _ = local_runs["cpg"]
    before = store.read_bytes()
    proc = _cli(*CPG_TABLE[:4], "5", *CPG_TABLE[5:], "--store", str(store), "--resume", check=False)
    _one_line_error(proc, "other parameters", "trials 6 there, 5 here")
    proc = _cli(*CPG_TABLE, "--store", str(store), check=False)  # without --resume: not overwritten
    _one_line_error(proc, "exists", "--resume")
    store_r, _ = local_runs["robots"]
    proc = _cli(*ROBOT_TABLE, "--mapping", "linear", "--store", str(store_r), "--resume", check=False)
    _one_line_error(proc, "other parameters", "mapping")
    assert store.read_bytes() == before


def test_bad_input_is_one_line_and_exit_2(tmp_path):
    require("distributed")
    port = _free_port()  # nothing listens there
    proc = _cli(*CPG_TABLE, "--scheduler", f"tcp://127.0.0.1:{port}", check=False)
    _one_line_error(proc, f"tcp://127.0.0.1:{port}", "unreachable")
    proc = _cli(*ROBOT_TABLE, "--scheduler", "127.0.0.1:8786", check=False)
    _one_line_error(proc, "'127.0.0.1:8786'", "tcp://HOST:PORT")
    text = tmp_path / "notes.txt"
    text.write_text("not a store\n")
    for cmd in (["-m", "cpg", "table"], ["-m", "robots", "table"]):
        _one_line_error(_cli(*cmd, "--from-store", str(text), check=False), "not a trial store")
    _one_line_error(_cli(*CPG_TABLE, "--resume", check=False), "--resume", "--store")
    _one_line_error(_cli(*ROBOT_TABLE, "--partial", check=False), "--partial", "needs --from-store FILE")
    for grid, words in (("mapping=spline", ("mapping='spline'", "fitted")), ("R_P=2", ("R_P", "has no pulse")),
                        ("gamma=-0.5", ("'gamma=-0.5'", "NAME=LO:HI:N"))):
        _one_line_error(_cli("-m", "robots", "study", "--pairs", "trot:walk", "--grid", grid, check=False), *words)
    store = tmp_path / "s.jsonl"
    store.write_text(json.dumps({"store": "cpg8-trials", "format": 1, "params": {"command": "cpg table"}}) + "\n")
    _one_line_error(_cli("-m", "robots", "table", "--from-store", str(store), check=False), "another command")


def test_the_store_reads_back_bit_for_bit_and_ignores_a_torn_line(tmp_path):
    from cpg.edge.store import StoreError, TrialStore, read_store

    path = tmp_path / "s.jsonl"
    rows = [{"key": "a", "x": 0.1 + 0.2, "y": float("nan"), "z": [1e-300, -0.0]}, {"key": "b", "x": 1 / 3}]
    with TrialStore(str(path), {"n": 2}) as store:
        store.append(rows)
        store.append(rows[:1])  # already there: not written twice
    path.write_bytes(path.read_bytes() + b'{"key":"c","x":0.')
    header, back, good = read_store(str(path))
    assert header["params"] == {"n": 2} and list(back) == ["a", "b"] and good < path.stat().st_size
    assert back["a"]["x"] == 0.1 + 0.2 and back["a"]["y"] is None and back["b"]["x"] == 1 / 3
    assert str(back["a"]["z"][1]) == "-0.0"
    with TrialStore(str(path), {"n": 2}, resume=True) as store:  # cuts the torn line off, appends after
        assert path.stat().st_size == good
        store.append([{"key": "c", "x": 2.0}])
    assert list(read_store(str(path))[1]) == ["a", "b", "c"]
    lines = path.read_bytes().split(b"\n")
    path.write_bytes(b"\n".join([lines[0], b"garbage", *lines[1:]]))
    with pytest.raises(StoreError, match="line 2: not a trial row"):
        read_store(str(path))


def test_study_at_the_paper_coupling_gives_the_table_rows_and_bad_grids_are_refused(tmp_path):
    common = ["--trials", "6", "--settle", "3", "--after", "2", "--late", "3", "--workers", "1"]
    study, table = tmp_path / "study.jsonl", tmp_path / "table.jsonl"
    out = _cli("-m", "cpg", "study", "--pairs", "walk:pace", "--grid", "gamma=-0.6,-0.3", *common,
               "--store", str(study), "--json", str(tmp_path / "study.json")).stdout
    _cli("-m", "cpg", "table", "--pairs", "walk:pace", "--variants", "paper", *common, "--store", str(table))
    strip = ("key", "label", "couplings")
    at_paper = {r["command_time_s"]: {k: v for k, v in r.items() if k not in strip}
                for r in _rows(study).values() if r["label"] == "gamma=-0.6"}
    paper = {r["command_time_s"]: {k: v for k, v in r.items() if k not in strip} for r in _rows(table).values()}
    assert len(at_paper) == 6 and at_paper == paper
    assert {r["couplings"]["gamma"] for r in _rows(study).values()} == {-0.6, -0.3}
    points = json.loads((tmp_path / "study.json").read_text())["points"]
    assert [p["label"] for p in points] == ["gamma=-0.6", "gamma=-0.3"] and len(points[0]["map"]["trials"]) == 6
    assert _cli("-m", "cpg", "study", "--from-store", str(study)).stdout == out.replace(
        f"wrote {tmp_path / 'study.json'}\n", "")
    for grid, words in (("gamma=-1:0", ("'gamma=-1:0'", "NAME=LO:HI:N")), ("gamma=-3:0:4", ("gamma = -3", "[-2, 2]")),
                        ("speed=1", ("'speed=1'", "alpha")), ("window=1.5-0.5", ("window '1.5-0.5'", "LO <= HI")),
                        ("R_P=2", ("R_P", "has no pulse"))):
        proc = _cli("-m", "cpg", "study", "--pairs", "walk:trot" if grid == "R_P=2" else "bound:trot",
                    "--grid", grid, check=False)
        _one_line_error(proc, *words)



class _ReportImported:
    """A task (cpg.sweeps.tasks.Task) whose row says which process ran it and whether ``module`` was
    imported there before the task arrived."""

    forks = False

    def __init__(self, module: str, i: int):
        self.module, self.keys = module, (f"imported|{i}",)

    def run(self):
        return [{"key": self.keys[0], "pid": os.getpid(), "imported": self.module in sys.modules}]


def test_start_workers_starts_every_pool_worker_with_the_imports_done():
    """Executor.start_workers (the benchmark's start-up, apart from the batch): both processes of
    the pool run and have imported the module before the first task arrives."""
    from cpg.edge.executor import Executor

    with Executor(2) as ex:
        assert ex.start_workers(("cpg.sweeps.outcome_maps",)) == 2
        rows = [f.result(60)[0] for f in [ex.submit(_ReportImported("cpg.sweeps.outcome_maps", i)) for i in range(40)]]
    assert len({r["pid"] for r in rows}) == 2 and all(r["imported"] for r in rows)


def test_start_workers_on_a_dask_cluster_counts_its_workers(dask_scheduler):
    from cpg.edge.executor import Executor
    from cpg.sweeps.outcome_maps import MapGrid, map_plan, map_tasks
    from cpg.transitions.runner import TransitionRun

    plan, times = map_plan("walk", "trot", None, MapGrid(2, settle_s=3.0))
    task = map_tasks(plan, times, TransitionRun(after_s=2.0), 3.0, 2)[0]
    with Executor(2, dask_scheduler) as ex:
        assert ex.start_workers(("cpg.sweeps.outcome_maps",), forking=True) == 2  # each worker's helper process too
        assert ex.submit(task).result(120) == task.run()


class _ReportProfiler:
    """A task whose row says whether Dask's statistical profiler is on where it runs."""

    forks = False
    keys = ("profiler|0",)

    def run(self):
        import dask

        return [{"key": self.keys[0], "profile": dask.config.get("distributed.worker.profile.enabled")}]


def test_local_cluster_gives_the_local_rows_and_runs_without_the_profiler(local_runs, tmp_path):
    """--scheduler local-cluster: a distributed.LocalCluster of its own, the same rows bit for bit
    as local processes; its workers start without Dask's profiler (it has no dashboard)."""
    from cpg.edge.executor import Executor

    store, _ = local_runs["cpg"]
    cluster = tmp_path / "cluster.jsonl"
    _cli(*CPG_TABLE, "--scheduler", "local-cluster", "--workers", "2", "--store", str(cluster))
    assert len(_rows(store)) >= 24 and _rows(cluster) == _rows(store)
    with Executor(1, "local-cluster") as ex:
        assert "local dask cluster (1 workers)" in ex.describe()
        assert ex.submit(_ReportProfiler()).result(60) == [{"key": "profiler|0", "profile": False}]
