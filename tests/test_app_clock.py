"""app.simulation.clock.RealTimeClock: debt, catch-up cap, real-time factor.

The clock runs on a wall clock the test advances itself (:class:`WallClock`, passed as the
clock's ``now``): every figure asserted here follows from the simulated passes alone, not
from how fast this machine runs them."""

import math

from app.simulation.clock import IN_STEP_S, MAX_CATCHUP_S, RTF_WINDOW_S, RealTimeClock
from app.protocol.readout import Readout, readout_markdown


class WallClock:
    """Wall time that moves only when the test says so (seconds, any origin)."""

    def __init__(self, t_s: float = 1000.0):
        self.t_s = t_s

    def __call__(self) -> float:
        return self.t_s


class Simulation:
    """The physics thread's part: passes that owe the wall time since the last pass and pay
    whole chunks out of what the simulation can do (``credit_s`` of simulated time)."""

    def __init__(self, clock: RealTimeClock, wall: WallClock):
        self.clock, self.wall = clock, wall
        self.sim_t_s = self.credit_s = 0.0
        self.last_s = wall()

    def run(self, pay_fraction: float, seconds: float, tick_s: float = 0.02) -> float:
        """Passes every tick_s of wall time; the simulation can do pay_fraction of real time."""
        for _ in range(round(seconds / tick_s)):
            self.wall.t_s += tick_s
            self.credit_s += pay_fraction * tick_s * self.clock.speed
            self.one_pass()
        return self.sim_t_s

    def stall(self, seconds: float) -> None:
        """No pass for ``seconds`` of wall time (CPU starvation); the simulation could have done
        them, so the next pass catches up what the clock still owes."""
        self.wall.t_s += seconds
        self.credit_s += seconds * self.clock.speed

    def one_pass(self) -> float:
        now = self.wall()
        self.clock.owe(now - self.last_s)
        self.last_s = now
        done = 0.0
        while self.clock.chunk_due() and self.credit_s >= self.clock.chunk_s - 1e-12:
            self.clock.paid_chunk()
            self.credit_s -= self.clock.chunk_s
            done += self.clock.chunk_s
        self.sim_t_s += done
        self.clock.note_pass(now, self.sim_t_s, done)
        self.credit_s = min(self.credit_s, self.clock.chunk_s)  # a simulation cannot bank time ahead
        return done


def _clock(speed: float = 1.0, chunk_s: float = 0.01) -> tuple[RealTimeClock, WallClock]:
    wall = WallClock()
    return RealTimeClock(speed=speed, chunk_s=chunk_s, now=wall), wall


def test_rtf_is_one_in_step_and_the_true_rate_when_always_behind():
    in_step, wall = _clock()
    t = Simulation(in_step, wall).run(1.0, 1.2)
    assert abs(t - 1.2) < 0.011  # every wall second paid, to a chunk
    assert abs(in_step.rtf(t) - 1.0) < 0.1
    assert abs(in_step.rtf(t) - 1.0) < 0.02
    behind, wall = _clock()
    t = Simulation(behind, wall).run(0.5, 1.2)  # does half of real time: never in step
    rtf = behind.rtf(t)
    assert math.isfinite(rtf) and abs(rtf - 0.5) < 0.1  # the rate achieved, not "-" (issue 12)
    assert abs(rtf - 0.5) < 0.02
    assert "⚠ below 0.98" in readout_markdown(Readout(rtf=rtf))
    assert "⚠" not in readout_markdown(Readout(rtf=1.0))


def test_rtf_counts_the_speed_and_the_window():
    clock, wall = _clock(speed=2.0)
    sim = Simulation(clock, wall)
    t = sim.run(1.0, 1.0)  # two simulated seconds a wall second: in step at 2x
    assert abs(t - 2.0) < 0.011 and abs(clock.rtf(t) - 1.0) < 0.02
    t = sim.run(0.25, 3.0)  # then a quarter of 2x for longer than the window
    assert abs(clock.rtf(t) - 0.25) < 0.02  # the first second's rate left the window
    assert clock._passes[1][0] >= wall() - RTF_WINDOW_S - 0.02


def test_a_short_stall_is_caught_up_and_does_not_lower_the_rtf():
    clock, wall = _clock()
    sim = Simulation(clock, wall)
    sim.run(1.0, 1.0)
    sim.stall(0.2)  # shorter than IN_STEP_S
    assert 0.2 < IN_STEP_S
    assert clock.lag_s() < 0.02
    done = sim.one_pass()  # the pass after the stall pays the whole 0.2 s at once
    assert abs(done - 0.2) < 0.011 and clock.debt_s < clock.chunk_s and clock.dropped_s == 0.0
    assert abs(clock.lag_s() - 0.2) < 0.011  # how far behind it was at that pass's start
    t = sim.run(1.0, 0.5)
    assert abs(t - wall.t_s + 1000.0) < 0.011  # caught up: simulated time is wall time again
    assert abs(clock.rtf(t) - 1.0) < 0.02


def test_rtf_is_measured_between_passes_in_step_while_a_stall_is_caught_up():
    """The passes paying a short stall back are behind the clock: not the ends of the rtf."""
    clock, wall = _clock()
    sim = Simulation(clock, wall)
    sim.run(1.0, 1.0)
    wall.t_s += 0.2  # a stall of 0.2 s (< IN_STEP_S), after which the simulation pays half
    sim.credit_s = 0.1
    done = sim.one_pass()
    assert abs(done - 0.1) < 0.011 and not clock._passes[-1][3]  # still behind after this pass
    t = sim.sim_t_s
    assert abs(t / (wall.t_s - 1000.0) - 1.1 / 1.2) < 0.02  # the rate over all passes: lower
    assert abs(clock.rtf(t) - 1.0) < 0.02  # in step up to 0.2 s ago: the rate until then
    sim.credit_s = 0.2
    sim.one_pass()
    assert clock._passes[-1][3] and abs(clock.rtf(sim.sim_t_s) - 1.0) < 0.02  # caught up


def test_an_unpaid_stall_lowers_the_rtf_up_to_now():
    """Not in step for longer than IN_STEP_S: the wall time up to now counts."""
    clock, wall = _clock()
    sim = Simulation(clock, wall)
    t = sim.run(1.0, 1.5)
    assert abs(clock.rtf(t) - 1.0) < 0.02
    wall.t_s += 1.0  # no pass for a second, nothing simulated
    assert abs(clock.rtf(t) - 1.5 / 2.5) < 0.02  # 1.5 s simulated over 2.5 s of wall time
    wall.t_s -= 1.0 - 0.5 * IN_STEP_S  # within IN_STEP_S of the last pass: the passes alone
    assert abs(clock.rtf(t) - 1.0) < 0.02


def test_a_long_stall_is_dropped_not_owed():
    clock = RealTimeClock(speed=2.0, chunk_s=0.01, now=WallClock())
    clock.owe(5.0)
    assert clock.debt_s == MAX_CATCHUP_S * 2.0 and abs(clock.dropped_s - 4.0) < 1e-9
    clock.pause()
    assert clock.debt_s == 0.0 and math.isnan(clock.rtf(0.0))
    clock.step(0.05)
    clock.owe(10.0)  # paused: only the single step is owed
    assert abs(clock.debt_s - 0.05) < 1e-12


def test_a_stall_longer_than_the_cap_is_simulated_only_up_to_the_cap():
    clock, wall = _clock()
    sim = Simulation(clock, wall)
    sim.run(1.0, 1.0)
    sim.stall(3.0)
    done = sim.one_pass()
    assert abs(done - MAX_CATCHUP_S) < 0.011 and abs(clock.dropped_s - (3.0 - MAX_CATCHUP_S)) < 0.021
    assert clock.wait_s() > 0.0  # paid: not behind any more


def test_wait_s_is_the_time_to_the_next_chunk_and_a_pause_or_restart_forgets_the_passes():
    clock, wall = _clock(speed=0.5, chunk_s=0.01)
    assert abs(clock.wait_s() - 0.02) < 1e-12  # a chunk of 10 ms at half speed: 20 ms away
    clock.owe(0.01)  # half a chunk owed
    assert abs(clock.wait_s() - 0.01) < 1e-12
    clock.owe(0.01)
    assert clock.wait_s() == 0.0 and clock.chunk_due()
    sim = Simulation(clock, wall)
    t = sim.run(1.0, 1.0)
    assert math.isfinite(clock.rtf(t))
    clock.restart()
    assert math.isnan(clock.rtf(t)) and math.isnan(clock.lag_s())
    sim.run(1.0, 1.0)
    clock.pause()
    assert math.isnan(clock.rtf(sim.sim_t_s)) and clock.wait_s() == 0.05
