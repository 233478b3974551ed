"""The docs' tables are what docs/make_tables.py makes of the committed files (issue 24, item 3).

No network, no simulation: the generator reads docs/*.json and the trial store only.
"""

from __future__ import annotations

import importlib.util
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
DOCS = ROOT / "docs"


def _load():
    spec = importlib.util.spec_from_file_location("docs_make_tables", DOCS / "make_tables.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


mt = _load()


@pytest.mark.parametrize("name", list(mt.TABLES))
def test_each_generated_region_is_what_the_script_makes(name):
    doc, make = mt.TABLES[name]
    found = mt.regions((DOCS / doc).read_text())
    assert name in found, f"{doc} has no region <!-- generated: make_tables.py {name} -->"
    assert found[name] == make(DOCS), (
        f"{doc}: table {name!r} differs from the committed data; run `python docs/make_tables.py --write`")


def test_check_finds_nothing_and_no_unknown_region():
    assert mt.check(DOCS) == []


def test_check_names_a_changed_cell(tmp_path):
    for f in DOCS.iterdir():
        if f.suffix in (".md", ".json", ".jsonl"):
            shutil.copy(f, tmp_path / f.name)
    doc = tmp_path / "robots-reproduction.md"
    text = doc.read_text()
    row = "| pronk -> bound | 500 | 99.6 | 99.6 | 71.8 |"
    assert text.count(row) == 1
    doc.write_text(text.replace(row, "| pronk -> bound | 500 | 99.6 | 99.8 | 71.8 |"))
    problems = mt.check(tmp_path)
    assert problems and "table6_500" in problems[0]
    assert mt.write(tmp_path) == ["table6_500"]
    assert mt.check(tmp_path) == []
    assert doc.read_text() == text


def test_dirty_rows_are_counted_in_the_note():
    header, rows = mt.read_trial_store(DOCS / "robots-table6-500.jsonl")
    dirty = sum(str(r.get("code", "")).endswith("-dirty") for r in rows)
    assert dirty > 0
    assert f"**{dirty} of the {len(rows)} rows were written by a tree with uncommitted changes**" \
        in mt.table6_500_versions(DOCS)


def test_cli_check_exits_zero():
    r = subprocess.run([sys.executable, str(DOCS / "make_tables.py"), "--check"], cwd=ROOT,
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
