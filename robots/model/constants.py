"""Robot constants: the Go1 joints, the neuron-to-joint assignment, leg lengths, limits, controller.

Joint limits and efforts are read from the URDF of the installed example-robot-data
package (:func:`robots.model.assets.go1_urdf_path`), so they are what the model says.
Paper section "Physical simulation": neurons 1-4 drive the hip flexion joints of
LH, RH, RF, LF; neurons 5-8 drive the knees of the same legs; hip abduction is locked.
"""

from __future__ import annotations

import functools
import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass, fields
from types import MappingProxyType
from typing import Mapping

import numpy as np

from cpg.paper import COMMAND_START_S, GAIT_NAMES, LEG_OF_PAIR, TRANSITION_PAIRS, check_covers

from .assets import go1_urdf_path

# Paper leg names (LEG_OF_PAIR: LH, RH, RF, LF) -> Go1 leg prefixes.
PAPER_LEG_TO_GO1: Mapping[str, str] = MappingProxyType({"LH": "RL", "RH": "RR", "RF": "FR", "LF": "FL"})
"""The paper's left/right hind/fore names and the Go1's: LH is Go1's rear-left (RL), and so on."""
LEGS: tuple[str, ...] = tuple(PAPER_LEG_TO_GO1[leg] for leg in LEG_OF_PAIR)
"""Go1 legs in the order of neuron pairs (1,5), (2,6), (3,7), (4,8): RL, RR, FR, FL."""

JOINT_KINDS = ("hip", "thigh", "calf")
"""Go1 names: hip = abduction/adduction (locked at 0), thigh = hip flexion, calf = knee."""
JOINTS: tuple[str, ...] = tuple(f"{leg}_{kind}_joint" for leg in ("FR", "FL", "RR", "RL") for kind in JOINT_KINDS)
"""All 12 revolute joints of the Go1, by URDF name."""
ABDUCTION_JOINTS: tuple[str, ...] = tuple(f"{leg}_hip_joint" for leg in LEGS)
THIGH_JOINTS: tuple[str, ...] = tuple(f"{leg}_thigh_joint" for leg in LEGS)
CALF_JOINTS: tuple[str, ...] = tuple(f"{leg}_calf_joint" for leg in LEGS)

NEURON_TO_JOINT: Mapping[int, str] = MappingProxyType(
    {**{i + 1: THIGH_JOINTS[i] for i in range(4)}, **{i + 5: CALF_JOINTS[i] for i in range(4)}}
)
"""Neuron (1-based) -> the joint it drives: 1-4 hip flexion (thigh), 5-8 knee (calf)."""
DRIVEN_JOINTS: tuple[str, ...] = tuple(NEURON_TO_JOINT[n] for n in range(1, 9))
"""The eight driven joints in neuron order (0-based index i is neuron i+1)."""

THIGH_LENGTH_M = 0.213
"""Hip-flexion axis to knee axis (URDF calf joint origin z = -0.213)."""
CALF_LENGTH_M = 0.213
"""Knee axis to foot centre (URDF foot joint origin z = -0.213)."""
FOOT_RADIUS_M = 0.02
"""Collision sphere of the foot (URDF)."""


@dataclass(frozen=True)
class JointLimit:
    lower_rad: float
    upper_rad: float
    effort_nm: float
    velocity_rad_per_s: float


def _read_joint_limits() -> Mapping[str, JointLimit]:
    root = ET.parse(go1_urdf_path()).getroot()
    limits = {}
    for joint in root.iter("joint"):
        if joint.get("type") != "revolute":
            continue
        lim = joint.find("limit")
        limits[joint.get("name")] = JointLimit(
            float(lim.get("lower")), float(lim.get("upper")), float(lim.get("effort")), float(lim.get("velocity"))
        )
    return MappingProxyType(limits)


@functools.lru_cache(maxsize=None)
def _urdf_constants() -> dict:
    limits = _read_joint_limits()
    lower = np.array([limits[j].lower_rad for j in DRIVEN_JOINTS])
    upper = np.array([limits[j].upper_rad for j in DRIVEN_JOINTS])
    lower.flags.writeable = upper.flags.writeable = False
    return {"JOINT_LIMITS": limits, "DRIVEN_LOWER_RAD": lower, "DRIVEN_UPPER_RAD": upper}


def __getattr__(name: str):
    """Constants read from the URDF, parsed on first use, not at import (PEP 562):

    * ``JOINT_LIMITS`` -- limits of the 12 revolute joints (Mapping[str, JointLimit]).
    * ``DRIVEN_LOWER_RAD`` / ``DRIVEN_UPPER_RAD`` -- lower / upper limits of the eight driven
      joints, neuron order (0-based index i is neuron i+1), read-only arrays.
    """
    values = _urdf_constants() if name in ("JOINT_LIMITS", "DRIVEN_LOWER_RAD", "DRIVEN_UPPER_RAD") else None
    if values is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    return values[name]


@dataclass(frozen=True)
class ControllerGains:
    """Joint torque PD loop: tau = kp (q* - q) - kd dq/dt, clipped to the URDF effort.

    Computed in Python at every physics step and applied with TORQUE_CONTROL, so
    the stiffness does not depend on the physics time step (unlike PyBullet's
    POSITION_CONTROL, whose gain acts as kp*error/dt).
    """

    kp_nm_per_rad: float = 80.0
    kd_nm_s_per_rad: float = 1.5
    abduction_position_gain: float = 1.0
    """Hip abduction is not in the PD loop: it is locked at 0 by PyBullet's POSITION_CONTROL
    constraint (this gain, force limit = URDF effort)."""

    def __post_init__(self) -> None:
        for f in fields(self):
            v = getattr(self, f.name)
            if not (math.isfinite(v) and v >= 0):
                raise ValueError(f"{f.name} = {v}: must be a finite number >= 0")


DEFAULT_GAINS = ControllerGains()

FOOT_FRICTION = 0.8
"""Lateral friction of the feet; the ground's is 1.0 and Bullet multiplies the two (0.8 in contact)."""
GROUND_FRICTION = 1.0

FALL_HEIGHT_M = 0.12
"""Fall rule: trunk centre of mass below this height ..."""
FALL_TILT_RAD = 1.0
"""... or |roll| or |pitch| beyond this angle."""

STAND_POSE_RAD: Mapping[str, float] = MappingProxyType({"hip": 0.0, "thigh": 0.76, "calf": -2.08})
"""Standing pose: the centre of the linear mapping of eq. (eq.mapping) (hip 0.76, knee -2.08)."""

MAPPING_NAMES = ("linear", "fitted", "top_layer")
"""Neuron-to-joint mappings (robots.mapping.mappings): eq. (eq.mapping), the fitted library, the top layer with IK."""


STEERING_SIDE: Mapping[str, int] = MappingProxyType({"linear": -1, "fitted": 1, "top_layer": 1})
"""Which side's excursion a left turn shortens, per mapping: 1 the left side, -1 the right.
Measured (docs/robots-reproduction.md, "Steering"): shortening the left side turns the fitted
and top-layer trots left (+191 and +216 degrees in 10 s at turn 1) but the linear trot right
(-217 degrees): its stride pushes on the other part of the swing. So a turn input means the
same direction with every mapping."""


def check_mapping(name: str) -> str:
    """``name`` if it is one of MAPPING_NAMES, else a one-line ValueError naming the allowed ones."""
    if name not in MAPPING_NAMES:
        raise ValueError(f"mapping {name!r}: allowed are {', '.join(MAPPING_NAMES)}")
    return name


GAITS_AND_STAND: tuple[str, ...] = ("stand",) + tuple(GAIT_NAMES)
"""What a run may be asked to do: stand still or one of the five gaits."""

# Table "Speed_Simulation" (Table 5): speed and its std of the five gaits in the paper's PyBullet runs.
PAPER_SPEED_M_PER_S: Mapping[str, tuple[float, float]] = MappingProxyType(check_covers(
    {"walk": (0.42, 0.11), "trot": (0.91, 0.07), "pace": (0.75, 0.05), "bound": (0.82, 0.42), "pronk": (1.56, 0.27)},
    GAIT_NAMES, "Table 5 speeds"))
"""gait -> (mean speed, std of speed) in m/s, paper Table 5."""

# Table "success rate" (Table 6): success in percent, keyed by (gait before, gait after).
PAPER_SUCCESS_PERCENT: Mapping[tuple[str, str], float] = MappingProxyType(check_covers(
    {
        ("trot", "walk"): 98.8, ("pace", "walk"): 96.2, ("bound", "walk"): 98.0, ("pronk", "walk"): 99.0,
        ("walk", "trot"): 100.0, ("pace", "trot"): 100.0, ("bound", "trot"): 100.0, ("pronk", "trot"): 99.8,
        ("walk", "pace"): 100.0, ("trot", "pace"): 100.0, ("bound", "pace"): 100.0, ("pronk", "pace"): 100.0,
        ("walk", "bound"): 97.0, ("trot", "bound"): 86.8, ("pace", "bound"): 90.0, ("pronk", "bound"): 71.8,
        ("walk", "pronk"): 100.0, ("trot", "pronk"): 98.6, ("pace", "pronk"): 96.0, ("bound", "pronk"): 92.2,
    },
    TRANSITION_PAIRS, "Table 6 success rates"))
TABLE6_COMMAND_WINDOW_S = (COMMAND_START_S, COMMAND_START_S + 1.0)
"""Table 6: transitions commanded over 10-11 s (the paper: 500 command times, 0.02 s apart)."""
