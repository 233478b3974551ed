"""The house's layering, checked by import-linter against the contracts in pyproject.toml.

The contracts: cpg imports neither robots nor app, robots never imports app; cpg's and
robots' subpackages in their layers (the batch edge on top of cpg, the numerical
subpackages pure); only robots.engine.pybullet imports pybullet; app's page and simulation
rooms apart, over the view, over the protocol; no import circles at any depth; a private
module imported only inside its own package.
"""

from __future__ import annotations

import subprocess
import sys
import tomllib
from pathlib import Path

from conftest import ROOT, require

CONTRACT_TYPES = {"layers", "forbidden", "acyclic_siblings", "private_modules"}


def lint_imports() -> subprocess.CompletedProcess:
    require("importlinter")
    tool = Path(sys.executable).with_name("lint-imports")
    return subprocess.run([str(tool), "--no-cache"], cwd=ROOT, capture_output=True, text=True, timeout=300)


def test_the_contracts_hold():
    out = lint_imports()
    broken = [line for line in out.stdout.splitlines() if line.rstrip().endswith("BROKEN")]
    assert out.returncode == 0, f"import-linter: {len(broken)} broken\n{out.stdout[-4000:]}{out.stderr[-2000:]}"
    assert "BROKEN" not in out.stdout and " KEPT" in out.stdout


def test_every_contract_is_checked():
    """Each contract of pyproject.toml is one import-linter ran and kept (none misspelt away)."""
    config = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["importlinter"]
    contracts = config["contracts"]
    assert {c["type"] for c in contracts} == CONTRACT_TYPES
    assert set(config["root_packages"]) == {"cpg", "robots", "app"}
    out = lint_imports()
    kept = out.stdout.count("KEPT")
    assert kept == len(contracts), out.stdout[-3000:]


def test_a_broken_layer_is_reported(tmp_path):
    """The tool sees this tree's imports: a contract that the tree breaks (cpg above app) fails."""
    config = tmp_path / "broken.toml"
    config.write_text('[tool.importlinter]\nroot_packages = ["cpg", "app"]\n\n'
                      '[[tool.importlinter.contracts]]\nname = "upside down"\ntype = "layers"\n'
                      'layers = ["cpg", "app"]\n')
    require("importlinter")
    tool = Path(sys.executable).with_name("lint-imports")
    out = subprocess.run([str(tool), "--no-cache", str(config)], cwd=ROOT, capture_output=True,
                         text=True, timeout=300)
    assert out.returncode != 0 and "upside down BROKEN" in " ".join(out.stdout.split())
    assert "app." in out.stdout and "-> cpg" in out.stdout  # names an import of app that reaches cpg


ADAPTER = "app/view/viser_adapter.py"
"""The one module that may use viser's private names (tests/test_app_viser_adapter.py checks them)."""
PUBLIC_UNDERSCORE = {"_asdict", "_replace", "_fields", "_make", "_exit"}
"""Names with a leading underscore that are public API (namedtuples; os._exit after a fork)."""


def _private_reaches(path: Path) -> list[str]:
    """Each place in ``path`` that reaches a private name of another object or package: an
    attribute ``x._name`` (x not self or cls), an import of a ``_module`` outside this project,
    or an imported ``_name`` from another module."""
    import ast

    found = []
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Attribute) and node.attr.startswith("_") and not node.attr.startswith("__"):
            if node.attr not in PUBLIC_UNDERSCORE and not (isinstance(node.value, ast.Name)
                                                           and node.value.id in ("self", "cls")):
                found.append(f"{path.relative_to(ROOT)}:{node.lineno}: .{node.attr}")
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            parts = node.module.split(".")
            if parts[0] not in ("cpg", "robots", "app") and any(p.startswith("_") and not p.startswith("__")
                                                                  for p in parts):
                found.append(f"{path.relative_to(ROOT)}:{node.lineno}: from {node.module}")
            found += [f"{path.relative_to(ROOT)}:{node.lineno}: import {a.name} from {node.module}"
                      for a in node.names if a.name.startswith("_") and not a.name.startswith("__")
                      and a.name != "_kernel"]
        elif isinstance(node, ast.ImportFrom) and node.level > 0:
            found += [f"{path.relative_to(ROOT)}:{node.lineno}: import {a.name}" for a in node.names
                      if a.name.startswith("_") and not a.name.startswith("__") and a.name not in ("_kernel", "_quiet")]
    return found


def test_no_private_names_across_the_house():
    """No module of cpg, robots or app reaches another's private names, nor viser's: only the
    adapter does (a private module, ``_kernel``, is imported by its own package only: the
    private_modules contract above)."""
    reaches = [hit for package in ("cpg", "robots", "app") for path in sorted((ROOT / package).rglob("*.py"))
               if path.relative_to(ROOT).as_posix() != ADAPTER for hit in _private_reaches(path)]
    assert reaches == []
    assert _private_reaches(ROOT / ADAPTER), "the adapter reaches viser's private names (else it has no use)"


def _is_package(module: str) -> bool:
    return (ROOT / module.replace(".", "/") / "__init__.py").exists()


def test_other_packages_import_through_the_faces():
    """robots/, app/, examples/ and bench/ import cpg through its faces (the subpackages'
    ``__init__``), never from a module inside a subpackage; app/, examples/ and bench/ do so for
    robots, and examples/ and bench/ for app. Top-level modules (``robots.ring``, ``app.server``)
    are their own faces."""
    import ast

    users = {"cpg": ("robots", "app", "examples", "bench"), "robots": ("app", "examples", "bench"),
             "app": ("examples", "bench")}
    deep = []
    for package, dirs in users.items():
        for d in dirs:
            for path in sorted((ROOT / d).rglob("*.py")):
                for node in ast.walk(ast.parse(path.read_text())):
                    if isinstance(node, ast.ImportFrom) and node.level == 0 and node.module \
                            and node.module.split(".")[0] == package and node.module.count(".") >= 2 \
                            and not _is_package(node.module):
                        deep.append(f"{path.relative_to(ROOT)}:{node.lineno}: from {node.module}")
    assert deep == []
