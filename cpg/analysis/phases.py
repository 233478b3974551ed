"""Every neuron's phase behind neuron 1, read as the gait classifier reads the hip neurons
(cpg.analysis.classify, steps 1-4 of its definition applied to all eight columns): the dashboard's phase
wheel and stacked lanes (issue 11). Shares the classifier's window and crossings (its private
helpers, one implementation)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .classify import CLASSIFIER, ClassifierSettings, check_trace, lag_behind, window_crossings


@dataclass(frozen=True)
class NeuronPhases:
    """Every neuron's phase against neuron 1 over the classifier's window (steps 1-4 applied
    to all columns: the hip columns' lags are :class:`GaitReading`'s)."""

    lags: tuple[float, ...]
    """Lag of each column behind column 0 (neuron 1: 0), cycles in [0, 1); nan if none."""
    crossings_s: tuple[np.ndarray, ...]
    """Upward mid-level crossings of each column inside the window (step 3), seconds."""
    levels: tuple[float, ...]
    """Mid-level of each column over the window (step 2)."""
    period_s: float
    """Mean period of neuron 1 over the window; nan if no rhythm."""


def neuron_phases(t_s: np.ndarray, x: np.ndarray, settings: ClassifierSettings = CLASSIFIER) -> NeuronPhases:
    """Phases of every column of x (m, k), column 0 being neuron 1 (e.g. neurons 1-8), read
    as :func:`classify` reads the hip neurons; all nan when the trace has no rhythm."""
    t, xs = check_trace(t_s, x, False, columns=None)
    k = xs.shape[2]
    swing_ok, crossings, level = window_crossings(t, xs, settings)
    nan = (math.nan,) * k
    c = crossings[0]
    c1 = c[0][-(int(settings.n_cycles) + 1):]
    if not swing_ok[0] or c1.size < 2:
        return NeuronPhases(nan, tuple(np.asarray(ci) for ci in c), tuple(float(v) for v in level[0]), math.nan)
    periods = np.diff(c1)
    lags = [0.0]
    for ci in c[1:]:
        behind = lag_behind(c1, periods, ci)
        lags.append(math.nan if behind is None else behind[0])
    return NeuronPhases(tuple(lags), tuple(np.asarray(ci) for ci in c), tuple(float(v) for v in level[0]),
                        float(periods.mean()))
