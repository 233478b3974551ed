"""Bounded recordings of the run (memory stays flat) and their CSV export."""

from __future__ import annotations

import io
import threading

import numpy as np


class RingBuffer:
    """Fixed-capacity table of float rows; the oldest rows are overwritten. Thread-safe.

    Column 0 is the time in seconds; :meth:`last` selects by it.
    """

    def __init__(self, columns: tuple[str, ...], capacity: int):
        if capacity < 2:
            raise ValueError(f"capacity = {capacity}: allowed range is >= 2")
        if not columns or columns[0] != "t_s":
            raise ValueError(f"columns {columns!r}: the first column must be 't_s'")
        self.columns = tuple(columns)
        self.capacity = int(capacity)
        self._data = np.full((self.capacity, len(columns)), np.nan)
        self._next = 0
        self._count = 0
        self._lock = threading.Lock()

    def __len__(self) -> int:
        return self._count

    def append(self, rows) -> None:
        rows = np.atleast_2d(np.asarray(rows, dtype=float))
        if rows.shape[1] != len(self.columns):
            raise ValueError(f"rows of {rows.shape[1]} columns; this buffer has {len(self.columns)}")
        if rows.shape[0] > self.capacity:
            rows = rows[-self.capacity:]
        with self._lock:
            n = rows.shape[0]
            end = self._next + n
            if end <= self.capacity:
                self._data[self._next:end] = rows
            else:
                first = self.capacity - self._next
                self._data[self._next:] = rows[:first]
                self._data[: n - first] = rows[first:]
            self._next = end % self.capacity
            self._count = min(self.capacity, self._count + n)

    def snapshot(self) -> np.ndarray:
        """All stored rows, oldest first (a copy)."""
        with self._lock:
            if self._count < self.capacity:
                return self._data[: self._count].copy()
            return np.concatenate([self._data[self._next:], self._data[: self._next]])

    def tail(self, n: int) -> np.ndarray:
        """The newest n rows (fewer if fewer are stored), oldest first (a copy)."""
        with self._lock:
            n = min(int(n), self._count)
            index = (self._next - n + np.arange(n)) % self.capacity
            return self._data[index]

    def last(self, span_s: float) -> np.ndarray:
        """Rows whose time lies within span_s of the newest row (copies only a tail)."""
        n = 256
        while True:
            data = self.tail(n)
            if len(data) == 0:
                return data
            if len(data) < n or data[0, 0] < data[-1, 0] - span_s:
                return data[data[:, 0] >= data[-1, 0] - span_s]
            n *= 4

    def newest_t(self) -> float | None:
        """Time of the newest row (None when empty): a cheap "anything new?" check."""
        with self._lock:
            if self._count == 0:
                return None
            return float(self._data[(self._next - 1) % self.capacity, 0])

    def clear(self) -> None:
        with self._lock:
            self._next = 0
            self._count = 0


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
