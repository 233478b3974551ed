"""Simulation thread: simulated time locked to wall time, and the real-time factor it achieves.

The physics thread owes ``speed`` simulated seconds per wall second (plus any single
steps asked for while paused) and pays the debt in chunks. A stall (CPU starvation by a
browser on the same machine) is caught up afterwards, up to :data:`MAX_CATCHUP_S` of
wall time; a longer stall is dropped and counted (``dropped_s``), so the run never
spirals.

Real-time factor (:meth:`RealTimeClock.rtf`): simulated seconds advanced over the last
:data:`RTF_WINDOW_S` of wall time, divided by those wall seconds times the speed, both
ends taken at passes that ended in step with the clock (1.0: the simulation keeps up; a
stall caught up within 0.25 s does not lower it, a longer one does). The lag
(:meth:`RealTimeClock.lag_s`) is the most wall time the simulation was behind the clock
in that window.
"""

from __future__ import annotations

import collections
import math
import time
from typing import Callable

MAX_CATCHUP_S = 1.0
"""Most wall time of simulation owed after a stall (caught up at several times real
time); a longer stall is dropped (counted in ``dropped_s``) so the loop never spirals."""
RTF_WINDOW_S = 2.0
IN_STEP_S = 0.25
"""A pass this long ago or longer without being in step counts the wall time up to now."""


class RealTimeClock:
    """The debt of simulated time and the passes that paid it.

    ``now``: the wall clock, seconds (default ``time.perf_counter``, the clock the physics
    thread passes its pass times in); a test gives a clock it advances itself."""

    def __init__(self, speed: float, chunk_s: float, now: Callable[[], float] = time.perf_counter):
        self.now = now
        self.speed = float(speed)
        self.chunk_s = float(chunk_s)
        self.playing = True
        self.debt_s = 0.0
        self.dropped_s = 0.0
        """Wall time of stalls longer than MAX_CATCHUP_S, not simulated."""
        self._pending_step_s = 0.0
        self._passes: collections.deque = collections.deque()  # (wall_s, sim_s, lag_s, in_step)

    def play(self) -> None:
        if not self.playing:
            self._passes.clear()  # the pause is no time the simulation owed
        self.playing = True

    def pause(self) -> None:
        self.playing = False
        self.debt_s = 0.0

    def set_speed(self, speed: float) -> None:
        if speed != self.speed:
            self._passes.clear()
        self.speed = float(speed)

    def step(self, span_s: float) -> None:
        """Owe ``span_s`` of simulated time once (a single step, also while paused)."""
        self._pending_step_s += span_s

    def restart(self) -> None:
        """A reset: the passes so far say nothing about the new run."""
        self._passes.clear()

    def owe(self, wall_elapsed_s: float) -> None:
        """Add what ``wall_elapsed_s`` of wall time owes, capped at MAX_CATCHUP_S of wall time."""
        owed = self._pending_step_s
        self._pending_step_s = 0.0
        if self.playing:
            owed += max(wall_elapsed_s, 0.0) * self.speed
        self.debt_s += owed
        cap = MAX_CATCHUP_S * self.speed + (owed if not self.playing else 0.0)
        if self.debt_s > cap:
            self.dropped_s += (self.debt_s - cap) / self.speed
            self.debt_s = cap

    def chunk_due(self) -> bool:
        return self.debt_s >= self.chunk_s - 1e-12

    def paid_chunk(self) -> None:
        self.debt_s -= self.chunk_s

    def note_pass(self, wall_start_s: float, sim_t_s: float, done_s: float) -> None:
        """A pass that started at ``wall_start_s`` and paid ``done_s``, ending at ``sim_t_s``."""
        if not self.playing:
            return
        now = self.now()
        lag_s = (self.debt_s + done_s) / self.speed  # behind the clock at the start of this pass
        in_step = self.debt_s < self.chunk_s
        # The debt was owed up to the start of this pass: that is the clock time the
        # simulated time now matches (the pass itself may be preempted for a while).
        self._passes.append((wall_start_s, sim_t_s, lag_s, in_step))
        while len(self._passes) > 2 and self._passes[1][0] < now - RTF_WINDOW_S:
            self._passes.popleft()

    def wait_s(self) -> float:
        """How long the physics thread may sleep before the next chunk is due (0: behind)."""
        if not self.playing:
            return 0.05
        if self.debt_s >= self.chunk_s:
            return 0.0
        return (self.chunk_s - self.debt_s) / self.speed

    def rtf(self, sim_t_s: float) -> float:
        """Simulated over wall seconds in the last RTF_WINDOW_S while playing, over the speed.

        ``sim_t_s``: the simulated time now. Passes in step with the clock are the ends when
        there are two; a simulation that never catches up is measured over all its passes.
        NaN right after a reset or a pause.
        """
        if not self.playing:
            return math.nan
        passes = list(self._passes)
        w = [e for e in passes if e[3]]
        if len(w) < 2 or w[-1][0] - w[0][0] < 0.5:
            w = passes  # never in step (always behind): the rate actually achieved
        if len(w) < 2 or w[-1][0] - w[0][0] < 0.5:
            return math.nan
        (wall0, sim0, _, _), (wall1, sim1, _, _) = w[0], w[-1]
        now = self.now()
        if now - wall1 > IN_STEP_S:  # not in step for a while: count the wall time up to now
            wall1, sim1 = now, sim_t_s
        return (sim1 - sim0) / ((wall1 - wall0) * self.speed)

    def lag_s(self) -> float:
        """Most wall time the simulation was behind the clock over the window (NaN: no data)."""
        w = list(self._passes)
        return max(e[2] for e in w) if w and self.playing else math.nan
