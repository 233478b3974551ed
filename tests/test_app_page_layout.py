"""Issue 12's page defects, measured in the page itself (headless Chromium through Playwright,
a real dashboard): buttons that stay put under changing text, the scene and the plots at
small windows, the cube's labels on their spheres, messages held while paused, the F(x1)
legend. At one software-rendered frame a second, waits poll the page or the server."""

from __future__ import annotations

import time

import pytest

from conftest import require, wait_until as _wait

from app.screenshot import CHROMIUM, CHROMIUM_ARGS


@pytest.fixture(scope="module")
def live():
    """One dashboard (live map off: 2 cores) and one headless Chromium for this module."""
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


def _open(live, width: int, height: int):
    dashboard, browser = live
    page = browser.new_page(viewport={"width": width, "height": height})
    page.goto(dashboard.url)
    page.get_by_text("Gait seen:").first.wait_for(timeout=120_000)
    page.locator("canvas").first.wait_for(timeout=120_000)
    return page


def _boxes(page, names) -> dict:
    return {name: page.get_by_role("button", name=name, exact=True).first.bounding_box(timeout=60_000)
            for name in names}


@pytest.mark.browser
def test_no_message_or_readout_change_moves_a_button(live):
    """The buttons under the readout and the message line (target gaits; Pause and Reset in
    the Run tab) stay within 1 px while a long rejection is shown and the readout grows (a
    transition's status, the lag warning): both are blocks of fixed height."""
    from app import commands as cmd

    dashboard, _ = live
    loop, view = dashboard.loop, dashboard.view
    page = _open(live, 1400, 900)
    try:
        for command in (cmd.Reset("walk"), cmd.Play()):
            dashboard.commands.put(command)
        page.get_by_text("Gait seen: walk").first.wait_for(timeout=120_000)
        gait_buttons = ("walk", "trot", "bound", "Cancel transition")
        before = _boxes(page, gait_buttons)
        readout_before = page.locator("p", has_text="Gait seen:").first.inner_text()
        long = ("Input rejected: " + "a long rejection that wraps over several lines of the control panel " * 4)
        view.say(long)
        page.get_by_text("Input rejected: a long rejection", exact=False).first.wait_for(timeout=60_000)
        dashboard.commands.put(cmd.Transition("trot"))
        _wait(lambda: loop.readout.transition != "idle", 30, "a transition in the readout")
        page.get_by_text("(commanded at t =", exact=False).first.wait_for(timeout=60_000)
        after = _boxes(page, gait_buttons)
        assert "commanded at" in page.locator("p", has_text="Gait seen:").first.inner_text() != readout_before
        for name in gait_buttons:
            assert abs(after[name]["y"] - before[name]["y"]) <= 1 and abs(after[name]["x"] - before[name]["x"]) <= 1, \
                (name, before[name], after[name])

        page.get_by_role("tab", name="Run").click(force=True, no_wait_after=True, timeout=60_000)
        run_buttons = ("pause", "reset")
        before = _boxes(page, run_buttons)
        view.say("short")
        page.get_by_text("short", exact=True).first.wait_for(timeout=60_000)
        moved = _boxes(page, run_buttons)
        view.say(long + " (again)")
        page.get_by_text("(again)", exact=False).first.wait_for(timeout=60_000)
        again = _boxes(page, run_buttons)
        for name in run_buttons:
            for box in (moved, again):
                assert abs(box[name]["y"] - before[name]["y"]) <= 1, (name, before[name], box[name])
    finally:
        page.close()
