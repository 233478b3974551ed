"""The dashboard in a real headless Chromium (Playwright) against a real viser server.

Software WebGL draws about one frame a second here: every wait is on an element or on
server-side state, never a fixed sleep for the page.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
import pytest

from conftest import require

CHROMIUM = "/usr/bin/chromium"
CHROMIUM_ARGS = [
    "--headless=new", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
    "--disable-component-update", "--disable-sync", "--no-first-run", "--disable-dev-shm-usage",
    "--enable-unsafe-swiftshader",
]
SCREENSHOT = Path(__file__).resolve().parent.parent / "static" / "screenshot.png"


def _wait(predicate, timeout_s: float, what: str):
    deadline = time.time() + timeout_s
    while time.time() < deadline:
        value = predicate()
        if value:
            return value
        time.sleep(0.05)
    raise AssertionError(f"timed out after {timeout_s} s waiting for {what}")


def _hip_knee_lag(rows: np.ndarray) -> float:
    """Phase of x5 behind x1 in cycles, from the upward mid-level crossings."""
    t, x1, x5 = rows[:, 0], rows[:, 1], rows[:, 5]

    def ups(x):
        level = 0.5 * (x.max() + x.min())
        i = np.flatnonzero((x[:-1] < level) & (x[1:] >= level))
        return t[i] + (level - x[i]) / (x[i + 1] - x[i]) * (t[i + 1] - t[i])

    a, b = ups(x1), ups(x5)
    period = np.median(np.diff(a))
    lags = [((b[b >= s][0] - s) / period) % 1.0 for s in a[:-1] if np.any(b >= s)]
    return float(np.median(lags))


@pytest.mark.browser
def test_dashboard_in_chromium():
    require(module="playwright")
    require(executable=CHROMIUM)
    from playwright.sync_api import sync_playwright

    from app.server import Dashboard, free_port

    t_start = time.perf_counter()
    dashboard = Dashboard(port=free_port(), log=lambda line: None).start()
    loop = dashboard.loop
    try:
        with sync_playwright() as pw:
            browser = pw.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS, headless=True)
            try:
                page = browser.new_page(viewport={"width": 1400, "height": 900})
                page.goto(dashboard.url)
                page.get_by_text("Gait seen:").first.wait_for(timeout=60_000)
                page.locator("canvas").first.wait_for(timeout=60_000)
                t_page = time.perf_counter() - t_start
                assert len(dashboard.server.get_clients()) == 1

                # The controls are there.
                for gait in ("walk", "trot", "pace", "bound", "pronk"):
                    assert page.get_by_role("button", name=gait, exact=True).count() == 1
                for tab in ("Gait", "Network", "Run", "Export"):
                    assert page.get_by_role("tab", name=tab).count() == 1

                # Walk, then trot: the classifier's readout becomes trot and the base moves.
                page.get_by_text("Gait seen: walk").first.wait_for(timeout=60_000)
                page.get_by_role("button", name="trot", exact=True).click(force=True, no_wait_after=True, timeout=60_000)
                _wait(lambda: loop.sim.network.gait == "trot", 30, "the network to take trot")
                page.get_by_text("Gait seen: trot").first.wait_for(timeout=60_000)
                x_trot = loop.robot_rows.last(0.0)[-1, 1:3].copy()
                _wait(lambda: np.linalg.norm(loop.robot_rows.last(0.0)[-1, 1:3] - x_trot) > 0.1, 30,
                      "the robot's base to move 10 cm")

                # gamma: the slider at the paper's -0.6, moved to its minimum from the keyboard.
                lag_before = _hip_knee_lag(loop.network_rows.last(2.0))
                page.get_by_role("tab", name="Network").click(force=True, no_wait_after=True, timeout=60_000)
                gamma = page.locator('[role="slider"][aria-valuenow="-0.6"]')
                assert gamma.count() == 1
                gamma.first.focus(timeout=60_000)
                t_key = time.perf_counter()
                page.keyboard.press("Home")
                _wait(lambda: loop.sim.network.couplings.gamma == -1.0, 30, "gamma = -1 in the network")
                slider_latency_s = time.perf_counter() - t_key
                t_changed = loop.sim.t_s
                _wait(lambda: loop.network_rows.last(0.0)[-1, 0] > t_changed + 3.0, 60, "3 s of new network")
                lag_after = _hip_knee_lag(loop.network_rows.last(1.5))
                assert abs(lag_after - lag_before) > 0.02, (lag_before, lag_after)  # Fig. "phase relation"
                page.get_by_text("Gait seen:").first.wait_for(timeout=60_000)

                SCREENSHOT.parent.mkdir(exist_ok=True)
                page.screenshot(path=str(SCREENSHOT), timeout=120_000)
                assert SCREENSHOT.stat().st_size > 20_000
                print(f"\npage with robot {t_page:.1f} s; slider -> network {slider_latency_s * 1000:.0f} ms "
                      f"(browser, key press to network; server put->applied max {max(loop.latencies_s) * 1000:.1f} ms); RTF {loop.rtf():.3f}; frames {loop.frames}, "
                      f"pose pushes {loop.pose_pushes}, plot pushes {loop.plot_pushes} in {loop.sim.t_s:.1f} s sim; "
                      f"hip-knee lag {lag_before:.3f} -> {lag_after:.3f}")
                assert loop.alive and loop.readout.message == ""
            finally:
                browser.close()
    finally:
        dashboard.stop()
