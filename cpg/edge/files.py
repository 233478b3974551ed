"""The files of ``python -m cpg``: traces as CSV (t, x1..x8) and results as JSON.

The only file I/O of :mod:`cpg`; the numerics take and return arrays.
"""

from __future__ import annotations

import json
import math

import numpy as np

from .argtypes import InputError

CSV_HEADER = "t," + ",".join(f"x{i}" for i in range(1, 9))


def write_json(path: str | None, data: dict) -> None:
    """Write ``data`` as indented JSON to ``path`` (nothing without a path); NaN and inf become null."""
    if path:
        with open(path, "w") as fh:
            json.dump(data, fh, indent=2, default=_json_default)
            fh.write("\n")


def _json_default(value):
    if isinstance(value, (np.floating, float)):
        v = float(value)
        return None if not math.isfinite(v) else v
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, np.bool_):
        return bool(value)
    if isinstance(value, np.ndarray):
        return value.tolist()
    raise TypeError(f"not JSON serialisable: {type(value).__name__}")


def write_csv(path: str, t_s: np.ndarray, x: np.ndarray) -> None:
    """Write a trace as CSV: header t,x1,...,x8, one row per sample."""
    data = np.column_stack([t_s, x])
    np.savetxt(path, data, delimiter=",", header=CSV_HEADER, comments="", fmt="%.10g")


def read_csv(path: str) -> tuple[np.ndarray, np.ndarray]:
    """Read a trace written by ``simulate`` or ``transition``. Raises InputError if it is not one."""
    what = f"file {path!r}: not a CSV with header {CSV_HEADER} and numeric rows"
    try:
        with open(path) as fh:
            header = fh.readline().strip()
            if header.replace(" ", "") != CSV_HEADER:
                raise InputError(f"{what} (header is {header[:60]!r})")
            data = np.loadtxt(fh, delimiter=",", ndmin=2)
    except FileNotFoundError:
        raise InputError(f"file {path!r}: does not exist") from None
    except IsADirectoryError:
        raise InputError(f"file {path!r}: is a directory, need a CSV file") from None
    except UnicodeDecodeError:
        raise InputError(f"{what} (binary content)") from None
    except ValueError as exc:
        if isinstance(exc, InputError):
            raise
        raise InputError(f"{what} ({str(exc).splitlines()[0][:80]})") from None
    if data.shape[1] != 9 or data.shape[0] < 2:
        raise InputError(f"{what} (found {data.shape[0]} rows of {data.shape[1]} columns; need >= 2 rows of 9)")
    if not np.all(np.isfinite(data)):
        raise InputError(f"{what} (contains NaN or infinite values)")
    t = data[:, 0]
    if not np.all(np.diff(t) > 0):
        raise InputError(f"{what} (t must increase strictly)")
    return t, data[:, 1:]
