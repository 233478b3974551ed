"""Per-run recordings of a Go1 simulation: bounded sample arrays and their summary, and the
neuron trace.

Sampled at a fixed period (default 10 ms), from the base's pose and velocity
(:meth:`MetricsRecorder.record_base`: forward speed, height above the ground, roll, pitch,
yaw; a blown-up simulation is recorded and named). The arrays are what the dashboard plots;
:meth:`MetricsRecorder.summary` gives the figures of Table 5 (mean and std of the forward
speed after the network has settled) and the fall flag. :class:`NeuronTraceRecorder` keeps
the last seconds of the neurons, one row per physics step.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Callable, NamedTuple

import numpy as np

from ..model.constants import FALL_HEIGHT_M, FALL_TILT_RAD
from ..model.frames import roll_pitch_yaw_xyzw
from ..ring import RingBuffer

FIELDS = (
    "t_s",
    "forward_speed_m_per_s",
    "com_height_m",
    "roll_rad",
    "pitch_rad",
    "yaw_rad",
    "base_x_m",
    "base_y_m",
    "fallen",
)


def is_fall(com_height_m: float, roll_rad: float, pitch_rad: float) -> bool:
    """The fall rule: trunk COM below FALL_HEIGHT_M or |roll| or |pitch| beyond FALL_TILT_RAD."""
    return (
        not math.isfinite(com_height_m)
        or com_height_m < FALL_HEIGHT_M
        or abs(roll_rad) > FALL_TILT_RAD
        or abs(pitch_rad) > FALL_TILT_RAD
    )


@dataclass
class RunSummary:
    """The figures of one run. Speeds are means over [settle_s, end] (paper: after the signals stabilised)."""

    duration_s: float
    settle_s: float
    mean_speed_m_per_s: float
    std_speed_m_per_s: float
    mean_com_height_m: float
    std_com_height_m: float
    max_abs_roll_rad: float
    max_abs_pitch_rad: float
    heading_drift_rad: float
    distance_m: float
    fallen: bool
    fall_time_s: float | None

    def as_dict(self) -> dict:
        return asdict(self)


def _field(name: str) -> property:
    """A read-only attribute: the samples of field ``name`` in time order (a copy)."""
    return property(lambda self: self.array(name), doc=f"Samples of {name} in time order (a copy).")


class MetricsRecorder:
    """The run's samples in a :class:`robots.ring.RingBuffer` of at most ``capacity`` rows
    (oldest dropped first), with the fall latch and the unwrapped yaw."""

    def __init__(self, sample_period_s: float = 0.01, capacity: int = 60_000):
        if not (sample_period_s > 0 and math.isfinite(sample_period_s)):
            raise ValueError(f"sample_period_s = {sample_period_s}: must be > 0")
        if capacity < 2:
            raise ValueError(f"capacity = {capacity}: must be >= 2")
        self.sample_period_s = float(sample_period_s)
        self.capacity = int(capacity)
        self._rows = RingBuffer(FIELDS, self.capacity)
        self.clear()

    def clear(self) -> None:
        self._rows.clear()
        self.fall_time_s: float | None = None
        self._yaw_unwrapped = None
        self._yaw0 = None

    def __len__(self) -> int:
        return len(self._rows)

    def record(self, t_s, forward_speed, com_height, roll, pitch, yaw, base_x, base_y) -> bool:
        """Append one sample; returns the fall flag (latched once set)."""
        if self._yaw_unwrapped is None:
            self._yaw_unwrapped = yaw
            self._yaw0 = yaw
        else:
            prev = self._yaw_unwrapped
            self._yaw_unwrapped = prev + math.remainder(yaw - prev, 2 * math.pi)
        fallen = self.fall_time_s is not None or is_fall(com_height, roll, pitch)
        if fallen and self.fall_time_s is None:
            self.fall_time_s = float(t_s)
        self._rows.append((t_s, forward_speed, com_height, roll, pitch, self._yaw_unwrapped, base_x, base_y,
                           float(fallen)))
        return fallen

    def record_base(self, t_s: float, position_m, velocity_m_per_s, quat_xyzw,
                    ground_height_m: Callable[[float, float], float]) -> str | None:
        """Append the sample of the base's pose and velocity (PyBullet, world frame): forward speed
        along the heading, COM height above the ground below it, roll, pitch, yaw. A non-finite
        or absurd reading is recorded with NaN speed and height and its message returned."""
        pos, vel = position_m, velocity_m_per_s
        roll, pitch, yaw = roll_pitch_yaw_xyzw(quat_xyzw)
        forward_speed = vel[0] * math.cos(yaw) + vel[1] * math.sin(yaw)
        values = (*pos, *vel, roll, pitch)
        if not all(math.isfinite(v) for v in values) or max(abs(v) for v in vel) > 50.0 or abs(pos[2]) > 50.0:
            self.record(t_s, float("nan"), float("nan"), roll, pitch, yaw, pos[0], pos[1])
            return f"t = {t_s:.4f} s: simulation blew up (base position {pos}, velocity {vel})"
        height = pos[2] - ground_height_m(pos[0], pos[1])  # above the terrain (issue 13)
        self.record(t_s, forward_speed, height, roll, pitch, yaw, pos[0], pos[1])
        return None

    def recent_forward_speed(self, span_s: float) -> float:
        """Mean forward speed (the base velocity along the heading, as the summary's) over the
        samples of the last span_s; NaN before there are two samples."""
        rows = self._rows.last(span_s)
        return float(np.mean(rows[:, FIELDS.index("forward_speed_m_per_s")])) if len(rows) > 1 else math.nan

    def array(self, name: str) -> np.ndarray:
        """Samples of one field in time order (a copy)."""
        return self._rows.column(name)

    # Short names the dashboard plots.
    t = _field("t_s")
    forward_speed = _field("forward_speed_m_per_s")
    com_height = _field("com_height_m")
    roll = _field("roll_rad")
    pitch = _field("pitch_rad")
    yaw = _field("yaw_rad")

    @property
    def fall(self) -> np.ndarray:
        return self.array("fallen").astype(bool)

    def as_dict(self) -> dict[str, list[float]]:
        return {name: self.array(name).tolist() for name in FIELDS}

    def summary(self, settle_s: float = 2.0) -> RunSummary:
        t = self.t
        if t.size == 0:
            nan = float("nan")
            return RunSummary(0.0, settle_s, nan, nan, nan, nan, nan, nan, nan, nan, False, None)
        end = self.fall_time_s if self.fall_time_s is not None else t[-1]
        use = (t >= t[0] + settle_s) & (t <= end)
        if not np.any(use):
            use = t <= end
        v, h = self.forward_speed[use], self.com_height[use]
        x, y = self.array("base_x_m"), self.array("base_y_m")
        last = np.flatnonzero(t <= end)[-1]
        return RunSummary(
            duration_s=float(t[-1]),
            settle_s=float(settle_s),
            mean_speed_m_per_s=float(np.mean(v)),
            std_speed_m_per_s=float(np.std(v)),
            mean_com_height_m=float(np.mean(h)),
            std_com_height_m=float(np.std(h)),
            max_abs_roll_rad=float(np.max(np.abs(self.roll[use]))),
            max_abs_pitch_rad=float(np.max(np.abs(self.pitch[use]))),
            heading_drift_rad=float(self.yaw[last] - self._yaw0),
            distance_m=float(math.hypot(x[last] - x[0], y[last] - y[0])),
            fallen=self.fall_time_s is not None,
            fall_time_s=self.fall_time_s,
        )


TRACE_COLUMNS = ("t_s",) + tuple(f"x{i}" for i in range(1, 9)) + ("F_x1",)
"""The neuron trace: x1..x8 and F(x1) (exact, from the network's vector field) per physics step."""


class NeuronTrace(NamedTuple):
    t_s: np.ndarray
    """(m,) one sample per physics step."""
    x: np.ndarray
    """(m, 8) x_1..x_8."""
    f_x1: np.ndarray
    """(m,) F(x1) (Appendix C, eq. Function_neuron1), dx1/dt from the vector field."""

    def f_at(self, t_s: float) -> float | None:
        """F(x1) at the physics step nearest t_s (None: an empty trace)."""
        if not len(self.t_s):
            return None
        return float(self.f_x1[int(np.argmin(np.abs(self.t_s - t_s)))])


class NeuronTraceRecorder:
    """The last ``length`` physics steps of the neurons (a :class:`robots.ring.RingBuffer`)."""

    def __init__(self, length: int):
        self._rows = RingBuffer(TRACE_COLUMNS, length)

    def clear(self) -> None:
        self._rows.clear()

    def push(self, t_now_s: float, physics_dt_s: float, rec: np.ndarray) -> None:
        """rec (m, 9): x1..x8 and F(x1) at the last m physics steps, the last one at t_now_s."""
        m = rec.shape[0]
        t = t_now_s - physics_dt_s * np.arange(m - 1, -1, -1)
        self._rows.append(np.column_stack([t, rec]))

    def trace(self) -> NeuronTrace:
        rows = self._rows.snapshot()
        return NeuronTrace(rows[:, 0], rows[:, 1:9], rows[:, 9])
