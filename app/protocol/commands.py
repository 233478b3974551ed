"""Any thread: commands from the page to the simulation loop (the settings they change: :mod:`app.protocol.settings`).

GUI callbacks (viser's threads) only build a command and :meth:`Commands.put` it; the
simulation loop (:mod:`app.simulation.loop`) drains the queue and applies it. Every command is
validated again here on the server: values from the page are never trusted to be
inside their widget's bounds. Nothing from the page becomes a path or code.
"""

from __future__ import annotations

import collections
import threading
import time
from concurrent.futures import Future, TimeoutError as FutureTimeout
from dataclasses import dataclass, field
from typing import Any

from cpg.paper import GAIT_NAMES, Couplings, LayerDrive, check_covers
from cpg.paper import PULSE_CURVES, STRATEGY_NAMES, PowerPairPulse
from cpg.transitions import PERTURBATION_KINDS
from cpg.sweeps import StudyPoint
from robots.model import MAPPING_NAMES

from .feature_commands import FEATURE_COMMANDS
from .checks import (  # noqa: F401 - the validators, re-exported for the tabs and the view
    COUPLING_FIELDS,
    COUPLING_RANGE,
    LAYER_FIELDS,
    check_couplings,
    check_layer,
    check_pulse,
    check_window,
    check_choice,
    flag as _flag,
    number as _number,
)

MAPPING_LABELS = check_covers({"linear": "linear", "fitted": "fitted library", "top_layer": "top layer + IK"},
                              MAPPING_NAMES, "mapping labels")
"""The page's names of the joint mappings of robots.sim.simulation (robots.model.constants.MAPPING_NAMES)."""
PAPER_STRATEGY = "paper"
"""Strategy choice meaning "the paper's strategy for this pair" (S.1-S.4, Appendix C)."""
STRATEGY_CHOICES = (PAPER_STRATEGY,) + STRATEGY_NAMES
SPEED_LIMITS = (0.25, 4.0)
"""Simulation speed relative to real time."""
PLOT_WINDOW_LIMITS_S = (1.0, 20.0)
EXPORT_LIMITS_S = (1.0, 120.0)
STEP_LIMITS_S = (0.001, 1.0)


# ---------------------------------------------------------------------------
# Commands (one class each; __post_init__ validates)


@dataclass(frozen=True)
class _PairRequest:
    """A target with a strategy (None: the paper's for the pair) and its parameters, validated."""

    target: str
    strategy: str | None = None
    pulse: PowerPairPulse | None = None
    window: tuple[float, float] | None = None

    def __post_init__(self):
        check_choice(self.target, GAIT_NAMES, "target gait =")
        if self.strategy is not None:
            check_choice(self.strategy, STRATEGY_NAMES, "strategy =")
        if self.pulse is not None:
            object.__setattr__(self, "pulse", check_pulse(self.pulse))
        if self.window is not None:
            object.__setattr__(self, "window", check_window(self.window))


@dataclass(frozen=True)
class Transition(_PairRequest):
    """Go to ``target`` with a strategy (None: the paper's for the pair) and its parameters."""


@dataclass(frozen=True)
class SetProbe(_PairRequest):
    """The transition the page is set up for (target, strategy choice, edited pulse and window):
    what the live successful intervals are computed for (app.simulation.intervals)."""


@dataclass(frozen=True)
class CancelTransition:
    """Abort a transition waiting for its window or a Power Pair pulse in progress."""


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
            check_choice(self.gait, GAIT_NAMES, "gait =")


PAPER_SETTLED_S = 10.0
""""Reset to paper values" puts the network where the paper's run of the gait from Table
"initial state" stands this long after its start (measured: walk reads as walk from 7 s on)."""


@dataclass(frozen=True)
class PaperNetwork:
    """The paper's network in ``gait``: Table "gait parameter", the paper's couplings and the
    state of the paper's run PAPER_SETTLED_S after Table "initial state"; robot and clock run on."""

    gait: str

    def __post_init__(self):
        check_choice(self.gait, GAIT_NAMES, "gait =")


@dataclass(frozen=True)
class SetSpeed:
    speed: float

    def __post_init__(self):
        object.__setattr__(self, "speed", _number("speed", self.speed, *SPEED_LIMITS))


@dataclass(frozen=True)
class Perturb:
    kind: str

    def __post_init__(self):
        check_choice(self.kind, PERTURBATION_KINDS, "perturbation =")


@dataclass(frozen=True)
class SetMapping:
    mapping: str

    def __post_init__(self):
        check_choice(self.mapping, MAPPING_NAMES, "mapping =")


@dataclass(frozen=True)
class SetPulseCurve:
    """Edges of the Power Pair pulses the paper's plans use from now on (cpg.paper.strategies.PULSE_CURVES)."""

    curve: str

    def __post_init__(self):
        check_choice(self.curve, tuple(PULSE_CURVES), "pulse curve =")


@dataclass(frozen=True)
class SetAutoReset:
    enabled: bool

    def __post_init__(self):
        _flag("auto reset on fall", self.enabled)


@dataclass(frozen=True)
class ShowStudy:
    """A grid point of a study store loaded on the page (app.page.study_view) drawn in place of the
    live map: its outcome map on the strip plot, its best interval as the F(x1) plot's band;
    ``point`` None: the live map again. ``name`` is the store's file name (as uploaded)."""

    name: str = ""
    point: StudyPoint | None = None

    def __post_init__(self):
        if self.point is not None and not isinstance(self.point, StudyPoint):
            raise ValueError(f"study point {type(self.point).__name__}: allowed is a cpg.sweeps.study_results.StudyPoint")
        if not isinstance(self.name, str):
            raise ValueError(f"study name {self.name!r}: allowed is text")


# A question to the loop: answered in the physics thread, on ``reply`` (a Future the page's
# callback waits on), so the view never reads the loop's objects.


@dataclass(frozen=True)
class ExportRun:
    """The recordings as CSV: the last span_s seconds (previous: of the run before the last reset)."""

    span_s: float
    previous: bool = False
    reply: Future = field(default_factory=Future, compare=False, repr=False)

    def __post_init__(self):
        object.__setattr__(self, "span_s", _number("export span", self.span_s, *EXPORT_LIMITS_S))
        _flag("previous", self.previous)


PROBE_EXPORTS = ("csv", "store")


@dataclass(frozen=True)
class ExportProbes:
    """The probe log as CSV or as a trial store (cpg.edge.store), with ``settings_json`` (the page's)."""

    kind: str
    settings_json: str = "{}"
    reply: Future = field(default_factory=Future, compare=False, repr=False)

    def __post_init__(self):
        check_choice(self.kind, PROBE_EXPORTS, "probe log export =")


ANSWER_TIMEOUT_S = 5.0
"""Longest a page callback waits for the loop's answer."""


def ask(commands: "Commands", question):
    """Put ``question`` (ExportRun, ExportProbes) and wait for the loop's answer; its error
    (ValueError) or a loop that does not answer (TimeoutError) is raised here."""
    commands.put(question)
    try:
        return question.reply.result(timeout=ANSWER_TIMEOUT_S)
    except FutureTimeout:
        raise TimeoutError(f"the simulation did not answer within {ANSWER_TIMEOUT_S:g} s") from None


COMMAND_TYPES = (
    Transition, SetProbe, CancelTransition, SetLayers, SetCouplings, PaperNetwork, Play, Pause, Step, Reset, SetSpeed,
    Perturb, SetMapping, SetAutoReset, SetPulseCurve, ShowStudy, ExportRun, ExportProbes,
) + FEATURE_COMMANDS
"""What Commands.put admits: these and issue 13's (app.protocol.feature_commands)."""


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
