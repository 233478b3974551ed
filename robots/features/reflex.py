"""The slope reflex (issue 13): the hips' joint torques select walk on a slope and trot on the flat.

A feedback loop around the network, as in the authors' released implementation (their
sensor/reflexion_processor.py and realtime_controller.py; facts, not code):

1. the signal is the sum of the four hip-flexion (thigh) joint torques, sampled at
   :data:`REFLEX_SAMPLE_HZ` (their control rate); ours are the PD torques the simulation
   applies (``Go1Simulation.torque_log``, neurons 1-4), every second physics step at 1 kHz,
   from ``start_s`` on;
2. its mean over a sliding window of ``window_samples`` samples (500: one second);
3. two logistic units, uphill = sigma(mean - uphill_nm) and downhill = sigma(downhill_nm - mean),
   each rounded to 0 or 1; their exclusive-or detects a slope (walk), otherwise the flat (trot);
4. the detected gait changes only after ``agreeing_detections`` (20) consecutive samples agree
   on a new one;
5. a change is commanded to the network through :meth:`cpg.transitions.live.LiveNetwork.command` with the
   paper's strategy for the pair, the same transition machinery the user's commands use, at
   the update that sees it, and not within ``refractory_s`` of the last command.

The authors' settings are :data:`AUTHORS_REFLEX`. Our robot's torques differ in scale, and
after each gait switch they carry a transient of three to four seconds (with the fitted mapping
the legs keep the old gait's maps until the classifier reads the new rhythm, a stall, then an
acceleration; docs/robots-reproduction.md, "Slope reflex"). So :data:`MEASURED_REFLEX` has
thresholds measured on our slope and refills its window from 4 s after a switch takes effect.
"""

from __future__ import annotations

import collections
import math
from dataclasses import dataclass
from types import MappingProxyType
from typing import Mapping, NamedTuple, TYPE_CHECKING

import numpy as np

from cpg.paper import check_choice, check_gait

from ..ring import RingBuffer

if TYPE_CHECKING:
    from ..sim.simulation import Go1Simulation

REFLEX_SAMPLE_HZ = 500.0
"""Torque samples per second (the authors' control rate)."""
HIP_TORQUE_COLUMNS = slice(0, 4)
"""Columns of the eight PD torques (neuron order) that the reflex sums: the thighs, neurons 1-4."""


@dataclass(frozen=True)
class ReflexSettings:
    """The reflex's settings: the two units' thresholds on the window mean, the counts and times."""

    uphill_nm: float
    """The uphill unit fires when the mean summed torque lies above this (N m)."""
    downhill_nm: float
    """The downhill unit fires when it lies below this (N m)."""
    window_samples: int = 500
    agreeing_detections: int = 20
    start_s: float = 2.0
    """Torques are read from this time on (the authors start their network 2 s into its gait;
    ours starts with a 1 s soft start, robots.mapping.control.START_RAMP_S)."""
    refractory_s: float = 0.5
    """No new command within this time of the last one (the authors wait 0.5 s after a switch)."""
    restart_after_switch_s: float | None = None
    """If set (ours), the window empties when a switch takes effect and refills from this long
    after it, past the new gait's transient; None (the authors): the window slides on."""
    name: str = "custom"

    def __post_init__(self) -> None:
        if not (math.isfinite(self.uphill_nm) and math.isfinite(self.downhill_nm)):
            raise ValueError(f"reflex thresholds {self.uphill_nm}, {self.downhill_nm} N m: must be finite")
        if not self.downhill_nm < self.uphill_nm:
            raise ValueError(f"reflex thresholds: downhill {self.downhill_nm} N m must lie below uphill "
                             f"{self.uphill_nm} N m")
        if self.window_samples < 1 or self.agreeing_detections < 1:
            raise ValueError(f"reflex window {self.window_samples} and detections {self.agreeing_detections}: "
                             "both must be >= 1")
        for name in ("start_s", "refractory_s", "restart_after_switch_s"):
            value = getattr(self, name)
            if value is None and name == "restart_after_switch_s":
                continue
            if not (math.isfinite(value) and value >= 0):
                raise ValueError(f"reflex {name} = {value!r}: must be a finite number >= 0")


AUTHORS_REFLEX = ReflexSettings(5.0, -0.5, name="authors")
"""The authors' values (ReflexionConfig, ReflexionProcessor): uphill above 5, downhill below
-0.5 N m, 500 samples, 20 detections, 0.5 s between switches."""
MEASURED_REFLEX = ReflexSettings(5.8, 2.8, restart_after_switch_s=4.0, name="measured")
"""Thresholds between our robot's window means on the slope terrain (6.5 degrees) with the fitted
mapping (docs/robots-reproduction.md, "Slope reflex", ``python docs/measure_feedback.py torques``;
medians, 5th-95th percentiles): flat trot 4.8-5.0 (up to 5.2) and walk 4.0 (3.2-4.8) N m, uphill
trot 8.1 and walk 7.0 (6.2-7.3), downhill trot 1.5 (1.4-1.7) and walk 0.8; the window refills
from 4 s after a switch."""
REFLEX_SETTINGS: Mapping[str, ReflexSettings] = MappingProxyType({r.name: r for r in (AUTHORS_REFLEX, MEASURED_REFLEX)})
"""The reflex settings by name."""


def check_reflex(name: str) -> ReflexSettings:
    """The settings called ``name`` (REFLEX_SETTINGS), else a one-line ValueError."""
    return REFLEX_SETTINGS[check_choice(name, REFLEX_SETTINGS, "reflex")]


def sigmoid(u: np.ndarray) -> np.ndarray:
    """The logistic unit 1 / (1 + exp(-u)), without overflow."""
    u = np.asarray(u, float)
    e = np.exp(-np.abs(u))
    return np.where(u >= 0, 1.0 / (1.0 + e), e / (1.0 + e))


class ReflexSwitch(NamedTuple):
    """A gait change the reflex commanded: when (the command, at the update after the last
    agreeing detection), from what to what, and the window mean at that detection."""

    t_s: float
    source: str
    target: str
    mean_torque_nm: float


MAX_SWITCHES_KEPT = 1000
"""How many of its gait changes a reflex keeps (SlopeReflex.switches)."""
SIGNAL_COLUMNS = ("t_s", "torque_sum_nm", "mean_torque_nm", "uphill", "downhill", "slope_detected")
"""The reflex's signal history, one row per torque sample (uphill, downhill: the rounded units;
slope_detected: their exclusive-or; NaN while the window fills)."""


class SlopeReflex:
    """The reflex on one simulation: call :meth:`update` between steps; it reads the torques the
    simulation logged since the last call and commands a gait change when one is detected.

    ``flat_gait`` (trot) is commanded when no slope is detected, ``slope_gait`` (walk) on a slope.
    ``history_s``: how much of the signal history is kept (:attr:`signals`).
    """

    def __init__(self, settings: ReflexSettings = MEASURED_REFLEX, flat_gait: str = "trot",
                 slope_gait: str = "walk", history_s: float = 120.0):
        if not isinstance(settings, ReflexSettings):
            raise ValueError(f"settings {settings!r}: give a robots.features.reflex.ReflexSettings")
        self.settings = settings
        self.flat_gait, self.slope_gait = check_gait(flat_gait), check_gait(slope_gait)
        self.signals = RingBuffer(SIGNAL_COLUMNS, max(2, int(history_s * REFLEX_SAMPLE_HZ)))
        self.switches: collections.deque[ReflexSwitch] = collections.deque(maxlen=MAX_SWITCHES_KEPT)
        """The last MAX_SWITCHES_KEPT gait changes commanded (a dashboard may run for days)."""
        self.switch_count = 0
        """Every gait change commanded since this reflex was made."""
        self._window = np.zeros(0)
        self._detected: str | None = None  # the gait the counter last settled on
        self._detected_mean_nm = math.nan
        self._pending: str | None = None
        self._count = 0
        self._every: int | None = None
        self._steps_seen = 0
        self._skip_through_step = 0  # samples at or before this physics step are not read
        self._last_command_s: float | None = None
        self._seen_switch_s: float | None = None

    @property
    def detected_gait(self) -> str | None:
        """The gait the detections settled on: the network's at :meth:`attach`, then the last
        one ``agreeing_detections`` samples agreed on (None before :meth:`attach`)."""
        return self._detected

    def attach(self, sim: "Go1Simulation") -> None:
        """Start collecting the simulation's torques (``sim.torque_log``) from its next step, with
        an empty window and counter (call it again after ``sim.reset``; the switches and the
        signal history are kept)."""
        every = sim.physics_hz / REFLEX_SAMPLE_HZ
        if abs(every - round(every)) > 1e-9 or every < 1:
            raise ValueError(f"physics rate {sim.physics_hz} Hz: the reflex needs a whole multiple of "
                             f"{REFLEX_SAMPLE_HZ:g} Hz")
        self._every = int(round(every))
        self._window = np.zeros(0)
        self._pending, self._count, self._last_command_s = None, 0, None
        self._steps_seen = sim.step_count
        self._skip_through_step = int(round(self.settings.start_s * sim.physics_hz))
        self._detected = sim.network.gait  # the authors start from the gait running
        self._seen_switch_s = sim.network.switch_time_s
        sim.torque_log = []

    def detach(self, sim: "Go1Simulation") -> None:
        """Stop collecting the simulation's torques (what :meth:`attach` started)."""
        sim.torque_log = None
        self._every = None

    def detect(self, mean_torque_nm: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The two rounded units and their exclusive-or (slope detected) for window means (m,)."""
        r = self.settings
        uphill = np.round(sigmoid(mean_torque_nm - r.uphill_nm)).astype(bool)
        downhill = np.round(sigmoid(r.downhill_nm - mean_torque_nm)).astype(bool)
        return uphill, downhill, uphill ^ downhill

    def update(self, sim: "Go1Simulation") -> str | None:
        """Read the torques logged since the last call; the gait commanded now, or None."""
        if self._every is None or sim.torque_log is None:
            self.attach(sim)
            return None
        rows, sim.torque_log = sim.torque_log, []
        steps = self._steps_seen + 1 + np.arange(len(rows))  # the step count after each logged step
        self._steps_seen += len(rows)
        switch_s = sim.network.switch_time_s
        restart_s = self.settings.restart_after_switch_s
        if restart_s is not None and switch_s is not None and switch_s != self._seen_switch_s:
            self._window = np.zeros(0)  # a full window of the settled new gait before the next detection
            self._skip_through_step = max(self._skip_through_step,
                                          int(round((switch_s + restart_s) * sim.physics_hz)))
        self._seen_switch_s = switch_s
        sampled = steps % self._every == 0
        if sampled.any():
            torque = np.asarray(rows, float)[sampled][:, HIP_TORQUE_COLUMNS].sum(axis=1)
            self._read(torque, steps[sampled], sim.physics_dt_s)
        return self._command(sim)

    def _read(self, torque: np.ndarray, steps: np.ndarray, dt_s: float) -> None:
        """Window means, units and the detection counter over new samples (m,) taken at steps (m,)."""
        used = steps > self._skip_through_step  # the skipped ones come first
        n_window = self.settings.window_samples
        series = np.concatenate([self._window, torque[used]])
        cum = np.concatenate([[0.0], np.cumsum(series)])
        ends = np.arange(self._window.size + 1, series.size + 1)  # series[:end] holds each new sample
        mean = np.full(torque.size, np.nan)
        full = ends >= n_window
        mean[np.flatnonzero(used)[full]] = (cum[ends[full]] - cum[ends[full] - n_window]) / n_window
        self._window = series[-n_window:]
        uphill, downhill, slope = self.detect(np.nan_to_num(mean))
        nan_or = np.where(np.isnan(mean), np.nan, 1.0)
        self.signals.append(np.column_stack([steps * dt_s, torque, mean, uphill * nan_or, downhill * nan_or,
                                             slope * nan_or]))
        for k in np.flatnonzero(~np.isnan(mean)):
            gait = self.slope_gait if slope[k] else self.flat_gait
            if gait == self._detected:
                self._count, self._pending = 0, None
                continue
            self._count = self._count + 1 if gait == self._pending else 1
            self._pending = gait
            if self._count >= self.settings.agreeing_detections:
                self._detected, self._count, self._pending = gait, 0, None
                self._detected_mean_nm = float(mean[k])

    def _command(self, sim: "Go1Simulation") -> str | None:
        """Command the detected gait if the network is neither in it nor heading for it, unless
        the last command was less than ``refractory_s`` ago (then at a later update)."""
        network = sim.network
        heading_for = network.plan.target if network.status != "idle" and network.plan is not None else network.gait
        wanted = self._detected
        if wanted is None or wanted == heading_for:
            return None
        if self._last_command_s is not None and sim.t_s - self._last_command_s < self.settings.refractory_s - 1e-9:
            return None
        source = network.gait
        network.command(wanted)  # the paper's strategy for (source, wanted); cancels a pending wait
        self._last_command_s = sim.t_s
        if wanted != source:  # else the command only cancelled a pending transition away from it
            self.switches.append(ReflexSwitch(sim.t_s, source, wanted, self._detected_mean_nm))
            self.switch_count += 1
        return wanted

    def signal_history(self) -> dict[str, np.ndarray]:
        """The kept signal history, one array per column of SIGNAL_COLUMNS."""
        rows = self.signals.snapshot()
        return {name: rows[:, i] for i, name in enumerate(SIGNAL_COLUMNS)}
