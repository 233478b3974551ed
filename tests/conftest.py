"""Shared test helpers."""
import importlib
import os
import shutil
from pathlib import Path

import pytest

IN_CI = os.environ.get("CI", "").lower() in ("1", "true", "yes")


def require(module: str | None = None, executable: str | None = None):
    """Import a module or find an executable; skip locally, fail under CI=true."""
    missing = None
    if module is not None:
        try:
            return importlib.import_module(module)
        except ImportError as exc:
            missing = f"python module {module!r} ({exc})"
    if executable is not None:
        path = shutil.which(executable) or (executable if os.path.exists(executable) else None)
        if path:
            return path
        missing = f"executable {executable!r}"
    if IN_CI:
        pytest.fail(f"required tool missing under CI=true: {missing}")
    pytest.skip(f"missing {missing}")


# ---------------------------------------------------------------- dashboard fixtures

ROOT = Path(__file__).resolve().parent.parent
"""The repository root."""


@pytest.fixture(scope="module")
def urdf():
    from app.meshes import cached_urdf, load_urdf

    return load_urdf(cached_urdf())


@pytest.fixture(scope="module")
def server():
    import viser
    from app.server import free_port

    srv = viser.ViserServer(host="127.0.0.1", port=free_port(), verbose=False)
    yield srv
    srv.stop()


@pytest.fixture()
def loop():
    from app import commands as cmd
    from app.loop import SimulationLoop

    sim_loop = SimulationLoop(cmd.Settings(), cmd.Commands())
    yield sim_loop
    sim_loop.stop()
