"""app.simulation.intervals: the live successful intervals, computed in a real worker process."""

from __future__ import annotations

import multiprocessing
import threading
import time
from dataclasses import replace

import numpy as np

from cpg.paper.constants import Couplings
from cpg.transitions.live import LiveNetwork
from cpg.sweeps.outcome_maps import live_map_tasks, map_from_rows, plan_without_wait
from cpg.transitions.plans import plan_for
from cpg.sweeps.tasks import run_serially
from cpg.transitions.runner import SourceStart

from app.protocol.live_map import MapRequest, predicted_outcome
from app.simulation.intervals import LIVE_RUN, LiveIntervals, prediction_text


def _request(net: LiveNetwork, target: str, strategy: str) -> MapRequest:
    start = SourceStart(np.array(net.stepper.state[0]), net.stepper.params, net.stepper.step_index)
    plan = plan_for(net.gait, target, strategy)
    return MapRequest(start, net.gait, target, plan.strategy, plan.window, plan.pulse, net.pulse_curve, net.couplings,
                      float(net.hip.drive))


def _collect(worker_stages, requests):
    reports, done = [], threading.Event()

    def report(p):
        reports.append(p)
        if p.finished and p.request is requests[-1]:
            done.set()

    worker = LiveIntervals(report, stages=worker_stages).start()
    try:
        for r in requests:
            worker.request(r)
        assert done.wait(120), [p.text() for p in reports[-3:]]
        pids = {p.pid for p in multiprocessing.active_children()}
    finally:
        worker.stop()
    return reports, pids


def test_the_workers_map_is_cpgs_map_and_a_newer_request_replaces_the_older():
    """walk -> trot from a live walk at 3 s: the worker's 32-command map (after a coarse 16)
    gives the outcomes and F values of cpg.sweeps.outcome_maps for the same snapshot; a walk -> pace
    request put first is replaced before it finishes; stopping leaves no worker process."""
    net = LiveNetwork("walk")
    net.advance(3.0, record_every=1000)
    older, newer = _request(net, "pace", "switch"), _request(net, "trot", "wait_switch")
    reports, pids = _collect((16, 32), [older, newer])
    final = reports[-1]
    assert final.request is newer and final.done == final.total == 32 and not final.error
    assert not any(p.finished and p.request is older for p in reports)
    assert [p.done for p in reports if p.request is newer and p.total == 32][-1] == 32
    plan = plan_without_wait("walk", "trot", "wait_switch", None, "authors")
    settle, tasks = live_map_tasks(newer.start, plan, 32, LIVE_RUN)
    m = map_from_rows(plan, [r for part in run_serially(tasks) for r in part], settle, LIVE_RUN)
    assert LIVE_RUN.late_after_s == 10.0 and final.outcome_map.late_after_s == 10.0  # both checks, as cpg windows
    assert final.outcome_map.outcome == m.outcome and final.outcome_map.late_outcome == m.late_outcome
    assert np.allclose(final.outcome_map.f_at_command, m.f_at_command, rtol=0, atol=1e-9)
    assert final.best is not None and 1.4 < final.best.low < final.best.high < 1.8  # near Appendix C's [1.52, 1.70]
    time.sleep(0.5)
    assert not pids & {p.pid for p in multiprocessing.active_children()}  # the worker is gone

    lo, hi = newer.window  # Appendix C's window of the plan the next command runs
    f_exec = net.f_x1 if lo <= net.f_x1 <= hi else lo
    expected = predicted_outcome(final, f_exec)
    assert expected in ("trot", "pace") or expected.startswith("(")
    late = final.outcome_map.late_outcome[final.outcome_map.nearest_trial(f_exec)]
    assert prediction_text(final, net, "trot").endswith(f"; the map predicts {expected} at 4 s, {late} at 10 s")
    assert prediction_text(final, net, "pace") == ""  # a map of another pair says nothing
    assert "gamma -0.6" in final.text() and "32 of 32 commands" in final.text()
    assert newer.couplings == Couplings()


def test_a_quick_preview_comes_first_and_the_exact_map_replaces_it():
    """The first map reported is the preview: 128 command times at a 1 ms step from the snapshot
    moved onto that grid, equal to cpg's map of the same tasks, said in the text; the exact maps
    at the live 0.1 ms step replace it only once they hold as many commands (a 32-command exact
    stage does not), and the last one shown is the exact 128-command map."""
    net = LiveNetwork("walk")
    net.advance(3.0, record_every=1000)
    request = _request(net, "trot", "switch")
    reports, _ = _collect((32, 128), [request])
    maps = [p for p in reports if p.outcome_map is not None]
    first = maps[0]
    assert first.preview and first.map_dt_s == 1e-3 and first.outcome_map.n_trials == 128 and first.done == 0
    assert "preview of 128 commands at dt 1 ms" in first.text() and "0 of 128 commands" in first.text()
    run = replace(LIVE_RUN, dt_s=1e-3)
    plan = plan_without_wait("walk", "trot", "switch")
    settle, tasks = live_map_tasks(request.start.on_grid(1e-4, 1e-3), plan, 128, run)
    m = map_from_rows(plan, [r for part in run_serially(tasks) for r in part], settle, run)
    assert first.outcome_map.outcome == m.outcome and first.outcome_map.late_outcome == m.late_outcome
    after_32 = [p for p in reports if p.total == 32 and p.done == 32]
    assert after_32 and all(p.preview and p.outcome_map.n_trials == 128 for p in after_32)
    final = reports[-1]
    assert final.finished and not final.preview and final.outcome_map.n_trials == 128
    assert final.map_dt_s == request.dt_s == 1e-4 and "preview" not in final.text()


def test_stopping_mid_map_ends_at_once_and_kills_the_worker():
    """A server stopped while the worker is in the middle of a long chunk does not wait for it:
    when stop() returns its thread has ended and the worker process is gone, and no further
    report arrives. (How long stop() takes is a figure of bench/bench_shutdown.py.)"""
    net = LiveNetwork("walk")
    net.advance(3.0, record_every=1000)
    reports = []

    def report(p):
        reports.append(p)

    worker = LiveIntervals(report, stages=(2048,)).start()  # one stage of many chunks: minutes of work
    try:
        worker.request(_request(net, "trot", "wait_switch"))
        deadline = time.time() + 60
        while time.time() < deadline and not multiprocessing.active_children():
            time.sleep(0.05)
        pids = {p.pid for p in multiprocessing.active_children()}
        assert pids, "the worker process never started"
        time.sleep(2.0)  # inside the first chunks
    finally:
        worker.stop()
    # stop() gives up on its thread after its timeout: ended, it did not wait for the chunk, whose
    # process stop() terminated (a process still alive now would have been left to finish it).
    assert not worker._thread.is_alive(), "stop() returned with the map's thread still running"
    assert not pids & {p.pid for p in multiprocessing.active_children()}, "stop() left the worker process running"
    assert not any(p.finished for p in reports)
    time.sleep(0.5)
    assert not pids & {p.pid for p in multiprocessing.active_children()}
    n = len(reports)
    time.sleep(1.0)
    assert len(reports) == n and not any(p.error for p in reports)
