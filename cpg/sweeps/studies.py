"""Studies: outcome maps over a grid of network parameters, pulses, strategies and windows
(issue 10). Pure: the grid, the plan and run of each grid point, and the study's maps from
the tasks' rows; the command lines (:mod:`cpg.edge.study_cli`, ``robots study``) run the tasks.

A grid is a list of axes ``NAME=LO:HI:N`` (N evenly spaced values, ends included) or
``NAME=V1,V2,...``; a grid point is one value per axis. Axes: the couplings of Table
"network parameter" (alpha, beta, gamma, delta), the Power Pair's [R_P, T_P, eta_R, eta_F]
(Appendix C), the strategy (S.1-S.4), the Wait window of F(x1) (``LO-HI``), the pulse edges,
and the MLR parameters of each layer of the source or the target gait (eq. (driving signals),
Table "gait parameter"): ``target_f_h`` is the target's f^h, ``source_k2_k`` the source's k_2^k.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, replace
from typing import Sequence

import numpy as np

from ..paper.constants import COUPLING_LIMIT, GAITS, LAYER_LIMITS, Couplings, GaitParams, check_gait

from ..paper.strategies import PULSE_CURVES, STRATEGY_NAMES, TransitionPlan
from ..transitions.plans import plan_for

COUPLING_AXES = ("alpha", "beta", "gamma", "delta")
PULSE_AXES = {"R_P": "gain_ratio", "T_P": "duration_s", "eta_R": "rise_fraction", "eta_F": "fall_fraction"}
"""Grid names of the pulse (the paper's symbols) and the PowerPairPulse fields they set."""
CHOICE_AXES = {"strategy": STRATEGY_NAMES, "pulse_curve": tuple(PULSE_CURVES)}
MLR_FIELDS = {"a": "rate_per_s", "f": "drive", "k1": "sine_gain", "k2": "sine_rad_per_s"}
"""The paper's MLR symbols (a, f, k_1, k_2 of eq. (driving signals)) and the LayerDrive fields."""
MLR_AXES = {f"{side}_{sym}_{layer}": (side, "hip" if layer == "h" else "knee", field)
            for side in ("source", "target") for layer in ("h", "k") for sym, field in MLR_FIELDS.items()}
"""Grid names of the MLR parameters per gait and layer, e.g. ``target_f_h`` (the target's f^h):
(which gait, which layer, the LayerDrive field)."""
NETWORK_AXES = (*COUPLING_AXES, *PULSE_AXES, "strategy", "window", "pulse_curve", *MLR_AXES)
MAX_AXIS_VALUES = 10_000


@dataclass(frozen=True)
class GridAxis:
    name: str
    values: tuple


def parse_axis(text: str, allowed: Sequence[str] = NETWORK_AXES, choices: dict | None = None) -> GridAxis:
    """One ``NAME=LO:HI:N`` or ``NAME=V1,V2,...`` (ValueError naming the value and what is allowed)."""
    choices = {**CHOICE_AXES, **(choices or {})}
    usage = f"grid {text!r}: allowed NAME=LO:HI:N or NAME=V1,V2,... with NAME one of {', '.join(allowed)}"
    name, eq, spec = text.partition("=")
    name, spec = name.strip(), spec.strip()
    if not eq or name not in allowed or not spec:
        raise ValueError(usage)
    if name in choices:
        values = tuple(v.strip() for v in spec.split(","))
        bad = [v for v in values if v not in choices[name]]
        if bad:
            raise ValueError(f"grid {name}={bad[0]!r}: allowed are {', '.join(choices[name])}")
        return GridAxis(name, values)
    if name == "window":
        out = []
        for item in spec.split(","):
            lo, dash, hi = item.strip().partition("-")
            try:
                w = (float(lo), float(hi))
            except ValueError:
                w = None
            if not dash or w is None or not 0.0 <= w[0] <= w[1] <= 2.0:
                raise ValueError(f"grid window {item.strip()!r}: allowed LO-HI with 0 <= LO <= HI <= 2 (F(x1))")
            out.append(w)
        return GridAxis(name, tuple(out))
    try:
        if ":" in spec:
            lo, hi, n = spec.split(":")
            n_values = int(n)
            if not 1 <= n_values <= MAX_AXIS_VALUES:
                raise ValueError
            values = tuple(float(v) for v in np.round(np.linspace(float(lo), float(hi), n_values), 12))
        else:
            values = tuple(float(v) for v in spec.split(","))
    except ValueError:
        raise ValueError(usage + f" (N a whole number 1-{MAX_AXIS_VALUES})") from None
    if not all(math.isfinite(v) for v in values):
        raise ValueError(f"grid {name}: values must be finite numbers")
    if name in COUPLING_AXES:
        bad = [v for v in values if abs(v) > COUPLING_LIMIT]
        if bad:
            raise ValueError(f"grid {name} = {bad[0]:g}: allowed range is [{-COUPLING_LIMIT:g}, {COUPLING_LIMIT:g}]")
    if name in MLR_AXES:
        lo, hi = LAYER_LIMITS[MLR_AXES[name][2]]
        bad = [v for v in values if not lo <= v <= hi]
        if bad:
            raise ValueError(f"grid {name} = {bad[0]:g}: allowed range is [{lo:g}, {hi:g}]")
    return GridAxis(name, values)


def parse_grid(texts: Sequence[str], allowed: Sequence[str] = NETWORK_AXES, choices: dict | None = None) -> list[GridAxis]:
    """The axes of a grid, one :func:`parse_axis` each (``--grid`` given several times)."""
    return [parse_axis(t, allowed, choices) for t in texts]


def grid_points(axes: Sequence[GridAxis]) -> list[dict]:
    """Every combination of the axes' values (the first axis slowest); one empty point without axes."""
    names = [a.name for a in axes]
    if len(set(names)) != len(names):
        raise ValueError(f"grid: axis {next(n for n in names if names.count(n) > 1)} given twice")
    return [dict(zip(names, combo)) for combo in itertools.product(*(a.values for a in axes))]


def point_label(point: dict) -> str:
    """A grid point as text, e.g. ``gamma=-0.5,strategy=switch`` (part of its trials' keys)."""
    def fmt(v):
        if isinstance(v, tuple):
            return f"{v[0]!r}-{v[1]!r}"
        return repr(v) if isinstance(v, float) else str(v)

    return ",".join(f"{k}={fmt(v)}" for k, v in point.items()) or "base"


def point_plan(source: str, target: str, point: dict, pulse_curve: str | None = None) -> TransitionPlan:
    """The plan at a grid point: the paper's for the pair, with the point's strategy, window,
    pulse values and pulse edges (one-line ValueError where they do not fit the strategy)."""
    strategy = point.get("strategy")
    window = point.get("window")
    plan = plan_for(source, target, strategy, window=window,
                    pulse_curve=point.get("pulse_curve", pulse_curve))
    shape = {PULSE_AXES[k]: v for k, v in point.items() if k in PULSE_AXES}
    if shape:
        if plan.pulse is None:
            raise ValueError(f"grid {', '.join(k for k in point if k in PULSE_AXES)}: the strategy {plan.strategy} of "
                             f"{source} -> {target} has no pulse (allowed with power_pair, wait_power_pair)")
        plan = replace(plan, pulse=replace(plan.pulse, **shape))
    return plan


def point_couplings(point: dict, base: Couplings = Couplings()) -> Couplings:
    """The couplings at a grid point (Table "network parameter" where the point sets none)."""
    return replace(base, **{k: float(v) for k, v in point.items() if k in COUPLING_AXES})


def point_gaits(source: str, target: str, point: dict) -> dict[str, GaitParams | None]:
    """The source's and the target's MLR settings at a grid point, as TransitionRun's
    ``source_gait`` and ``target_gait`` (None where the point sets no MLR axis of that gait:
    Table "gait parameter")."""
    out: dict[str, GaitParams | None] = {}
    for side, name in (("source", source), ("target", target)):
        edits = [(MLR_AXES[k], v) for k, v in point.items() if k in MLR_AXES and MLR_AXES[k][0] == side]
        gait = None
        if edits:
            gait = GAITS[check_gait(name)]
            for (_, layer, field), value in edits:
                gait = replace(gait, **{layer: replace(getattr(gait, layer), **{field: float(value)})})
        out[f"{side}_gait"] = gait
    return out


def rate_summary(success: np.ndarray, late_success: np.ndarray | None, verdicts: dict) -> dict:
    n = int(success.size)
    return {"n_trials": n, "early_rate": float(success.mean()) if n else math.nan,
            "late_rate": math.nan if late_success is None or not n else float(late_success.mean()),
            "verdicts": verdicts}
