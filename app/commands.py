"""Commands from the page to the simulation loop, and the dashboard's settings.

GUI callbacks (viser's threads) only build a command and :meth:`Commands.put` it; the
simulation loop (:mod:`app.loop`) drains the queue and applies it. Every command is
validated again here on the server: values from the page are never trusted to be
inside their widget's bounds. Nothing from the page becomes a path or code.
"""

from __future__ import annotations

import collections
import json
import math
import threading
import time
from dataclasses import asdict, dataclass, field, fields, replace
from typing import Any

from cpg.constants import (
    COUPLING_LIMIT,
    GAIT_NAMES,
    GAITS,
    HIP_NEURONS,
    LAYER_LIMITS,
    Couplings,
    LayerDrive,
)
from cpg.strategies import (
    DEFAULT_PULSE_CURVE,
    PULSE_CURVES,
    PULSE_LIMITS,
    STRATEGY_NAMES,
    PowerPairPulse,
)
from robots.constants import MAPPING_NAMES

MAPPINGS = MAPPING_NAMES
"""Joint mappings of robots.sim (linear, fitted library, top layer with IK): robots.constants'."""
MAPPING_LABELS = {"linear": "linear", "fitted": "fitted library", "top_layer": "top layer + IK"}
assert set(MAPPING_LABELS) == set(MAPPINGS)
PAPER_STRATEGY = "paper"
"""Strategy choice meaning "the paper's strategy for this pair" (S.1-S.4, Appendix C)."""
STRATEGY_CHOICES = (PAPER_STRATEGY,) + STRATEGY_NAMES
SPEED_LIMITS = (0.25, 4.0)
"""Simulation speed relative to real time."""
PLOT_WINDOW_LIMITS_S = (1.0, 20.0)
EXPORT_LIMITS_S = (1.0, 120.0)
STEP_LIMITS_S = (0.001, 1.0)
PERTURBATION_KINDS = ("constant", "random", "noise_large", "noise_small")
"""The four perturbations of Fig. "5gaits and perturbations"(f) (cpg.constants.PERTURBATIONS)."""
LAYER_FIELDS = ("rate_per_s", "drive", "sine_gain", "sine_rad_per_s")
COUPLING_FIELDS = ("alpha", "beta", "gamma", "delta")


def _number(name: str, value: Any, low: float, high: float) -> float:
    """value as a finite float in [low, high], else one line naming it and the range."""
    if isinstance(value, bool):
        raise ValueError(f"{name} = {value!r}: allowed range is [{low}, {high}]")
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} = {value!r}: allowed range is [{low}, {high}]") from None
    if not math.isfinite(number) or not low <= number <= high:
        raise ValueError(f"{name} = {value!r}: allowed range is [{low}, {high}]")
    return number


def _choice(name: str, value: Any, allowed: tuple[str, ...]) -> str:
    if not isinstance(value, str) or value not in allowed:
        raise ValueError(f"{name} = {value!r}: allowed are {', '.join(allowed)}")
    return value


def _flag(name: str, value: Any) -> bool:
    if not isinstance(value, bool):
        raise ValueError(f"{name} = {value!r}: allowed are true, false")
    return value


def check_layer(name: str, value: Any) -> LayerDrive:
    """A LayerDrive from a LayerDrive or a mapping of its four fields, each range-checked."""
    if isinstance(value, LayerDrive):
        value = asdict(value)
    if not isinstance(value, dict) or set(value) != set(LAYER_FIELDS):
        raise ValueError(f"{name} = {value!r}: give {', '.join(LAYER_FIELDS)}")
    return LayerDrive(**{k: _number(f"{name}.{k}", value[k], *LAYER_LIMITS[k]) for k in LAYER_FIELDS})


def check_couplings(value: Any) -> Couplings:
    if isinstance(value, Couplings):
        value = asdict(value)
    if not isinstance(value, dict) or set(value) != set(COUPLING_FIELDS):
        raise ValueError(f"couplings = {value!r}: give {', '.join(COUPLING_FIELDS)}")
    return Couplings(
        **{k: _number(k, value[k], -COUPLING_LIMIT, COUPLING_LIMIT) for k in COUPLING_FIELDS}
    )


def check_pulse(value: Any) -> PowerPairPulse:
    """A PowerPairPulse from a pulse or a mapping of its fields ("curve" optional: the default)."""
    if isinstance(value, PowerPairPulse):
        value = asdict(value)
    keys = tuple(PULSE_LIMITS) + ("neurons",)
    if not isinstance(value, dict) or not set(keys) <= set(value) <= set(keys) | {"curve"}:
        raise ValueError(f"pulse = {value!r}: give {', '.join(keys)} (and optionally curve)")
    curve = _choice("pulse.curve", value.get("curve", DEFAULT_PULSE_CURVE), tuple(PULSE_CURVES))
    neurons = value["neurons"]
    if (
        not isinstance(neurons, (list, tuple))
        or not neurons
        or any(isinstance(n, bool) or not isinstance(n, int) or n not in HIP_NEURONS for n in neurons)
        or len(set(neurons)) != len(neurons)
    ):
        raise ValueError(f"pulse.neurons = {neurons!r}: allowed are distinct hip neurons 1-4")
    shape = {k: _number(f"pulse.{k}", value[k], *PULSE_LIMITS[k]) for k in PULSE_LIMITS}
    return PowerPairPulse(**shape, neurons=tuple(sorted(neurons)), curve=curve)


def check_window(value: Any) -> tuple[float, float]:
    if not isinstance(value, (list, tuple)) or len(value) != 2:
        raise ValueError(f"window = {value!r}: give [low, high] with 0 <= low <= high <= 2")
    low = _number("window low", value[0], 0.0, 2.0)
    high = _number("window high", value[1], 0.0, 2.0)
    if low > high:
        raise ValueError(f"window = {value!r}: need 0 <= low <= high <= 2")
    return (low, high)


# ---------------------------------------------------------------------------
# Commands (one class each; __post_init__ validates)


@dataclass(frozen=True)
class Transition:
    """Go to ``target`` with a strategy (None: the paper's for the pair) and its parameters."""

    target: str
    strategy: str | None = None
    pulse: PowerPairPulse | None = None
    window: tuple[float, float] | None = None

    def __post_init__(self):
        _choice("target gait", self.target, GAIT_NAMES)
        if self.strategy is not None:
            _choice("strategy", self.strategy, STRATEGY_NAMES)
        if self.pulse is not None:
            object.__setattr__(self, "pulse", check_pulse(self.pulse))
        if self.window is not None:
            object.__setattr__(self, "window", check_window(self.window))


@dataclass(frozen=True)
class SetLayers:
    """New MLR parameters of the hip and knee layers (Table "gait parameter")."""

    hip: LayerDrive
    knee: LayerDrive

    def __post_init__(self):
        object.__setattr__(self, "hip", check_layer("hip", self.hip))
        object.__setattr__(self, "knee", check_layer("knee", self.knee))


@dataclass(frozen=True)
class SetCouplings:
    couplings: Couplings

    def __post_init__(self):
        object.__setattr__(self, "couplings", check_couplings(self.couplings))


@dataclass(frozen=True)
class Play:
    pass


@dataclass(frozen=True)
class Pause:
    pass


@dataclass(frozen=True)
class Step:
    """Advance by span_s of simulated time (while paused)."""

    span_s: float = 0.02

    def __post_init__(self):
        object.__setattr__(self, "span_s", _number("step", self.span_s, *STEP_LIMITS_S))


@dataclass(frozen=True)
class Reset:
    """Restart robot and network, in ``gait`` (None: the current one)."""

    gait: str | None = None

    def __post_init__(self):
        if self.gait is not None:
            _choice("gait", self.gait, GAIT_NAMES)


@dataclass(frozen=True)
class SetSpeed:
    speed: float

    def __post_init__(self):
        object.__setattr__(self, "speed", _number("speed", self.speed, *SPEED_LIMITS))


@dataclass(frozen=True)
class Perturb:
    kind: str

    def __post_init__(self):
        _choice("perturbation", self.kind, PERTURBATION_KINDS)


@dataclass(frozen=True)
class SetMapping:
    mapping: str

    def __post_init__(self):
        _choice("mapping", self.mapping, MAPPINGS)


@dataclass(frozen=True)
class SetPulseCurve:
    """Edges of the Power Pair pulses the paper's plans use from now on (cpg.constants.PULSE_CURVES)."""

    curve: str

    def __post_init__(self):
        _choice("pulse curve", self.curve, tuple(PULSE_CURVES))


@dataclass(frozen=True)
class SetAutoReset:
    enabled: bool

    def __post_init__(self):
        _flag("auto reset on fall", self.enabled)


COMMAND_TYPES = (
    Transition, SetLayers, SetCouplings, Play, Pause, Step, Reset, SetSpeed, Perturb,
    SetMapping, SetAutoReset, SetPulseCurve,
)


class Commands:
    """Thread-safe bounded queue of commands, each stamped with the time it was put."""

    MAX_PENDING = 1000

    def __init__(self):
        self._lock = threading.Lock()
        self._queue: collections.deque = collections.deque(maxlen=self.MAX_PENDING)
        self.dropped = 0
        self.wakeup = threading.Event()

    def put(self, command) -> None:
        if not isinstance(command, COMMAND_TYPES):
            raise TypeError(f"command {command!r}: not a dashboard command")
        with self._lock:
            if len(self._queue) == self._queue.maxlen:
                self.dropped += 1
            self._queue.append((time.perf_counter(), command))
        self.wakeup.set()

    def drain(self) -> list[tuple[float, Any]]:
        """All pending (put_time, command) pairs, oldest first."""
        with self._lock:
            items = list(self._queue)
            self._queue.clear()
        return items

    def __len__(self) -> int:
        with self._lock:
            return len(self._queue)


# ---------------------------------------------------------------------------
# Settings: what --config loads and the page exports as JSON


def _layer_dict(layer: LayerDrive) -> dict:
    return {k: float(getattr(layer, k)) for k in LAYER_FIELDS}


@dataclass
class Settings:
    """Every setting the page can change, with the paper's defaults."""

    gait: str = "walk"
    mapping: str = "fitted"
    """The paper's physical simulation uses the mapping-function library (robots.library)."""
    speed: float = 1.0
    hip: dict = field(default_factory=lambda: _layer_dict(GAITS["walk"].hip))
    knee: dict = field(default_factory=lambda: _layer_dict(GAITS["walk"].knee))
    couplings: dict = field(default_factory=lambda: asdict(Couplings()))
    strategy: str = PAPER_STRATEGY
    pulse_curve: str = DEFAULT_PULSE_CURVE
    """Edges of every Power Pair pulse, the paper's and an edited one (cpg.constants.PULSE_CURVES)."""
    pulse: dict | None = None
    window: list | None = None
    plot_window_s: float = 4.0
    export_s: float = 20.0
    follow_camera: bool = True
    auto_reset: bool = True
    shadows: bool = False
    """Shadow maps triple the cost of a frame under software WebGL (no GPU): off by default."""
    environment_light: bool = False
    """Image-based lighting from viser's environment map ("warehouse"): about halves the
    frame rate under software WebGL (docs/app-performance.md), so off by default; the
    default directional lights light the scene either way."""

    def validate(self) -> "Settings":
        """A checked copy; raises ValueError with one line naming the bad value."""
        out = Settings(
            gait=_choice("gait", self.gait, GAIT_NAMES),
            mapping=_choice("mapping", self.mapping, MAPPINGS),
            speed=_number("speed", self.speed, *SPEED_LIMITS),
            hip=_layer_dict(check_layer("hip", self.hip)),
            knee=_layer_dict(check_layer("knee", self.knee)),
            couplings=asdict(check_couplings(self.couplings)),
            strategy=_choice("strategy", self.strategy, STRATEGY_CHOICES),
            pulse_curve=_choice("pulse_curve", self.pulse_curve, tuple(PULSE_CURVES)),
            pulse=None if self.pulse is None else _pulse_dict(check_pulse(self.pulse)),
            window=None if self.window is None else list(check_window(self.window)),
            plot_window_s=_number("plot_window_s", self.plot_window_s, *PLOT_WINDOW_LIMITS_S),
            export_s=_number("export_s", self.export_s, *EXPORT_LIMITS_S),
            follow_camera=_flag("follow_camera", self.follow_camera),
            auto_reset=_flag("auto_reset", self.auto_reset),
            shadows=_flag("shadows", self.shadows),
            environment_light=_flag("environment_light", self.environment_light),
        )
        return out

    def to_json(self) -> str:
        return json.dumps(asdict(self.validate()), indent=2, sort_keys=True)

    @classmethod
    def from_json(cls, text: str) -> "Settings":
        try:
            data = json.loads(text)
        except json.JSONDecodeError as exc:
            raise ValueError(f"settings: not valid JSON ({exc.msg} at line {exc.lineno})") from None
        if not isinstance(data, dict):
            raise ValueError("settings: expected a JSON object of settings")
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(data) - known)
        if unknown:
            raise ValueError(f"settings: unknown key {unknown[0]!r}: allowed are {', '.join(sorted(known))}")
        return cls(**data).validate()

    def with_gait_defaults(self, gait: str) -> "Settings":
        """Settings with the MLR parameters of ``gait`` from Table "gait parameter"."""
        _choice("gait", gait, GAIT_NAMES)
        return replace(self, gait=gait, hip=_layer_dict(GAITS[gait].hip), knee=_layer_dict(GAITS[gait].knee))


def _pulse_dict(pulse: PowerPairPulse) -> dict:
    data = asdict(pulse)
    data["neurons"] = list(pulse.neurons)
    return data
