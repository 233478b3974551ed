"""Any thread: validation of what the page sends: numbers in a range, choices, flags, and the network's
values (layer drives, couplings, a Power Pair pulse, a Wait window), each bad value one line
naming it and what is allowed. Used by app.protocol.commands, app.protocol.feature_commands and the tabs."""

from __future__ import annotations

import math
from dataclasses import asdict, fields
from typing import Any

from cpg.paper import HIP_NEURONS, LAYER_LIMITS, Couplings, LayerDrive, check_choice, shown
from cpg.paper import DEFAULT_PULSE_CURVE, PULSE_CURVES, PULSE_LIMITS, PowerPairPulse

COUPLING_RANGE = (-1.0, 1.0)
"""The couplings alpha..delta the page accepts, the span of its sliders (the paper's values,
the gamma sweep and the backward walk lie inside; the library accepts up to
cpg.paper.constants.COUPLING_LIMIT)."""
LAYER_FIELDS = tuple(f.name for f in fields(LayerDrive))
COUPLING_FIELDS = tuple(f.name for f in fields(Couplings))


def number(name: str, value: Any, low: float, high: float) -> float:
    """value as a finite float in [low, high], else one line naming it and the range."""
    if isinstance(value, bool):
        raise ValueError(f"{name} = {shown(value)}: allowed range is [{low}, {high}]")
    try:
        parsed = float(value)
    except (TypeError, ValueError, OverflowError):  # OverflowError: an integer of 400 digits
        raise ValueError(f"{name} = {shown(value)}: allowed range is [{low}, {high}]") from None
    if not math.isfinite(parsed) or not low <= parsed <= high:
        raise ValueError(f"{name} = {shown(value)}: allowed range is [{low}, {high}]")
    return parsed


def flag(name: str, value: Any) -> bool:
    if not isinstance(value, bool):
        raise ValueError(f"{name} = {shown(value)}: allowed are true, false")
    return value


def check_layer(name: str, value: Any) -> LayerDrive:
    """A LayerDrive from a LayerDrive or a mapping of its four fields, each range-checked."""
    if isinstance(value, LayerDrive):
        value = asdict(value)
    if not isinstance(value, dict) or set(value) != set(LAYER_FIELDS):
        raise ValueError(f"{name} = {shown(value)}: give {', '.join(LAYER_FIELDS)}")
    return LayerDrive(**{k: number(f"{name}.{k}", value[k], *LAYER_LIMITS[k]) for k in LAYER_FIELDS})


def check_couplings(value: Any) -> Couplings:
    if isinstance(value, Couplings):
        value = asdict(value)
    if not isinstance(value, dict) or set(value) != set(COUPLING_FIELDS):
        raise ValueError(f"couplings = {shown(value)}: give {', '.join(COUPLING_FIELDS)}")
    return Couplings(
        **{k: number(k, value[k], *COUPLING_RANGE) for k in COUPLING_FIELDS}
    )


def check_pulse(value: Any) -> PowerPairPulse:
    """A PowerPairPulse from a pulse or a mapping of its fields ("curve" optional: the default)."""
    if isinstance(value, PowerPairPulse):
        value = asdict(value)
    keys = tuple(PULSE_LIMITS) + ("neurons",)
    if not isinstance(value, dict) or not set(keys) <= set(value) <= set(keys) | {"curve"}:
        raise ValueError(f"pulse = {shown(value)}: give {', '.join(keys)} (and optionally curve)")
    curve = check_choice(value.get("curve", DEFAULT_PULSE_CURVE), tuple(PULSE_CURVES), "pulse.curve =")
    neurons = value["neurons"]
    if (
        not isinstance(neurons, (list, tuple))
        or not neurons
        or any(isinstance(n, bool) or not isinstance(n, int) or n not in HIP_NEURONS for n in neurons)
        or len(set(neurons)) != len(neurons)
    ):
        raise ValueError(f"pulse.neurons = {shown(neurons)}: allowed are distinct hip neurons 1-4")
    shape = {k: number(f"pulse.{k}", value[k], *PULSE_LIMITS[k]) for k in PULSE_LIMITS}
    return PowerPairPulse(**shape, neurons=tuple(sorted(neurons)), curve=curve)


def check_window(value: Any) -> tuple[float, float]:
    if not isinstance(value, (list, tuple)) or len(value) != 2:
        raise ValueError(f"window = {shown(value)}: give [low, high] with 0 <= low <= high <= 2")
    low = number("window low", value[0], 0.0, 2.0)
    high = number("window high", value[1], 0.0, 2.0)
    if low > high:
        raise ValueError(f"window = {shown(value)}: need 0 <= low <= high <= 2")
    return (low, high)
