"""Shared test helpers."""
import importlib
import os
import shutil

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
