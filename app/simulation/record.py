"""Simulation thread (writes; the publisher thread reads the ring buffers): bounded recordings of the run (memory stays flat) and their CSV export."""

from __future__ import annotations

import collections
import io
import math
from typing import TYPE_CHECKING

import numpy as np

from cpg.paper import LEG_OF_PAIR
from robots.model import roll_pitch_yaw_xyzw
from robots.ring import RingBuffer

from ..protocol import commands as cmd
from ..protocol.checks import number

if TYPE_CHECKING:  # types only: the recording reads a simulation, it does not build one
    from robots.sim import Go1Simulation
    from robots.sim import RobotState

ROBOT_EVERY_S = 0.01
"""A robot row per loop chunk (app.simulation.loop.CHUNK_S)."""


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

NETWORK_COLUMNS = ("t_s",) + tuple(f"x{i}" for i in range(1, 9)) + ("F_x1",)
ROBOT_COLUMNS = (
    ("t_s", "base_x_m", "base_y_m", "base_z_m", "roll_rad", "pitch_rad", "yaw_rad", "forward_speed_m_per_s")
    + tuple(f"foot_{leg}_{a}_m" for leg in LEG_OF_PAIR for a in "xyz")
    + tuple(f"contact_{leg}" for leg in LEG_OF_PAIR)
)
"""Feet and contacts by the paper's leg names, in the order of neuron pairs (1,5)..(4,8)."""
EVENT_KINDS = ("command", "execution", "perturbation", "reflex")
"""Marks of the CSV export: 1 in the row of the first sample at or after the event, else 0."""
MAX_EVENTS = 1000
SPEED_WINDOW_S = 0.5
"""The readout's forward speed is the mean over this much simulated time."""
NETWORK_RATE_HZ = 500.0
NETWORK_CAPACITY = int(120 * NETWORK_RATE_HZ)
ROBOT_CAPACITY = int(120 / ROBOT_EVERY_S)


class RunRecording:
    """The run's recordings, bounded: neuron rows (t, x1..x8, F(x1)) at NETWORK_RATE_HZ and
    robot rows (base, attitude, speed, feet, contacts) one per loop chunk; the run before the
    last reset is kept for export. Written by the physics thread only."""

    def __init__(self):
        self.network_rows = RingBuffer(NETWORK_COLUMNS, NETWORK_CAPACITY)
        self.robot_rows = RingBuffer(ROBOT_COLUMNS, ROBOT_CAPACITY)
        self._events: collections.deque = collections.deque(maxlen=MAX_EVENTS)
        """(kind in EVENT_KINDS, t_s) of this run: the simulation thread's own, never read elsewhere."""
        self.events: tuple[tuple[str, float], ...] = ()
        """The same, handed over: a tuple replaced whole by the simulation thread after each change,
        so the publisher thread (and a test) reads a value no thread mutates (issue 26, defect 4:
        a deque iterated on one thread while another appends raises "deque mutated during iteration")."""
        self.previous_run: tuple[np.ndarray, np.ndarray, list] | None = None  # rows and events before the last reset
        self._last_net_t = -math.inf

    def start_over(self) -> None:
        """A reset: the rows so far become the previous run (if any), the buffers empty."""
        if len(self.network_rows) > 1:
            self.previous_run = (self.network_rows.snapshot(), self.robot_rows.snapshot(), list(self._events))
        self._events.clear()
        self.events = ()
        self.network_rows.clear()
        self.robot_rows.clear()
        self._last_net_t = -math.inf

    def record_network(self, sim: Go1Simulation) -> None:
        """Append the neuron samples (physics rate, decimated to NETWORK_RATE_HZ) since the last call."""
        t, x, f = sim.neuron_trace()  # F(x1) exact, from the network's vector field
        new = t > self._last_net_t + 1e-12
        if np.any(new):
            t, x, f = t[new], x[new], f[new]
            keep = max(1, int(round(1.0 / (NETWORK_RATE_HZ * sim.physics_dt_s))))
            if np.isfinite(self._last_net_t):
                phase = np.round(t / sim.physics_dt_s).astype(np.int64) % keep == 0
            else:
                phase = np.ones(len(t), bool)
            rows = np.column_stack([t, x, f])[phase]
            if len(rows):
                self.network_rows.append(rows)
            self._last_net_t = float(t[-1])

    def note_event(self, kind: str, t_s: float) -> None:
        """A command, an execution, a perturbation or a reflex switch at simulated time t_s (plots, export)."""
        if kind not in EVENT_KINDS:
            raise ValueError(f"event {kind!r}: allowed are {', '.join(EVENT_KINDS)}")
        self._events.append((kind, float(t_s)))
        self.events = tuple(self._events)  # replaced whole: the readers' copy is made here, on the writer's thread

    def record_robot(self, sim: Go1Simulation) -> RobotState:
        """One robot row from the simulation now; returns the state it was read from."""
        state = sim.state()
        roll, pitch, yaw = roll_pitch_yaw_xyzw(state.base_quat_xyzw)
        speed = sim.metrics.recent_forward_speed(SPEED_WINDOW_S)  # robots.sim.metrics' one definition
        feet = np.asarray(state.foot_positions_m, float)
        contact = np.asarray(state.foot_contacts, float)
        self.robot_rows.append(
            np.concatenate([[state.t_s], state.base_position_m, [roll, pitch, yaw, speed], feet.ravel(), contact])
        )
        return state

    def export_csv(self, span_s: float, previous: bool = False) -> str:
        """Traces (neurons, F(x1)) and robot state of the last span_s seconds as CSV.

        ``previous``: of the run before the last reset (an error, a fall or the reset
        button), so what led to a failure can still be exported.
        """
        span_s = number("export span", span_s, *cmd.EXPORT_LIMITS_S)
        if previous:
            if self.previous_run is None:
                raise ValueError("no run before a reset to export yet")
            net, robot, events = self.previous_run
            if len(net):
                net = net[net[:, 0] >= net[-1, 0] - span_s]
            if len(robot):
                robot = robot[robot[:, 0] >= robot[-1, 0] - span_s]
        else:
            net = self.network_rows.last(span_s)
            robot = self.robot_rows.last(span_s)
            events = list(self._events)
        if len(robot):  # no neuron row before the first robot row: its robot columns would be NaN
            net = net[net[:, 0] >= robot[0, 0] - 1e-9]
        rows = np.concatenate([merge_on_time(net, robot), event_columns(net[:, 0], events)], axis=1)
        return to_csv(NETWORK_COLUMNS + ROBOT_COLUMNS[1:] + EVENT_KINDS, rows)


def event_columns(t_s: np.ndarray, events: list[tuple[str, float]]) -> np.ndarray:
    """One 0/1 column per EVENT_KINDS: 1 in the first row at or after each event's time."""
    out = np.zeros((len(t_s), len(EVENT_KINDS)))
    for kind, when in events:
        row = int(np.searchsorted(t_s, when - 1e-9))
        if row < len(t_s):
            out[row, EVENT_KINDS.index(kind)] = 1.0
    return out
