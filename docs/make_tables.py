"""Markdown tables of docs/reproduction.md and docs/robots-reproduction.md from the committed data.

    python docs/make_tables.py --write     # rewrite every generated region of the two docs
    python docs/make_tables.py --check     # exit 1 naming the first region that differs
    python docs/make_tables.py --print NAME
    python docs/make_tables.py docs/table.json [--compare docs/table_paper_text.json]
        [--found another_table.json]       # the older form: print the network tables of a JSON

Each generated table sits in its doc between ``<!-- generated: make_tables.py NAME -->`` and
``<!-- end generated -->``; ``TABLES`` names, for every NAME, its doc and the function that makes it
from the committed files of docs/ (``table.json``, ``table_paper_text.json``, ``robots-table6.json``,
``robots-table6-paper-text.json``, the trial store ``robots-table6-500.jsonl``). Nothing is typed by
hand into those tables; ``tests/test_docs_tables.py`` fails when a doc's region differs from what
this script makes. Tables from runs that left no committed file are not generated (their docs say
so under them).
"""

from __future__ import annotations

import argparse
import json
import re
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from cpg.paper import GAIT_NAMES  # noqa: E402
from cpg.paper import PAPER_TRANSITIONS  # noqa: E402
from cpg.sweeps import VARIANT_TITLES  # noqa: E402


def _pct(x) -> str:
    return "-" if x is None else f"{100 * x:.1f}"


def _entries(table: dict) -> dict[tuple[str, str, str], dict]:
    return {(e["source"], e["target"], e["variant"]): e for e in table["entries"]}


def matrix(table: dict, variant: str) -> str:
    entries = _entries(table)
    lines = ["| from \\ to | " + " | ".join(GAIT_NAMES) + " |", "|---" * (len(GAIT_NAMES) + 1) + "|"]
    for s in GAIT_NAMES:
        cells = []
        for t in GAIT_NAMES:
            e = entries.get((s, t, variant))
            cells.append("\\" if e is None else f"{_pct(e['rate'])} / {_pct(e['late_rate'])}")
        lines.append(f"| {s} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def _outcomes(counts: dict | None) -> str:
    return ", ".join(f"{k} {v}" for k, v in (counts or {}).items())


def per_transition(table: dict, variants: list[str]) -> str:
    entries = _entries(table)
    letters = {"paper": "(a) paper", "switch": "(b) Switch", "found": "(c) found"}
    head = "| transition | paper's strategy | " + " | ".join(letters[v] for v in variants)
    lines = [head + " | settling in (a) | early outcomes of (a) | late outcomes of (a) |",
             "|---" * (len(variants) + 5) + "|"]
    for s in GAIT_NAMES:
        for t in GAIT_NAMES:
            if s == t:
                continue
            cells = []
            for v in variants:
                e = entries.get((s, t, v))
                cells.append("-" if e is None else f"{_pct(e['rate'])} / {_pct(e['late_rate'])}")
            a = entries.get((s, t, "paper"))
            lines.append(
                f"| {s} -> {t} | {PAPER_TRANSITIONS[(s, t)].kind.label} | " + " | ".join(cells)
                + f" | {a['n_settling'] if a else '-'} | {_outcomes(a and a['outcomes'])}"
                + f" | {_outcomes(a and a['late_outcomes'])} |"
            )
    return "\n".join(lines)


def found_windows(table: dict) -> str:
    entries = _entries(table)
    lines = ["| transition | strategy | paper window | found interval | its success fraction | window used in (c) | (c) early / late |",
             "|---|---|---|---|---|---|---|"]
    for key, w in table["settings"].get("found_windows", {}).items():
        s, t = key.split("->")
        paper = PAPER_TRANSITIONS[(s, t)]
        e = entries.get((s, t, "found"))
        if w is None:
            found = "none"
            frac = "-"
        else:
            found = f"[{w['low']:.3f}, {w['high']:.3f}]" + (" (wraps through 2 = 0)" if w["wraps"] else "")
            frac = f"{100 * w['success_fraction']:.0f} % of {w['n_samples']}"
        used = "-" if e is None or e["window"] is None else f"[{e['window'][0]:.3f}, {e['window'][1]:.3f}]"
        lines.append(
            f"| {s} -> {t} | {paper.kind.label} | [{paper.window[0]:.3f}, {paper.window[1]:.3f}] "
            f"| {found} | {frac} | {used} | {_pct(e and e['rate'])} / {_pct(e and e['late_rate'])} |"
        )
    return "\n".join(lines)


def compare_curves(tables: dict[str, dict]) -> str:
    names = list(tables)
    lines = ["| transition | strategy | " + " | ".join(f"(a) {n}: early / late" for n in names)
             + " | " + " | ".join(f"late outcomes, {n}" for n in names) + " |",
             "|---" * (2 + 2 * len(names)) + "|"]
    for (s, t), plan in PAPER_TRANSITIONS.items():
        if not plan.kind.pulses:
            continue
        rows = [_entries(tables[n]).get((s, t, "paper")) for n in names]
        lines.append(
            f"| {s} -> {t} | {plan.kind.label} | "
            + " | ".join("-" if e is None else f"{_pct(e['rate'])} / {_pct(e['late_rate'])}" for e in rows)
            + " | " + " | ".join("-" if e is None else _outcomes(e["late_outcomes"]) for e in rows) + " |"
        )
    return "\n".join(lines)


# --- the robot's Table 6 -------------------------------------------------------------------

def _pair(key: str) -> tuple[str, str]:
    s, t = key.split("->")
    return s, t


def _paper_percent() -> dict[tuple[str, str], float]:
    from robots.model.constants import PAPER_SUCCESS_PERCENT
    return dict(PAPER_SUCCESS_PERCENT)


def robot_matrix(table: dict) -> str:
    """Table 6 of a ``robots table --json``: early / late / paper (%), bold where late is 10 points or
    more from the paper's."""
    early, late, paper = table["early_percent"], table["late_percent"], _paper_percent()
    lines = ["| before \\ after | " + " | ".join(GAIT_NAMES) + " |", "|---" * (len(GAIT_NAMES) + 1) + "|"]
    for s in GAIT_NAMES:
        cells = []
        for t in GAIT_NAMES:
            key = f"{s}->{t}"
            if s == t or key not in late:
                cells.append("-")
                continue
            cell = f"{early[key]:.1f} / {late[key]:.1f} / {paper[(s, t)]:g}"
            cells.append(f"**{cell}**" if abs(late[key] - paper[(s, t)]) >= 10 else cell)
        lines.append(f"| {s} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def robot_pulse_curves(tables: dict[str, dict]) -> str:
    """Late success (%) of the seven pairs with a pulse, one column per pulse curve, and the paper's."""
    paper = _paper_percent()
    names = list(tables)
    lines = ["| pair | " + " | ".join(f"late %, {n}" for n in names) + " | paper |",
             "|---" * (len(names) + 2) + "|"]
    for (s, t), plan in PAPER_TRANSITIONS.items():
        if not plan.kind.pulses:
            continue
        key = f"{s}->{t}"
        lines.append(f"| {key} | " + " | ".join(f"{tables[n]['late_percent'][key]:.1f}" for n in names)
                     + f" | {paper[(s, t)]:g} |")
    return "\n".join(lines)


def read_trial_store(path: Path) -> tuple[dict, list[dict]]:
    """Header and rows of a JSON-lines trial store (a torn last line ignored, as cpg.edge.store does)."""
    lines = Path(path).read_text().splitlines()
    header = json.loads(lines[0])
    rows = []
    for n, line in enumerate(lines[1:]):
        try:
            rows.append(json.loads(line))
        except json.JSONDecodeError:
            if n != len(lines) - 2:
                raise
    return header, rows


def _store_pairs(header: dict, rows: list[dict]) -> list[tuple[str, str]]:
    pairs = [tuple(p) for p in header["params"]["pairs"]]
    return pairs or sorted({(r["source"], r["target"]) for r in rows})


def store_table(header: dict, rows: list[dict]) -> str:
    """Table 6 from a trial store: trials, early success (settling counted), late success, the paper's."""
    paper = _paper_percent()
    lines = ["| before -> after | trials | at 4 s, ours | at 10 s and no fall, ours | paper (Table 6) |",
             "|---|---|---|---|---|"]
    for s, t in _store_pairs(header, rows):
        mine = [r for r in rows if (r["source"], r["target"]) == (s, t)]
        n = len(mine)
        early = sum(r["early_gait"] == t and not r["fallen"] for r in mine)
        settling = sum(r["verdict"] == "settling" for r in mine)
        late = sum(r["verdict"] in ("success", "settling") for r in mine)
        early_cell = f"{100 * early / n:.1f}" + (f" ({settling} settling)" if settling else "")
        lines.append(f"| {s} -> {t} | {n} | {early_cell} | {100 * late / n:.1f} | {paper[(s, t)]:.1f} |")
    return "\n".join(lines)


def _and(items: list[str]) -> str:
    return items[0] if len(items) == 1 else ", ".join(items[:-1]) + " and " + items[-1]


def store_failures(header: dict, rows: list[dict]) -> str:
    """The failed trials of a store, by pair: command times and what happened."""
    lines = ["| pair | command time, s | what happened |", "|---|---|---|"]
    for s, t in _store_pairs(header, rows):
        failed = sorted((r for r in rows if (r["source"], r["target"]) == (s, t) and r["verdict"] == "failure"),
                        key=lambda r: r["command_time_s"])
        groups: dict[str, list[dict]] = {}
        for r in failed:
            groups.setdefault("fell" if r["fallen"] else f"{r['early_gait']}|{r['late_gait']}", []).append(r)
        for kind, rs in groups.items():
            times = ", ".join(f"{r['command_time_s']:.3f}" for r in rs)
            if kind == "fell":
                what = "fell at " + _and([f"{r['fall_time_s']:.2f} s" for r in rs])
            else:
                e, l = kind.split("|")
                what = (f"no fall; the hip neurons read {e} at both checks" if e == l
                        else f"no fall; the hip neurons read {e} at 4 s and {l} at 10 s")
            lines.append(f"| {s} -> {t} | {times} | {what} |")
    return "\n".join(lines)


def store_code_versions(header: dict, rows: list[dict]) -> str:
    """One line: how many rows each code version wrote (in the store's order), the dirty ones named."""
    counts: dict[str, int] = {}
    for r in rows:
        counts[r.get("code") or "unknown"] = counts.get(r.get("code") or "unknown", 0) + 1
    dirty = sum(n for c, n in counts.items() if c.endswith("-dirty"))
    text = (f"Rows by the code version that wrote them (`git describe`, in the store's order): "
            + ", ".join(f"{c} {n}" for c, n in counts.items()) + f"; {len(rows)} in all.")
    if dirty:
        text += (f" **{dirty} of the {len(rows)} rows were written by a tree with uncommitted changes**"
                 f" (a code ending in `-dirty`): what those changes were is not recorded, and these rows"
                 f" were not rerun.")
    return text


# --- the registry ----------------------------------------------------------------------------

DOCS = Path(__file__).resolve().parent
REPRODUCTION = "reproduction.md"
ROBOTS = "robots-reproduction.md"


def _json(docs: Path, name: str) -> dict:
    return json.loads((docs / name).read_text())


def _variants(table: dict) -> list[str]:
    return [v for v in ("paper", "switch", "found") if any(e["variant"] == v for e in table["entries"])]


def success_paper(docs: Path = DOCS) -> str:
    return matrix(_json(docs, "table.json"), "paper")


def success_switch(docs: Path = DOCS) -> str:
    return matrix(_json(docs, "table.json"), "switch")


def success_found(docs: Path = DOCS) -> str:
    return matrix(_json(docs, "table.json"), "found")


def success_per_transition(docs: Path = DOCS) -> str:
    table = _json(docs, "table.json")
    return per_transition(table, _variants(table))


def pulse_curves(docs: Path = DOCS) -> str:
    tables = [_json(docs, "table.json"), _json(docs, "table_paper_text.json")]
    return compare_curves({t["settings"]["pulse_curve"]: t for t in tables})


def windows_found(docs: Path = DOCS) -> str:
    return found_windows(_json(docs, "table.json"))


def table6_100(docs: Path = DOCS) -> str:
    return robot_matrix(_json(docs, "robots-table6.json"))


def table6_pulse_curves(docs: Path = DOCS) -> str:
    tables = [_json(docs, "robots-table6.json"), _json(docs, "robots-table6-paper-text.json")]
    return robot_pulse_curves({t["pulse_curve"]: t for t in tables})


def table6_500(docs: Path = DOCS) -> str:
    return store_table(*read_trial_store(docs / "robots-table6-500.jsonl"))


def table6_500_failures(docs: Path = DOCS) -> str:
    return store_failures(*read_trial_store(docs / "robots-table6-500.jsonl"))


def table6_500_versions(docs: Path = DOCS) -> str:
    return store_code_versions(*read_trial_store(docs / "robots-table6-500.jsonl"))


TABLES = {
    # name: (doc, function of the docs directory)
    "success_paper": (REPRODUCTION, success_paper),
    "success_switch": (REPRODUCTION, success_switch),
    "success_found": (REPRODUCTION, success_found),
    "success_per_transition": (REPRODUCTION, success_per_transition),
    "pulse_curves": (REPRODUCTION, pulse_curves),
    "windows_found": (REPRODUCTION, windows_found),
    "table6_100": (ROBOTS, table6_100),
    "table6_pulse_curves": (ROBOTS, table6_pulse_curves),
    "table6_500": (ROBOTS, table6_500),
    "table6_500_failures": (ROBOTS, table6_500_failures),
    "table6_500_versions": (ROBOTS, table6_500_versions),
}

_REGION = re.compile(r"(<!-- generated: make_tables\.py (?P<name>[\w-]+) -->\n)(?P<body>.*?)(\n<!-- end generated -->)",
                     re.S)


def regions(text: str) -> dict[str, str]:
    """name -> the text between a doc's markers (a name twice is an error)."""
    found: dict[str, str] = {}
    for m in _REGION.finditer(text):
        if m["name"] in found:
            raise ValueError(f"generated region {m['name']!r} appears twice")
        found[m["name"]] = m["body"]
    return found


def rewrite(text: str, made: dict[str, str]) -> str:
    """The doc with every region whose name is in ``made`` replaced by its made text."""
    return _REGION.sub(lambda m: m[1] + made.get(m["name"], m["body"]) + m[4], text)


def check(docs: Path = DOCS) -> list[str]:
    """Problems, first first: a region missing from its doc, unknown, or differing from what is made."""
    problems = []
    texts = {doc: (docs / doc).read_text() for doc in (REPRODUCTION, ROBOTS)}
    found = {doc: regions(text) for doc, text in texts.items()}
    for name, (doc, make) in TABLES.items():
        if name not in found[doc]:
            problems.append(f"{doc}: no generated region {name!r}")
        elif found[doc][name] != make(docs):
            problems.append(f"{doc}: table {name!r} differs from `make_tables.py --print {name}`")
    for doc, names in found.items():
        for name in names:
            if TABLES.get(name, (None,))[0] != doc:
                problems.append(f"{doc}: region {name!r} is not a table of make_tables.py for this doc")
    return problems


def write(docs: Path = DOCS) -> list[str]:
    """Rewrite the generated regions of both docs; the names of the regions that changed."""
    changed = []
    for doc in (REPRODUCTION, ROBOTS):
        path = docs / doc
        text = path.read_text()
        old = regions(text)
        made = {name: make(docs) for name, (d, make) in TABLES.items() if d == doc and name in old}
        changed += [name for name in made if made[name] != old[name]]
        new = rewrite(text, made)
        if new != text:
            path.write_text(new)
    return changed


def legacy_main(argv) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("table", help="JSON of `python -m cpg table` (the default pulse curve)")
    parser.add_argument("--compare", help="the same table with the other pulse curve")
    parser.add_argument("--found", help="a `--variants found` table (e.g. with --entry-margin) for (c)")
    args = parser.parse_args(argv)
    table = json.loads(Path(args.table).read_text())
    found = json.loads(Path(args.found).read_text()) if args.found else None
    st = table["settings"]
    print(f"<!-- {args.table}: pulse curve {st['pulse_curve']}, {st['n_trials']} command times, "
          f"checks {st['after_s']:g} s / {st['late_after_s']:g} s -->")
    variants = [v for v in ("paper", "switch", "found") if any(e["variant"] == v for e in table["entries"])]
    for v in variants:
        margin = f", entry margin {st['entry_margin']:g}" if v == "found" else ""
        print(f"\n**{VARIANT_TITLES[v]}{margin}** (early / late success, % of {st['n_trials']})\n")
        print(matrix(table, v))
    if found is not None:
        print(f"\n**{VARIANT_TITLES['found']}, entry margin {found['settings']['entry_margin']:g}** "
              f"(early / late success, %)\n")
        print(matrix(found, "found"))
    print()
    print(per_transition(table, variants))
    if "found" in variants or found is not None:
        print()
        print(found_windows(found if found is not None else table))
    if args.compare:
        other = json.loads(Path(args.compare).read_text())
        print()
        print(compare_curves({st["pulse_curve"]: table, other["settings"]["pulse_curve"]: other}))
    return 0


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    if not argv or argv[0] not in ("--write", "--check", "--print", "--list"):
        return legacy_main(argv)
    if argv[0] == "--list":
        for name, (doc, _) in TABLES.items():
            print(f"{name}\t{doc}")
        return 0
    if argv[0] == "--print":
        for name in argv[1:]:
            print(TABLES[name][1](DOCS))
        return 0
    if argv[0] == "--write":
        changed = write(DOCS)
        print("rewritten: " + (", ".join(changed) if changed else "nothing (every table current)"))
        problems = check(DOCS)
    else:
        problems = check(DOCS)
    if problems:
        print(problems[0], file=sys.stderr)
        return 1
    if argv[0] == "--check":
        print(f"{len(TABLES)} generated tables current")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
