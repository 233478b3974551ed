"""robots.ring.RingBuffer: the one bounded recording of the project."""

import copy
import pickle

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from robots.ring import RingBuffer


@settings(max_examples=50, deadline=None)
@given(st.integers(2, 40), st.lists(st.integers(0, 60), max_size=12))
def test_keeps_the_newest_rows_in_order_whatever_the_appends(capacity, sizes):
    buf = RingBuffer(("t_s", "v"), capacity)
    everything = np.empty((0, 2))
    k = 0
    for n in sizes:
        rows = np.column_stack([np.arange(k, k + n, dtype=float), -np.arange(k, k + n, dtype=float)])
        k += n
        buf.append(rows)
        everything = np.vstack([everything, rows])
        assert np.array_equal(buf.snapshot(), everything[-capacity:])
        assert len(buf) == min(capacity, len(everything))
    assert np.array_equal(buf.column("v"), everything[-capacity:, 1])


def test_last_selects_by_time_and_copies_keep_their_own_lock():
    buf = RingBuffer(("t_s", "v"), 100)
    buf.append(np.column_stack([np.arange(50) * 0.1, np.arange(50)]))
    assert buf.last(0.45)[:, 1].tolist() == [45, 46, 47, 48, 49]
    twin = copy.deepcopy(buf)
    twin.append((99.0, 1.0))
    assert len(buf) == 50 and len(twin) == 51  # independent
    assert np.array_equal(pickle.loads(pickle.dumps(buf)).snapshot(), buf.snapshot())
    with pytest.raises(ValueError, match="first column must be 't_s'"):
        RingBuffer(("v",), 10)
