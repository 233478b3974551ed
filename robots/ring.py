"""One bounded ring buffer of float rows, for every recording that must not grow: the robot's
metrics, the neuron trace, the fitted mapping's rhythm window, the dashboard's recordings."""

from __future__ import annotations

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

    def column(self, name: str) -> np.ndarray:
        """One column of all stored rows, oldest first (a copy)."""
        return self.snapshot()[:, self.columns.index(name)]

    # A copy (robots.sim.simulation snapshots deep-copy their recorders) gets a lock of its own.
    def __getstate__(self) -> dict:
        state = self.__dict__.copy()
        del state["_lock"]
        return state

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)
        self._lock = threading.Lock()
