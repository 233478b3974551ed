"""Issue 26 on the page: a real dashboard, a real headless Chromium (Playwright). Every wait is a
hang guard on an element or on server-side state; no wall-clock limit is asserted."""

from __future__ import annotations

import time

import pytest

from conftest import require, wait_until

from app.screenshot import CHROMIUM, CHROMIUM_ARGS


@pytest.fixture(scope="module")
def live():
    require(module="playwright")
    require(executable=CHROMIUM)
    from playwright.sync_api import sync_playwright

    from app.server import Dashboard, free_port

    dashboard = Dashboard(port=free_port(), log=lambda line: None, live_intervals=False).start()
    try:
        with sync_playwright() as pw:
            browser = pw.chromium.launch(executable_path=CHROMIUM, args=list(CHROMIUM_ARGS), headless=True)
            try:
                yield dashboard, browser
            finally:
                browser.close()
    finally:
        dashboard.stop()


@pytest.fixture(scope="module")
def page(live):
    dashboard, browser = live
    page = browser.new_page(viewport={"width": 1400, "height": 900})
    page.goto(dashboard.url)
    page.get_by_text("Gait seen:").first.wait_for(timeout=120_000)
    wait_until(lambda: len(dashboard.server.get_clients()) >= 1, 60, "the page's client on the server")
    page.get_by_role("tab", name="Network").wait_for(timeout=120_000)
    yield page
    page.close()


def _labelled(page, label: str, inner: str):
    """The widget ``inner`` (an xpath step) beside the label ``label`` in viser's GUI."""
    return page.locator(f"xpath=//label[normalize-space()='{label}']/ancestor::div[contains(@class,'mantine-Flex-root')]"
                        f"[1]//{inner}").first


@pytest.mark.browser
def test_arrow_keys_on_a_focused_slider_do_not_steer(live, page):
    """Defect 1: two ArrowLeft presses on the focused gamma slider move gamma only; the Steering
    stays at 0. With nothing focused the arrows still steer."""
    from app.protocol import commands as cmd
    from cpg.paper.constants import Couplings

    dashboard, _ = live
    loop, view = dashboard.loop, dashboard.view
    for command in (cmd.SetCouplings(Couplings()), cmd.Reset("trot"), cmd.Play()):
        dashboard.commands.put(command)
    wait_until(lambda: loop.sim.network.gait == "trot" and loop.features.turn == 0.0, 60, "trot, straight")
    page.get_by_role("tab", name="Network").click(force=True, no_wait_after=True, timeout=60_000)
    gamma = _labelled(page, "gamma", "*[@role='slider'][@aria-valuenow='-0.6']")
    gamma.focus(timeout=60_000)
    t_key = time.perf_counter()
    page.keyboard.press("ArrowLeft")
    page.keyboard.press("ArrowLeft")
    # the sliders' command is debounced (0.8 s quiet): a hotkey's SetTurn would have come first
    wait_until(lambda: abs(loop.sim.network.couplings.gamma - (-0.62)) < 1e-9, 60, "gamma -0.62 in the network")
    applied = [name for _, when, name in list(loop.applied_log) if when >= t_key]
    assert "SetTurn" not in applied, applied
    assert loop.features.turn == 0.0
    assert view.drive.tab.turn.value == 0.0
    # Nothing focused: the arrows are the steering hotkeys (left: the turn input +0.25).
    page.evaluate("() => document.activeElement && document.activeElement.blur()")
    page.keyboard.press("ArrowLeft")
    wait_until(lambda: loop.features.turn == 0.25, 60, "turn +0.25 after the left arrow with nothing focused")
    page.keyboard.press("ArrowUp")
    wait_until(lambda: loop.features.turn == 0.0, 60, "straight after the up arrow")
    assert abs(loop.sim.network.couplings.gamma - (-0.62)) < 1e-9  # the gamma slider did not take them
