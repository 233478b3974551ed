"""The paper's constants of the network and its gaits, in one place.

Liu et al., "An eight-neuron network for quadruped locomotion with hip-knee
joint control": Tables "network parameter", "gait parameter", "initial state",
"coupling matrix" and "subgroup", the cube of Fig. "8neuron", the RK4 step and the
settings of the perturbation test and the gamma sweep. The constants of gait
transitions (strategies, Appendix C, check times) are in :mod:`cpg.paper.strategies`.
Each object names the table or equation it comes from. All other modules import
these; none re-types a number from the paper.

Neuron numbering follows the paper (1-8) in names and docstrings; array axes
that run over neurons are 0-based (index 0 is neuron 1).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace
from types import MappingProxyType
from typing import Mapping

import numpy as np

N_NEURONS = 8
HIP_NEURONS = (1, 2, 3, 4)  # top layer (paper: h)
KNEE_NEURONS = (5, 6, 7, 8)  # bottom layer (paper: k)
GAIT_NAMES = ("walk", "trot", "pace", "bound", "pronk")


def check_gait(name: str, what: str = "gait") -> str:
    """``name`` if it is a gait of Table "gait parameter", else a one-line ValueError."""
    if name not in GAIT_NAMES:
        raise ValueError(f"{what} {name!r}: allowed are {', '.join(GAIT_NAMES)}")
    return name


def shown(value) -> str:
    """``value`` as an error message quotes it: its repr, cut to 60 characters."""
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def check_choice(value, allowed, what: str) -> str:
    """``value`` if it is one of ``allowed`` (names), else a one-line ValueError: ``what``, the
    value as given (:func:`shown`) and every allowed one. The one choice validator of the
    project: the command lines pass ``what="terrain"``, the page ``what="terrain ="``."""
    if not isinstance(value, str) or value not in allowed:
        raise ValueError(f"{what} {shown(value)}: allowed are {', '.join(allowed)}")
    return value


def check_covers(table: Mapping, names, what: str) -> Mapping:
    """``table`` if its keys are exactly ``names`` (a per-gait table covers every gait), else
    a one-line ValueError naming what is missing and what is extra."""
    missing = [n for n in names if n not in table]
    extra = [k for k in table if k not in set(names)]
    if missing or extra:
        raise ValueError(f"{what}: missing {', '.join(map(str, missing)) or 'none'}; "
                         f"extra {', '.join(map(str, extra)) or 'none'}; allowed are exactly {', '.join(map(str, names))}")
    return table


def check_finite_fields(owner: object) -> None:
    """A one-line ValueError if a float field of the dataclass ``owner`` is not finite."""
    for field in fields(owner):  # type: ignore[arg-type]
        value = getattr(owner, field.name)
        if isinstance(value, float) and not math.isfinite(value):
            raise ValueError(f"{type(owner).__name__}.{field.name} = {value!r} must be a finite number")


def check_ranges(owner: object, limits: Mapping[str, tuple[float, float]]) -> None:
    """A one-line ValueError if an attribute of ``owner`` named in ``limits`` lies outside its [low, high]."""
    for name, (low, high) in limits.items():
        value = getattr(owner, name)
        if not low <= value <= high:
            raise ValueError(f"{name} = {value}: allowed range is [{low}, {high}]")


@dataclass(frozen=True)
class SteinConstants:
    """Constants of the Stein neuron, eq. (stein model); values from Table "network parameter"."""

    adaptation: float = -2000.0
    """Self-adaptation constant (paper: b)."""
    y_rate_per_s: float = 10.0
    """Rate constant of the y variable (paper: p)."""
    z_rate_per_s: float = 30.0
    """Rate constant of the z variable (paper: q)."""

    def __post_init__(self) -> None:
        check_finite_fields(self)
        if self.y_rate_per_s <= 0 or self.z_rate_per_s <= 0:
            raise ValueError(
                f"p = {self.y_rate_per_s}, q = {self.z_rate_per_s}: both rates must be > 0"
            )


@dataclass(frozen=True)
class Couplings:
    """Coupling strengths of the cube network, Table "network parameter" and Fig. "8neuron"(b)."""

    alpha: float = -0.15
    """Hip ring, top layer to top layer (paper: alpha)."""
    beta: float = -0.15
    """Knee ring, bottom layer to bottom layer (paper: beta)."""
    gamma: float = -0.6
    """Hip to knee, top to bottom (paper: gamma)."""
    delta: float = -0.1
    """Knee to hip, bottom to top (paper: delta)."""

    def __post_init__(self) -> None:
        check_finite_fields(self)
        check_ranges(self, {f.name: (-COUPLING_LIMIT, COUPLING_LIMIT) for f in fields(self)})

    def as_tuple(self) -> tuple[float, float, float, float]:
        return (self.alpha, self.beta, self.gamma, self.delta)


COUPLING_LIMIT = 2.0
"""Largest |coupling| the tools accept; the paper uses at most 0.6 (and sweeps gamma to -1)."""

BACKWARD_COUPLINGS = replace(Couplings(), gamma=Couplings().delta, delta=Couplings().gamma)
"""Backward walking: Table "network parameter" with gamma and delta exchanged (gamma = -0.1,
delta = -0.6), so the knee layer leads and the hip-knee phase reverses (the authors' released
implementation, example 7; the paper's section "Local symmetry" names gamma/delta as the
handle on that phase). Everything else is unchanged."""
NETWORK_SETTINGS: Mapping[str, Couplings] = MappingProxyType({"forward": Couplings(), "backward": BACKWARD_COUPLINGS})
"""The named coupling settings: the paper's (forward) and gamma/delta exchanged (backward)."""


def check_network_setting(name: str) -> Couplings:
    """The couplings of the setting ``name`` (NETWORK_SETTINGS), else a one-line ValueError."""
    return NETWORK_SETTINGS[check_choice(name, NETWORK_SETTINGS, "network setting")]


@dataclass(frozen=True)
class LayerDrive:
    """MLR parameters of one layer, eq. (driving signals) and Table "gait parameter"."""

    rate_per_s: float
    """Rate constant of x (paper: a^h or a^k)."""
    drive: float
    """Amplitude of the driving signal (paper: f^h or f^k)."""
    sine_gain: float
    """Relative amplitude of the MLR sinusoid (paper: k_1^h or k_1^k)."""
    sine_rad_per_s: float
    """Angular frequency of the MLR sinusoid (paper: k_2^h or k_2^k)."""

    def __post_init__(self) -> None:
        check_finite_fields(self)
        check_ranges(self, LAYER_LIMITS)


LAYER_LIMITS: Mapping[str, tuple[float, float]] = MappingProxyType(
    {
        "rate_per_s": (0.1, 100.0),  # a
        "drive": (0.0, 200.0),  # f
        "sine_gain": (0.0, 2.0),  # k1
        "sine_rad_per_s": (0.0, 200.0),  # k2
    }
)
"""Ranges the tools accept for the MLR parameters (the paper's values lie well inside)."""


@dataclass(frozen=True)
class GaitParams:
    """One column of Table "gait parameter": the MLR setting of a gait."""

    name: str
    hip: LayerDrive
    knee: LayerDrive
    paper_period_s: float
    """Period the paper reports for this gait (Table "gait parameter", last row)."""


def _gait(name, a_h, f_h, k1_h, k2_h, a_k, f_k, k1_k, k2_k, period_s) -> GaitParams:
    return GaitParams(
        name,
        LayerDrive(a_h, f_h, k1_h, k2_h),
        LayerDrive(a_k, f_k, k1_k, k2_k),
        period_s,
    )


# Table "gait parameter" (Table 4): a^h f^h k1^h k2^h | a^k f^k k1^k k2^k | period.
GAITS: Mapping[str, GaitParams] = MappingProxyType(
    {
        "walk": _gait("walk", 10, 40, 0.0, 0, 10, 40, 0.0, 0, 0.259),
        "trot": _gait("trot", 11, 41, 0.085, 56, 11, 41, 0.0, 0, 0.224),
        "pace": _gait("pace", 11, 41, 0.04, 54, 11, 41, 0.01, 54, 0.233),
        "bound": _gait("bound", 16, 50, 0.1, 59, 14, 45, 0.0, 0, 0.213),
        "pronk": _gait("pronk", 22, 65, 0.3, 60, 22, 65, 0.2, 60, 0.209),
    }
)

# Table "initial state": (x, y, z) of neurons 1..8, in paper order.
INITIAL_STATE_XYZ: tuple[tuple[float, float, float], ...] = (
    (1.0, 0.04, 0.016),  # neuron 1
    (1.0, 0.045, 0.018),  # neuron 2
    (0.8, 0.05, 0.02),  # neuron 3
    (1.0, 0.025, 0.014),  # neuron 4
    (1.0, 0.045, 0.018),  # neuron 5
    (0.8, 0.05, 0.02),  # neuron 6
    (1.0, 0.025, 0.014),  # neuron 7
    (1.0, 0.04, 0.016),  # neuron 8
)


def initial_state() -> np.ndarray:
    """The paper's initial state as an array of shape (3, 8): rows x, y, z; column i is neuron i+1."""
    return np.array(INITIAL_STATE_XYZ, dtype=float).T.copy()


# Table "coupling matrix": lambda[j][i] = 1 when neuron i receives from neuron j
# (row j, column i, both 1-based in the paper; 0-based here).
COUPLING_TABLE: tuple[tuple[int, ...], ...] = (
    (0, 0, 1, 0, 1, 0, 0, 0),
    (0, 0, 0, 1, 0, 1, 0, 0),
    (0, 1, 0, 0, 0, 0, 1, 0),
    (1, 0, 0, 0, 0, 0, 0, 1),
    (1, 0, 0, 0, 0, 0, 0, 1),
    (0, 1, 0, 0, 0, 0, 1, 0),
    (0, 0, 1, 0, 1, 0, 0, 0),
    (0, 0, 0, 1, 0, 1, 0, 0),
)

# Fig. "8neuron"(b): the cube. Rings are written as sequences of neurons,
# each sending to the next (and the last to the first).
TOP_RING = (1, 3, 2, 4)  # hip layer, 1 -> 3 -> 2 -> 4 -> 1
BOTTOM_RING = (5, 8, 6, 7)  # knee layer, 5 -> 8 -> 6 -> 7 -> 5
VERTICAL_PAIRS = ((1, 5), (2, 6), (3, 7), (4, 8))  # hip-knee pair of each leg, both directions

# Legs of the neurons (section "Eight-neuron network"): pairs 1/5 LH, 2/6 RH, 3/7 RF, 4/8 LF.
LEG_OF_PAIR = ("LH", "RH", "RF", "LF")


DEFAULT_DT_S = 1e-4
"""RK4 step the paper's authors use; outcomes measured here are unchanged up to 1e-3 s."""
MAX_DT_S = 1e-3
"""Largest step the tools accept."""


# ---------------------------------------------------------------------------
# Table "subgroup": H, K and H/K in D4 for each gait, and x_2..x_4 as shifts of x_1.


@dataclass(frozen=True)
class GaitSymmetry:
    """One row of Table "subgroup"."""

    gait: str
    H: str
    K: str
    H_over_K: str
    shifts: tuple[float, float, float]
    """phi_i with x_i(t) = x_1(t + phi_i) for neurons 2, 3, 4, in cycles (paper's columns)."""

    @property
    def lags(self) -> tuple[float, float, float]:
        """Phase lags of neurons 2, 3, 4 behind neuron 1, in cycles in [0, 1): (-phi_i) mod 1."""
        return tuple((-phi) % 1.0 for phi in self.shifts)  # type: ignore[return-value]


GAIT_SYMMETRIES: Mapping[str, GaitSymmetry] = MappingProxyType(
    {
        "walk": GaitSymmetry("walk", "Z4(omega)", "1", "Z4(omega)", (0.5, 0.25, 0.75)),
        "trot": GaitSymmetry("trot", "D2(k, omega^2)", "Z2(k)", "Z2(omega^2)", (0.5, 0.0, 0.5)),
        "pace": GaitSymmetry("pace", "D2(k, omega^2)", "Z2(k omega^2)", "Z2(k)", (0.5, 0.5, 0.0)),
        "bound": GaitSymmetry("bound", "D2(k, omega^2)", "Z2(omega^2)", "Z2(k)", (0.0, 0.5, 0.5)),
        "pronk": GaitSymmetry("pronk", "D4(k, omega)", "D4(k, omega)", "1", (0.0, 0.0, 0.0)),
    }
)

# Section 2 and eq. (generator difference): generators in cycle notation (1-based).
D4_GENERATORS = {"omega": "(1324)", "k": "(13)(24)"}
EIGHT_NEURON_GENERATORS = {
    "omega": "(1324)(5768)",
    "kappa": "(17)(35)(28)(46)",
    "lambda": "(15)(26)(37)(48)",
}


# ---------------------------------------------------------------------------
# Fig. "5gaits and perturbations"(f) and Fig. "phase relation": the paper's test settings.


@dataclass(frozen=True)
class PerturbationSchedule:
    """The four perturbations of Fig. "5gaits and perturbations"(f), on hip neurons 1-4."""

    constant_time_s: float = 11.0
    constant: float = 0.1
    """Added once to x1..x4 at constant_time_s (paper: "constant perturbation 0.1")."""
    random_time_s: float = 12.0
    random_amplitude: float = 0.08
    """One uniform draw in [-a, a] per hip neuron at random_time_s."""
    noise: tuple[tuple[float, float, float], ...] = ((13.0, 14.0, 0.008), (14.0, 15.0, 0.005))
    """(start_s, end_s, amplitude) of the two random noises."""


PERTURBATIONS = PerturbationSchedule()


@dataclass(frozen=True)
class GammaSweepClaim:
    """Fig. "phase relation" and section "Local symmetry": gamma swept with walk settings."""

    gamma_range: tuple[float, float] = (0.0, -1.0)
    stable_phase_range: tuple[float, float] = (0.25, 0.62)
    """Hip-knee phase of neurons 1 and 5 where the limit cycle is stable, cycles."""
    unstable_gammas: tuple[float, ...] = (-0.01, -0.53)
    """Values of gamma the paper names as giving no stable limit cycle."""


GAMMA_SWEEP_CLAIM = GammaSweepClaim()
