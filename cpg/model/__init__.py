"""The network itself: the vector field of eqs. (stein model) and (driving signals)
(:mod:`.network`), the Power Pair pulse (:mod:`.pulse`), RK4 (:mod:`.integrate`: the numpy
reference and the compiled batched kernel of :mod:`._kernel`) and one trial streamed span by
span (:mod:`.stream`). Pure: arrays in, arrays out."""

from __future__ import annotations

from .integrate import integrate, integrate_reference, rk4_step, simulate
from .network import driving_signal, gait_params, stack_params, vector_field
from .pulse import curve_code, pulse_drive, pulse_envelope
from .stream import Stepper

__all__ = [
    "Stepper", "curve_code", "driving_signal", "gait_params", "integrate",
    "integrate_reference", "pulse_drive", "pulse_envelope", "rk4_step", "simulate",
    "stack_params", "vector_field",
]
