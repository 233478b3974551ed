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
