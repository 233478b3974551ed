"""app.simulation.clock.RealTimeClock: debt, catch-up cap, real-time factor."""

import math
import time

from app.simulation.clock import MAX_CATCHUP_S, RealTimeClock
from app.protocol.readout import Readout, readout_markdown


def _run(clock: RealTimeClock, pay_fraction: float, seconds: float, tick_s: float = 0.02) -> float:
    """Passes every tick_s of wall time; the simulation can do pay_fraction of real time."""
    sim_t_s = credit_s = 0.0
    last = time.perf_counter()
    end = last + seconds
    while time.perf_counter() < end:
        time.sleep(tick_s)
        now = time.perf_counter()
        clock.owe(now - last)
        credit_s += pay_fraction * (now - last) * clock.speed
        last = now
        done = 0.0
        while clock.chunk_due() and credit_s >= clock.chunk_s:
            clock.paid_chunk()
            credit_s -= clock.chunk_s
            done += clock.chunk_s
        sim_t_s += done
        clock.note_pass(now, sim_t_s, done)
    return sim_t_s


def test_rtf_is_one_in_step_and_the_true_rate_when_always_behind():
    in_step = RealTimeClock(speed=1.0, chunk_s=0.01)
    t = _run(in_step, 1.0, 1.2)
    assert abs(in_step.rtf(t) - 1.0) < 0.1
    behind = RealTimeClock(speed=1.0, chunk_s=0.01)
    t = _run(behind, 0.5, 1.2)  # does half of real time: never in step
    rtf = behind.rtf(t)
    assert math.isfinite(rtf) and abs(rtf - 0.5) < 0.1  # the rate achieved, not "-" (issue 12)
    assert "⚠ below 0.98" in readout_markdown(Readout(rtf=rtf))
    assert "⚠" not in readout_markdown(Readout(rtf=1.0))


def test_a_long_stall_is_dropped_not_owed():
    clock = RealTimeClock(speed=2.0, chunk_s=0.01)
    clock.owe(5.0)
    assert clock.debt_s == MAX_CATCHUP_S * 2.0 and abs(clock.dropped_s - 4.0) < 1e-9
    clock.pause()
    assert clock.debt_s == 0.0 and math.isnan(clock.rtf(0.0))
    clock.step(0.05)
    clock.owe(10.0)  # paused: only the single step is owed
    assert abs(clock.debt_s - 0.05) < 1e-12
