"""The paper's constants of gait transitions, in one place.

Liu et al., section "Gait transition strategy" (S.1-S.4) and Appendix C: the four
strategies, the Power Pair pulses and the F(x1) windows of the 20 transitions, the two
shapes of the pulse edges, and the times at which we read a transition's outcome. The
network's and the gaits' constants are in :mod:`cpg.paper.constants`.
"""

from __future__ import annotations

from dataclasses import dataclass
from types import MappingProxyType
from typing import Mapping

from .constants import GAIT_NAMES, HIP_NEURONS, check_choice, check_finite_fields, check_gait, check_ranges


# ---------------------------------------------------------------------------
# Gait transition strategies: section "Gait transition strategy" (S.1-S.4) and Appendix C.

@dataclass(frozen=True)
class Strategy:
    """One of the paper's four gait-transition strategies (section "Gait transition strategy")."""

    name: str
    """The name the tools use (``--strategy``, the settings, the store)."""
    label: str
    """The paper's name of it, as the page and the reports print it."""
    paper_id: str
    """Its number in the paper's list, S.1-S.4."""
    waits: bool
    """Holds the command until F(x1) lies in the pair's window (Appendix C, eq. Function_neuron1)."""
    pulses: bool
    """Stimulates the pair's neurons with a Power Pair pulse (Appendix C, Fig. "driving signals")."""
    without_wait: str
    """The strategy executed at the command: the one an outcome map of this strategy runs
    (Wait & Switch -> Switch, Wait & Power Pair -> Power Pair; itself if it does not wait)."""


STRATEGIES: Mapping[str, Strategy] = MappingProxyType(
    {
        s.name: s
        for s in (
            Strategy("switch", "Switch", "S.1", waits=False, pulses=False, without_wait="switch"),
            Strategy("power_pair", "Power Pair", "S.2", waits=False, pulses=True, without_wait="power_pair"),
            Strategy("wait_switch", "Wait & Switch", "S.3", waits=True, pulses=False, without_wait="switch"),
            Strategy("wait_power_pair", "Wait & Power Pair", "S.4", waits=True, pulses=True,
                     without_wait="power_pair"),
        )
    }
)
"""S.1 Switch, S.2 Power Pair, S.3 Wait & Switch, S.4 Wait & Power Pair, by name."""
STRATEGY_NAMES: tuple[str, ...] = tuple(STRATEGIES)
"""The names of :data:`STRATEGIES`, in the paper's order (the choices of ``--strategy``)."""
NO_WAIT_STRATEGY_NAMES: tuple[str, ...] = tuple(s.name for s in STRATEGIES.values() if not s.waits)
"""The strategies executed at the command (S.1, S.2): what an outcome map runs."""


def check_strategy(name: str, allowed=STRATEGY_NAMES) -> Strategy:
    """The :class:`Strategy` called ``name`` if it is one of ``allowed``, else a one-line ValueError."""
    return STRATEGIES[check_choice(name, allowed, "strategy")]


# Appendix C: limits the tools accept for the Power Pair parameters.
PULSE_LIMITS: Mapping[str, tuple[float, float]] = MappingProxyType(
    {
        "gain_ratio": (1.0, 10.0),  # R_P
        "duration_s": (0.001, 2.0),  # T_P
        "rise_fraction": (0.0, 1.0),  # eta_R
        "fall_fraction": (0.0, 1.0),  # eta_F
    }
)


PULSE_CURVES: Mapping[str, str] = MappingProxyType(
    {
        "authors": (
            "the authors' released implementation (stein/implementations.py, cal_f): each edge "
            "follows log10(1 + t / r) / log10(1 + T_edge / r), r = AUTHORS_PULSE_RESOLUTION_S, "
            "about 3.2 decades of log10 at the paper's parameters"
        ),
        "paper_text": (
            "Appendix C's text, eq. (rising edge falling edge): rising y = log10(x), x in [1, 10]; "
            "falling y = log_0.1(x), x in [0.1, 1]: one decade of log10 over each edge"
        ),
    }
)
"""Shapes of the Power Pair's edges (Appendix C). The paper's text and its authors' code
disagree; "authors" produced the paper's results and is the default. See docs/reproduction.md."""
DEFAULT_PULSE_CURVE = "authors"
AUTHORS_PULSE_RESOLUTION_S = 1e-4
"""Time step of the authors' tabulated edges (one log10 value per RK step of 1e-4 s). Kept
fixed here so that the "authors" curve is one function of time at any integration step."""


def check_pulse_curve(name: str) -> str:
    """``name`` if it is one of :data:`PULSE_CURVES`, else a one-line ValueError."""
    if name not in PULSE_CURVES:
        raise ValueError(f"pulse curve {name!r}: allowed are {', '.join(PULSE_CURVES)}")
    return name


@dataclass(frozen=True)
class PowerPairPulse:
    """Shape of a Power Pair stimulation (Appendix C, Fig. "driving signals")."""

    gain_ratio: float
    """Peak f^h over the source gait's f^h (paper: R_P)."""
    duration_s: float
    """Length of the whole pulse (paper: T_P)."""
    rise_fraction: float
    """Duty cycle of the rising edge, T_R / T_P (paper: eta_R)."""
    fall_fraction: float
    """Duty cycle of the falling edge, T_F / T_P (paper: eta_F)."""
    neurons: tuple[int, ...]
    """Stimulated hip neurons, 1-based."""
    curve: str = DEFAULT_PULSE_CURVE
    """Shape of both edges, one of :data:`PULSE_CURVES` (the paper gives no symbol)."""

    def __post_init__(self) -> None:
        check_finite_fields(self)
        check_pulse_curve(self.curve)
        check_ranges(self, PULSE_LIMITS)
        if self.rise_fraction + self.fall_fraction > 1.0 + 1e-12:
            raise ValueError(
                f"eta_R + eta_F = {self.rise_fraction + self.fall_fraction}: "
                "allowed range is [0, 1]"
            )
        if not self.neurons or any(n not in HIP_NEURONS for n in self.neurons):
            raise ValueError(f"stimulated neurons {self.neurons}: allowed are hip neurons 1-4")


@dataclass(frozen=True)
class TransitionPlan:
    """How the paper moves from one gait to another: strategy, pulse and F(x1) window."""

    source: str
    target: str
    strategy: str
    pulse: PowerPairPulse | None = None
    """Pulse of the Power Pair strategies (Appendix C); None for Switch and Wait & Switch."""
    window: tuple[float, float] | None = None
    """Successful interval of F(x1) for the Wait strategies (Appendix C); None otherwise."""

    @property
    def kind(self) -> Strategy:
        """The record of this plan's strategy (:data:`STRATEGIES`)."""
        return STRATEGIES[self.strategy]

    def __post_init__(self) -> None:
        check_gait(self.source, "source gait")
        check_gait(self.target, "target gait")
        if self.source == self.target:
            raise ValueError(f"transition {self.source} -> {self.target}: gaits must differ")
        strategy = check_strategy(self.strategy)
        needs_pulse, needs_window = strategy.pulses, strategy.waits
        if needs_pulse != (self.pulse is not None):
            raise ValueError(f"strategy {self.strategy}: pulse must be {'given' if needs_pulse else 'None'}")
        if needs_window != (self.window is not None):
            raise ValueError(f"strategy {self.strategy}: window must be {'given' if needs_window else 'None'}")
        if self.window is not None:
            low, high = self.window
            if not 0.0 <= low <= high <= 2.0:
                raise ValueError(f"window {self.window}: need 0 <= low <= high <= 2 (the range of F(x1))")


def _plan(source, target, strategy, pulse=None, window=None) -> TransitionPlan:
    if pulse is not None:
        *shape, neurons = pulse
        pulse = PowerPairPulse(*shape, neurons=neurons)
    return TransitionPlan(source, target, strategy, pulse, window)


# S.1-S.4 of the text, with [R_P, T_P, eta_R, eta_F], the stimulated neurons and
# the F(x1) criteria of Appendix C. Keyed by (source, target).
PAPER_TRANSITIONS: Mapping[tuple[str, str], TransitionPlan] = MappingProxyType(
    {
        (p.source, p.target): p
        for p in (
            # S.1 Switch: walk-to-{bound, pronk}, {trot, pace}-to-{walk, bound, pronk}, bound-to-pronk.
            _plan("walk", "bound", "switch"),
            _plan("walk", "pronk", "switch"),
            _plan("trot", "walk", "switch"),
            _plan("trot", "bound", "switch"),
            _plan("trot", "pronk", "switch"),
            _plan("pace", "walk", "switch"),
            _plan("pace", "bound", "switch"),
            _plan("pace", "pronk", "switch"),
            _plan("bound", "pronk", "switch"),
            # S.2 Power Pair: pronk-to-{walk, bound}.
            _plan("pronk", "walk", "power_pair", (2.0, 0.1, 0.1, 0.1, (1, 3))),
            _plan("pronk", "bound", "power_pair", (2.0, 0.14, 0.1, 0.1, (1, 2))),
            # S.3 Wait & Switch (criteria of Appendix C).
            _plan("walk", "trot", "wait_switch", window=(1.52, 1.70)),
            _plan("walk", "pace", "wait_switch", window=(0.30, 0.56)),
            _plan("trot", "pace", "wait_switch", window=(1.81, 1.84)),
            _plan("pace", "trot", "wait_switch", window=(1.498, 1.615)),
            # S.4 Wait & Power Pair (parameters and criteria of Appendix C).
            _plan("bound", "walk", "wait_power_pair", (2.2, 0.2, 0.1, 0.1, (1, 3)), (0.56, 1.693)),
            _plan("bound", "trot", "wait_power_pair", (1.8, 0.4, 0.4, 0.4, (1, 3)), (0.58, 1.375)),
            _plan("bound", "pace", "wait_power_pair", (2.0, 0.2, 0.1, 0.1, (1, 4)), (1.82, 1.851)),
            _plan("pronk", "trot", "wait_power_pair", (2.6, 0.07, 0.1, 0.1, (1, 3)), (0.52, 0.70)),
            _plan("pronk", "pace", "wait_power_pair", (2.6, 0.09, 0.1, 0.1, (1, 4)), (1.75, 2.0)),
        )
    }
)

DEFAULT_STRATEGY = "switch"
"""The strategy of a pair the paper gives no plan for (a gait added to Table "gait parameter"
later): S.1 Switch, the simplest, with neither pulse nor window. Every pair of the five gaits
has its paper plan in :data:`PAPER_TRANSITIONS`."""


def paper_plan(source: str, target: str,
               plans: Mapping[tuple[str, str], TransitionPlan] = PAPER_TRANSITIONS) -> TransitionPlan:
    """The paper's plan of source -> target (S.1-S.4, Appendix C) from ``plans``, or the
    default plan (:data:`DEFAULT_STRATEGY`) for a pair that has none there."""
    plan = plans.get((source, target))
    return plan if plan is not None else TransitionPlan(source, target, DEFAULT_STRATEGY)


TRANSITION_PAIRS: tuple[tuple[str, str], ...] = tuple(
    (s, t) for s in GAIT_NAMES for t in GAIT_NAMES if s != t
)
"""The 20 ordered pairs of distinct gaits, sources in Table "gait parameter" order."""


# ---------------------------------------------------------------------------
# When a transition is commanded and judged.

COMMAND_START_S = 10.0
"""Sweeps command their transitions from this time on, the source gait having run from Table
"initial state" (section "Physical simulation of gait transition": "500 transitions during the
10-11 second period")."""

# Outcome checks of a transition (ours: the paper shows each transition for two seconds and
# judges Table 6 over 10-11 s commands without saying when; these are the times we read).
EARLY_CHECK_S = 4.0
"""The early outcome: the classifier's label this long after the target parameters take effect."""
LATE_CHECK_S = 10.0
"""The late outcome, read the same way; "unstable" early and the target late is "settling"."""
CHECK_SPAN_S = 2.0
"""Each check classifies the last CHECK_SPAN_S of x before it."""
