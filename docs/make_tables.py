"""Markdown tables for docs/reproduction.md from the JSON of ``python -m cpg table``.

    python docs/make_tables.py docs/table.json [--compare docs/table_paper_text.json]
        [--found another_table.json]

Prints the 5x5 matrices (early / late success, %), the per-transition table, the found
windows and, with ``--compare``, the pulse pairs under both Power Pair curves. Nothing is
typed by hand into the report's tables.
"""

from __future__ import annotations

import argparse
import json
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


def main(argv=None) -> int:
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


if __name__ == "__main__":
    raise SystemExit(main())
