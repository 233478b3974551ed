"""Bounded recordings of the run (memory stays flat) and their CSV export."""

from __future__ import annotations

import io

import numpy as np


TIME_COLUMNS = ("t_s",)
"""Columns written as times (fixed point, microseconds) by :func:`to_csv`."""


def to_csv(columns: tuple[str, ...], rows: np.ndarray) -> str:
    out = io.StringIO()
    out.write(",".join(columns) + "\n")
    # Times to the microsecond at any run length; the rest to 6 significant digits.
    fmt = ["%.6f" if name in TIME_COLUMNS else "%.6g" for name in columns]
    np.savetxt(out, rows, delimiter=",", fmt=fmt)
    return out.getvalue()


def merge_on_time(network_rows: np.ndarray, robot_rows: np.ndarray) -> np.ndarray:
    """Each network row joined with the robot row of the latest time <= its time (NaN if none)."""
    if len(network_rows) == 0:
        return np.zeros((0, network_rows.shape[1] + max(robot_rows.shape[1] - 1, 0)))
    extra = robot_rows.shape[1] - 1
    joined = np.full((len(network_rows), extra), np.nan)
    if len(robot_rows):
        index = np.searchsorted(robot_rows[:, 0], network_rows[:, 0], side="right") - 1
        ok = index >= 0
        joined[ok] = robot_rows[index[ok], 1:]
    return np.concatenate([network_rows, joined], axis=1)


def from_csv(text: str) -> tuple[tuple[str, ...], np.ndarray]:
    """Inverse of :func:`to_csv` (for the export round trip)."""
    lines = text.splitlines()
    columns = tuple(lines[0].split(","))
    if len(lines) == 1:
        return columns, np.zeros((0, len(columns)))
    rows = np.loadtxt(io.StringIO("\n".join(lines[1:])), delimiter=",", ndmin=2)
    return columns, rows
