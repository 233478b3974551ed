"""A study's summary (cpg.sweeps.study_results, issue 10) against what ``cpg study`` prints, and the
store parsed from bytes (cpg.edge.store.parse_store): a real small study through the real command
line function (cpg.edge.cli.main, its executor and store), a few trials with short checks."""

from __future__ import annotations

import json

import pytest

SMALL_STUDY = ["study", "--pairs", "walk:trot", "--grid", "gamma=-1,-0.5", "--trials", "6", "--settle", "3",
               "--after", "4", "--late", "5", "--dt", "0.001", "--workers", "1"]
"""Measured: walk -> trot at gamma = -1 succeeds at all 6 command times (an interval of F(x1)),
at gamma = -0.5 at one; about 5 s on 2 cores. A trial at every command (the default), so the
store holds every row (a refined study: test_a_refined_study_store_refines_again)."""


def small_study(path, capsys=None) -> str:
    """Run SMALL_STUDY into the store ``path``; what it printed (with ``capsys``)."""
    from cpg.edge.cli import main

    assert main([*SMALL_STUDY, "--store", str(path)]) == 0
    return capsys.readouterr().out if capsys is not None else ""


@pytest.fixture(scope="module")
def study_store(tmp_path_factory):
    path = tmp_path_factory.mktemp("study") / "study.jsonl"
    small_study(path)
    return path


def _printed_rows(out: str) -> list[list[str]]:
    lines = out.strip().splitlines()
    head = next(k for k, line in enumerate(lines) if line.startswith("pair "))
    return [line.split(None, 5) for line in lines[head + 1:]]


def test_the_summary_of_a_store_is_what_cpg_study_printed(tmp_path, capsys):
    from cpg.edge.store import read_store
    from cpg.sweeps.study_results import stored_study

    path = tmp_path / "s.jsonl"
    printed = _printed_rows(small_study(path, capsys))
    header, rows, _ = read_store(str(path))
    points = stored_study(header, rows, path.name)
    assert len(points) == len(printed) == 2
    for p, (pair, label, early, late, settling, interval) in zip(points, printed):
        assert (pair, label) == ("walk->trot", p.label) and p.pair == ("walk", "trot")
        assert float(early) == pytest.approx(100 * p.rates["early_rate"], abs=0.05)
        assert float(late) == pytest.approx(100 * p.rates["late_rate"], abs=0.05)
        assert int(settling) == p.rates["verdicts"].get("settling", 0)
        assert p.rates["n_trials"] == p.n_planned == p.outcome_map.n_trials == 6
        if p.best is None:
            assert interval == "-"
        else:
            lo, hi = (float(v) for v in interval.split("]")[0].strip("[").split(","))
            assert (lo, hi) == pytest.approx((p.best.low, p.best.high), abs=5e-4)
            assert p.best in p.intervals and p.outcome_map.success[p.best.contains(p.outcome_map.f_at_command)].any()
    assert [p.label for p in points] == ["gamma=-1.0", "gamma=-0.5"]
    assert points[0].best is not None  # measured: every command time succeeds at gamma = -1
    # --from-store prints the same table from the same summary
    from cpg.edge.cli import main

    assert main(["study", "--from-store", str(path)]) == 0
    assert _printed_rows(capsys.readouterr().out) == printed


def test_a_store_missing_trials_gives_the_points_with_the_rows_it_has(study_store, tmp_path):
    from cpg.edge.store import parse_store
    from cpg.sweeps.study_results import stored_study

    lines = study_store.read_bytes().splitlines(keepends=True)
    cut = tmp_path / "cut.jsonl"
    cut.write_bytes(b"".join(lines[:-2]) + lines[-2][:20])  # two rows fewer, the last one torn
    header, rows, _ = parse_store(cut.read_bytes(), cut.name)
    assert len(rows) == 12 - 2
    full = stored_study(*parse_store(study_store.read_bytes(), "full")[:2], "full")
    points = stored_study(header, rows, cut.name)
    assert [p.rates["n_trials"] for p in points] == [6, 4] and all(p.n_planned == 6 for p in points)
    assert points[0].rates == full[0].rates and points[0].best == full[0].best


def test_a_file_that_is_not_a_study_store_is_refused_in_one_line(study_store, tmp_path):
    from cpg.edge.store import StoreError, parse_store, read_store
    from cpg.sweeps.study_results import stored_study

    for data in (b"hello", b"", b"\xff\xfe not text", json.dumps({"store": "other"}).encode() + b"\n", b"[" * 100_000):
        with pytest.raises(StoreError) as raised:
            parse_store(data, "x.jsonl")
        assert str(raised.value) == "file 'x.jsonl': not a trial store (its first line is not a cpg8-trials header)"
    bad = tmp_path / "bad.jsonl"
    bad.write_bytes(b"hello\n")
    with pytest.raises(StoreError, match=f"file {str(bad)!r}: not a trial store"):  # one implementation
        read_store(str(bad))
    header, rows, _ = parse_store(study_store.read_bytes(), "s.jsonl")
    refused = {
        "cpg table": ("command", "cpg table", "store 's.jsonl': made by 'cpg table'; allowed are stores of cpg study"),
        "a gait": ("pairs", [["walk", "gallop"]], "target gait 'gallop': allowed are"),
        "the size": ("grid", ["gamma=-1:1:1000", "alpha=-1:1:1000"], "allowed are at most 20000 trials"),
        "trials": ("trials", "6", "trials '6': must be a whole number >= 1"),
    }
    for what, (name, value, words) in refused.items():
        other = {**header, "params": {**header["params"], name: value}}
        with pytest.raises(ValueError) as raised:
            stored_study(other, rows, "s.jsonl", max_trials=20_000)
        text = str(raised.value)
        assert words in text and "\n" not in text and "s.jsonl" in text, (what, text)
    without = {**header, "params": {k: v for k, v in header["params"].items() if k != "grid"}}
    with pytest.raises(ValueError, match="store 's.jsonl', its parameters: no parameter 'grid'"):
        stored_study(without, rows, "s.jsonl")
    for line2, words in ((b'{"key": [1]}\n', "line 2: not a trial row"), (b'"text"\n', "line 2: not a trial row")):
        data = study_store.read_bytes().split(b"\n", 1)[0] + b"\n" + line2 + b"{}\n"
        with pytest.raises(StoreError, match=words):
            parse_store(data, "s.jsonl")


def test_a_refined_study_store_refines_again(study_store, tmp_path, capsys):
    """With --refine the store keeps only the trials the refinement ran; its summary, refined
    again from them, is what cpg study printed, and every command's outcomes are the full
    study's where the full map has no run of outcomes shorter than the stride."""
    from cpg.edge.cli import main
    from cpg.edge.store import read_store
    from cpg.sweeps.outcome_maps import REFINE_STRIDE
    from cpg.sweeps.study_results import stored_study

    path = tmp_path / "refined.jsonl"
    assert main([*SMALL_STUDY, "--refine", str(REFINE_STRIDE), "--store", str(path)]) == 0
    printed = _printed_rows(capsys.readouterr().out)
    header, rows, _ = read_store(str(path))
    assert header["params"]["refine"] == REFINE_STRIDE and len(rows) < 12
    points = stored_study(header, rows, path.name)
    full = stored_study(*read_store(str(study_store))[:2], "full")
    assert [p.rates["n_trials"] for p in points] == [6, 6]
    for p, (pair, label, early, late, _settling, _interval) in zip(points, printed):
        assert float(early) == pytest.approx(100 * p.rates["early_rate"], abs=0.05)
        assert float(late) == pytest.approx(100 * p.rates["late_rate"], abs=0.05)
    for p, f in zip(points, full):
        a = list(zip(p.outcome_map.outcome, p.outcome_map.late_outcome))
        b = list(zip(f.outcome_map.outcome, f.outcome_map.late_outcome))
        runs, start = [], 0
        for i in range(1, len(b) + 1):
            if i == len(b) or b[i] != b[start]:
                runs.append(i - start)
                start = i
        if min(runs) >= REFINE_STRIDE:
            assert a == b
        assert a[0] == b[0] and a[-1] == b[-1]  # computed by the coarse pass
