"""The command line, run as users run it: ``python -m cpg ...`` in a subprocess."""

import json
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

from cpg.paper.constants import initial_state
from cpg.paper.strategies import PAPER_TRANSITIONS
from cpg.edge.cli import main
from cpg.edge.files import CSV_HEADER, read_csv


def cpg(*args, cwd=None, timeout=300):
    return subprocess.run(
        [sys.executable, "-m", "cpg", *map(str, args)], capture_output=True, text=True, cwd=cwd, timeout=timeout
    )


def ok(proc):
    assert proc.returncode == 0, proc.stderr
    assert "Traceback" not in proc.stderr
    return proc.stdout


def test_simulate_writes_the_csv_format(tmp_path):
    out = tmp_path / "run.csv"
    ok(cpg("simulate", "--gait", "walk", "--duration", "0.5", "--dt", "1e-4", "--out", out))
    lines = out.read_text().splitlines()
    assert lines[0] == CSV_HEADER == "t,x1,x2,x3,x4,x5,x6,x7,x8"
    data = np.loadtxt(out, delimiter=",", skiprows=1)
    assert data.shape == (5001, 9)  # t = 0 plus one row per step
    np.testing.assert_array_equal(data[0, 1:], initial_state()[0])
    assert data[0, 0] == 0.0
    np.testing.assert_allclose(np.diff(data[:, 0]), 1e-4, rtol=1e-6)
    t, x = read_csv(str(out))
    assert t.size == 5001 and x.shape == (5001, 8)


def test_simulate_then_classify_bound(tmp_path):
    out = tmp_path / "bound.csv"
    text = ok(cpg("simulate", "--gait", "bound", "--duration", "3", "--out", out))
    assert "bound" in text
    js = tmp_path / "c.json"
    text = ok(cpg("classify", out, "--json", js))
    assert text.startswith("bound:")
    reading = json.loads(js.read_text())
    assert reading["label"] == "bound" and reading["period_s"] == pytest.approx(0.2130, rel=5e-3)


def test_transition_walk_to_trot_json(tmp_path):
    out, js = tmp_path / "run.csv", tmp_path / "result.json"
    ok(cpg("transition", "--from", "walk", "--to", "trot", "--command-time", "1.0", "--duration", "3",
           "--dt", "1e-4", "--out", out, "--json", js))
    result = json.loads(js.read_text())
    for key in ("strategy", "command_time", "execution_time", "outcome"):
        assert key in result
    assert result["strategy"] == "wait_switch"
    lo, hi = PAPER_TRANSITIONS[("walk", "trot")].window
    assert result["command_time"] == 1.0 and result["execution_time"] >= 1.0
    assert lo <= result["F_at_execution"] <= hi
    t, x = read_csv(str(out))
    assert t[0] == 0.0 and t[-1] == pytest.approx(3.0) and t.size == 30001


def test_transition_other_strategy_and_literal_clock(tmp_path):
    js = tmp_path / "r.json"
    ok(cpg("transition", "--from", "pronk", "--to", "walk", "--strategy", "switch", "--command-time", "0.5",
           "--duration", "1.5", "--dt", "5e-4", "--literal-clock", "--json", js))
    result = json.loads(js.read_text())
    assert result["strategy"] == "switch" and result["execution_time"] == pytest.approx(0.5)
    assert result["clock_restart"] is False and result["pulse"] is None


def test_table_small_run(tmp_path):
    js = tmp_path / "table.json"
    text = ok(cpg("table", "--trials", "2", "--variants", "paper", "--settle", "2", "--after", "2.5",
                  "--dt", "5e-4", "--json", js))
    assert "paper's claim" in text and "(a) paper's strategy" in text
    data = json.loads(js.read_text())
    assert len(data["entries"]) == 20
    assert all(e["n_trials"] == 2 for e in data["entries"])


def test_windows_walk_to_trot(tmp_path):
    js = tmp_path / "w.json"
    text = ok(cpg("windows", "--from", "walk", "--to", "trot", "--trials", "60", "--settle", "5", "--after", "3",
                  "--json", js))
    assert "F in [" in text and "paper's strategy wait_switch" in text
    data = json.loads(js.read_text())
    assert data["strategy"] == "switch" and len(data["trials"]) == 60
    assert any(not iv["wraps"] and iv["low"] < 1.70 and iv["high"] > 1.52 for iv in data["intervals"])


def test_symmetry_trot():
    text = ok(cpg("symmetry", "--gait", "trot", "--dt", "5e-4"))
    assert "D2(k, omega^2)" in text and "Z4(omega)" in text


def test_gamma_sweep_command(tmp_path):
    js = tmp_path / "g.json"
    text = ok(cpg("gamma-sweep", "--gammas", "-0.6", "-0.53", "--duration", "16", "--analyse", "4", "--json", js))
    assert "paper: phase 0.25-0.62" in text
    rows = json.loads(js.read_text())["rows"]
    assert [r["gamma"] for r in rows] == [-0.6, -0.53]
    assert rows[0]["stable"] and not rows[1]["stable"]


BAD = [
    (["simulate", "--gait", "gallop", "--out", "x.csv"], "gallop"),
    (["simulate", "--dt", "0", "--out", "x.csv"], "dt = 0"),
    (["simulate", "--dt=-1e-4", "--out", "x.csv"], "dt = -1e-4"),
    (["simulate", "--dt", "2e-3", "--out", "x.csv"], "(0, 0.001]"),
    (["simulate", "--dt", "nan", "--out", "x.csv"], "nan"),
    (["simulate", "--duration", "nan", "--out", "x.csv"], "nan"),
    (["simulate", "--duration", "-2", "--out", "x.csv"], "-2"),
    (["simulate", "--duration", "-1", "--out", "x.csv"], "-1: must be > 0"),
    (["simulate", "--duration", "abc", "--out", "x.csv"], "abc"),
    (["simulate", "--duration", "1e-5", "--dt", "1e-3", "--out", "x.csv"], "duration = 1e-05 s: must be at least one step"),
    (["simulate", "--duration", "1e12", "--out", "x.csv"], "do not fit in memory"),
    (["transition", "--from", "walk", "--to", "trot", "--strategy", "fly"], "fly"),
    (["transition", "--from", "walk", "--to", "trot", "--command-time", "5", "--duration", "3"], "command time = 5.0"),
    (["transition", "--from", "walk", "--to", "trot", "--command-time", "nan"], "nan"),
    (["transition", "--from", "walk", "--to", "walk"], "walk"),
    (["transition", "--from", "walk", "--to", "bound", "--strategy", "wait_switch", "--duration", "2"], "window"),
    (["transition", "--from", "walk", "--to", "trot", "--window", "1.9", "1.2", "--duration", "2"], "window"),
    (["transition", "--from", "walk", "--to", "trot", "--window", "nan", "1.6"], "nan"),
    (["transition", "--from", "walk", "--to", "trot", "--neurons", "1", "3"], "--neurons 1 3: allowed only with --pulse"),
    (["transition", "--from", "pronk", "--to", "walk", "--pulse", "2", "0.1", "0.1", "0.1", "--neurons", "7"], "(7,)"),
    (["windows", "--from", "bound", "--to", "trot", "--trials", "0"], "0"),
    (["table", "--trials", "-5"], "-5"),
    (["gamma-sweep", "--gammas", "5"], "gamma = 5.0"),
    (["classify", "missing.csv"], "missing.csv"),
    (["classify", "bad.csv"], "bad.csv"),
    (["classify", "short.csv"], "short.csv"),
    (["symmetry", "--gait", "amble"], "amble"),
    (["perturb", "--seeds=-3:2"], "each >= 0"),
    (["perturb", "--seeds", "a,b"], "seeds 'a,b'"),
    (["perturb", "--end", "10"], "end = 10.0 s: must be >= 18.0 s"),
    (["perturb", "--noise-interval", "1e-5"], "noise interval = 1e-05 s: allowed range is [dt = 0.0001 s, inf)"),
    (["fly"], "fly"),
]


@pytest.fixture
def bad_files(tmp_path, monkeypatch):
    (tmp_path / "bad.csv").write_text("time,a,b\n1,2,3\n")
    (tmp_path / "short.csv").write_text(CSV_HEADER + "\n0,1,2,3\n")
    monkeypatch.chdir(tmp_path)
    return tmp_path


def assert_one_line_exit_2(args, code, out, err, needle):
    assert code == 2, (args, err)
    assert "Traceback" not in err, (args, err)
    lines = err.strip().splitlines()
    assert len(lines) == 1, (args, err)
    assert needle in lines[0], (args, lines[0])
    assert out == "", (args, out)


@pytest.mark.parametrize("args, needle", BAD, ids=[" ".join(a) for a, _ in BAD])
def test_bad_input_one_line_exit_2_no_traceback(bad_files, capsys, args, needle):
    """cli.main in this process (the code ``python -m cpg`` runs; a subprocess each costs ~1 s)."""
    try:
        code = main(args)
    except SystemExit as exc:  # argparse's usage errors
        code = exc.code
    out, err = capsys.readouterr()
    assert_one_line_exit_2(args, code, out, err, needle)


def test_bad_input_in_a_real_process(bad_files):
    """One usage error, one library error and one file error through ``python -m cpg``."""
    cases = [c for c in BAD if c[1] in ("gallop", "command time = 5.0", "missing.csv")]
    assert len(cases) == 3
    with ThreadPoolExecutor(max_workers=3) as pool:
        procs = list(pool.map(lambda a: cpg(*a[0], cwd=bad_files), cases))
    for (args, needle), proc in zip(cases, procs):
        assert_one_line_exit_2(args, proc.returncode, proc.stdout, proc.stderr, needle)


def test_one_spelling_of_a_pair_in_every_command_line():
    from cpg.edge.argtypes import parse_pair

    assert parse_pair("bound:trot") == ("bound", "trot") == parse_pair("bound->trot")
    for bad in ("walk:walk", "bound:gallop", "bound", "a:b:c"):
        with pytest.raises(ValueError, match=f"transition pair {bad!r}: allowed are FROM:TO"):
            parse_pair(bad)
    for argv in (["-m", "cpg", "table", "--pairs", "walk:walk"], ["-m", "robots", "table", "--pairs", "walk:walk"]):
        out = subprocess.run([sys.executable, *argv], capture_output=True, text=True, timeout=120)
        assert out.returncode == 2 and "transition pair 'walk:walk'" in out.stderr
        assert "Traceback" not in out.stderr and out.stderr.count("\n") == 1


LIST_FLAGS = [  # (command line, argv before the list, flag, items, parsed)
    ("cpg", ["table"], "--pairs", ["walk:trot", "bound:trot"], [("walk", "trot"), ("bound", "trot")]),
    ("cpg", ["table"], "--variants", ["paper", "found"], ["paper", "found"]),
    ("cpg", ["study", "--grid", "gamma=-1:0:3"], "--pairs", ["bound:trot", "walk:pace"],
     [("bound", "trot"), ("walk", "pace")]),
    ("cpg", ["gamma-sweep"], "--gammas", ["-0.6", "-0.53"], [-0.6, -0.53]),
    ("cpg", ["perturb"], "--gaits", ["bound", "pace"], ["bound", "pace"]),
    ("cpg", ["perturb"], "--seeds", ["3", "4"], [3, 4]),
    ("cpg", ["transition", "--from", "pronk", "--to", "walk"], "--neurons", ["1", "3"], [1, 3]),
    ("robots", ["table"], "--pairs", ["bound:trot", "walk:pace"], [("bound", "trot"), ("walk", "pace")]),
    ("robots", ["study", "--grid", "R_P=1.2:2:2"], "--pairs", ["bound:trot", "walk:pace"],
     [("bound", "trot"), ("walk", "pace")]),
    ("robots", ["speeds"], "--mappings", ["linear", "fitted"], ["linear", "fitted"]),
]


@pytest.mark.parametrize("tool, before, flag, items, parsed", LIST_FLAGS,
                         ids=[f"{t}-{b[0]}-{f}" for t, b, f, _, _ in LIST_FLAGS])
def test_every_list_flag_takes_both_forms(tool, before, flag, items, parsed):
    """One convention for both command lines: values apart (documented) or one comma list, or both."""
    from cpg.edge.cli import build_parser as cpg_parser
    from robots.experiments.cli import build_parser as robots_parser

    parser = cpg_parser() if tool == "cpg" else robots_parser()
    dest = flag.lstrip("-").replace("-", "_")
    apart = getattr(parser.parse_args([*before, flag, *items]), dest)
    commas = getattr(parser.parse_args([*before, f"{flag}={','.join(items)}"]), dest)  # = for a leading minus
    assert apart == commas == parsed
    if len(items) > 1:
        mixed = getattr(parser.parse_args([*before, flag, items[0], ",".join(items[1:])]), dest)
        assert mixed == parsed
