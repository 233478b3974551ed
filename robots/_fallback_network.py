"""Minimal stand-in for cpg.live.LiveNetwork (immediate gait switch only), used until cpg.live exists."""

from __future__ import annotations

from collections import deque

from cpg.constants import DEFAULT_DT_S, GAIT_NAMES
from cpg.network import gait_params
from cpg.stream import Stepper


class FallbackNetwork:
    def __init__(self, gait: str = "walk", dt_s: float = DEFAULT_DT_S):
        if gait not in GAIT_NAMES:
            raise ValueError(f"gait {gait!r}: allowed are {', '.join(GAIT_NAMES)}")
        self.dt_s = dt_s
        self.reset(gait)

    def reset(self, gait: str | None = None) -> None:
        if gait is not None:
            self.gait = gait
        self.stepper = Stepper(gait_params(self.gait), self.dt_s)
        self.status = "idle"
        self.events = deque(maxlen=100)

    def command(self, target: str, plan=None) -> None:
        if target not in GAIT_NAMES:
            raise ValueError(f"gait {target!r}: allowed are {', '.join(GAIT_NAMES)}")
        self.gait = target
        self.stepper.set_params(gait_params(target), restart_clock=True)

    def advance(self, span_s: float, record_every: int = 1):
        return self.stepper.advance(span_s, record_every)

    @property
    def t_s(self) -> float:
        return self.stepper.t_s

    @property
    def x(self):
        return self.stepper.x
