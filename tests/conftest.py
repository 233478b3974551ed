"""Shared test helpers."""
import importlib
import os
import shutil
import time
from pathlib import Path

import pytest

IN_CI = os.environ.get("CI", "").lower() in ("1", "true", "yes")


def pytest_sessionstart(session):
    """Compile the network's kernel (numba; cached in cpg/__pycache__) before the first test,
    every entry point once (about 30 s of one core in a fresh clone, under 1 s once cached).
    Left to the tests, the first to need an entry point compiles it wherever it runs: in a
    fresh clone the live map's worker process compiled the batch kernel at its low priority
    beside a software-rendered page: test_dashboard_in_chromium and
    test_successful_intervals_follow_the_sliders took 121 s from a cold cache, 84 s with this
    (its compile included)."""
    import numpy as np

    from cpg.model import _kernel
    from cpg.model.integrate import simulate
    from cpg.model.network import gait_params
    from cpg.model.stream import Stepper

    simulate(gait_params("walk"), 0.01)  # one trial: the serial kernel
    simulate(gait_params("walk", n_trials=2), 0.01)  # a batch: the parallel one
    Stepper("walk").steps_until_window((0.0, 0.1), 10)  # the Wait strategies' search
    _kernel.logistic_loop(np.zeros(8), np.empty(8))  # the benchmark's bound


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


def wait_until(predicate, timeout_s: float, what: str, poll_s: float = 0.1):
    """The first truthy value of ``predicate()``, polled every ``poll_s``; AssertionError naming
    ``what`` after ``timeout_s`` (a loaded machine: waits are generous, never tight sleeps)."""
    deadline = time.time() + timeout_s
    while time.time() < deadline:
        value = predicate()
        if value:
            return value
        time.sleep(poll_s)
    raise AssertionError(f"timed out after {timeout_s} s waiting for {what}")


# ---------------------------------------------------------------- dashboard fixtures

ROOT = Path(__file__).resolve().parent.parent
"""The repository root."""


@pytest.fixture(scope="module")
def urdf():
    from app.view.meshes import cached_urdf, load_urdf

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
    from app.protocol import commands as cmd
    from app.protocol.settings import Settings
    from app.simulation.loop import SimulationLoop

    sim_loop = SimulationLoop(Settings(), cmd.Commands())
    yield sim_loop
    sim_loop.stop()
