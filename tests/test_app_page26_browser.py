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


def _live_map(loop, target: str):
    """A real live map (app.simulation.intervals.LiveIntervals, its worker process, 32 command
    times at the live step) for the paused loop's network and ``target``, handed over as the
    loop's interval thread hands it (Handover.intervals)."""
    from app.protocol import commands as cmd
    from app.simulation.intervals import LiveIntervals, map_request

    loop.commands.put(cmd.Pause())  # the network snapshot is read while the loop waits
    wait_until(lambda: not loop.clock.playing, 60, "the run paused")
    time.sleep(0.5)  # the loop's pass in progress ends
    request = map_request(loop.sim.network, cmd.SetProbe(target))
    loop.commands.put(cmd.Play())  # the plots (and with them the map) are pushed while the run plays
    reports = []
    worker = LiveIntervals(reports.append, stages=(32,), preview=None).start()
    try:
        worker.request(request)
        wait_until(lambda: reports and reports[-1].finished, 300, f"the live map of -> {target}")
    finally:
        worker.stop()
    assert not reports[-1].error, reports[-1].error
    wait_until(lambda: loop.network_rows.newest_t() is not None, 60, "rows to plot")
    loop.handover.intervals = reports[-1]
    return reports[-1]


@pytest.mark.browser
def test_found_interval_button_takes_only_the_pair_in_force(live, page):
    """Defect 3: with only another pair's map (walk -> bound) the button is disabled and says so, a
    click changes nothing; the map of the pair set on the page (walk -> trot) enables it and the
    click takes that map's interval."""
    from app.protocol import commands as cmd
    from cpg.paper.constants import Couplings

    dashboard, _ = live
    loop, view = dashboard.loop, dashboard.view
    tab = view.gait_tab
    tab.use_edited.value = False
    tab.pair_target.value = "trot"
    for command in (cmd.SetCouplings(Couplings()), cmd.Reset("walk"), cmd.SetProbe("trot"), cmd.Play()):
        dashboard.commands.put(command)
    wait_until(lambda: loop.sim.network.gait == "walk" and loop.sim.t_s > 1.0, 60, "1 s of walk")
    page.get_by_role("tab", name="Gait").click(force=True, no_wait_after=True, timeout=120_000)
    page.get_by_text("Wait interval of F(x1)").first.click(force=True, no_wait_after=True, timeout=120_000)
    button = page.get_by_role("button", name="Use the interval found live")
    button.wait_for(timeout=120_000)

    stale = _live_map(loop, "bound")
    from app.protocol.text import literal

    note = tab.use_found_note
    wait_until(lambda: literal("the live map is for walk -> bound") in note.content, 60, "the note on the stale map")
    page.get_by_text("the live map is for walk", exact=False).first.wait_for(timeout=60_000)
    wait_until(lambda: button.is_disabled(), 60, "the button disabled")
    before = (tab.window_lo.value, tab.window_hi.value)
    button.click(force=True, no_wait_after=True, timeout=60_000)
    view.sender.say("marker")  # nothing the click could have done is pending after this line's message
    page.get_by_text("marker").first.wait_for(timeout=60_000)
    assert (tab.window_lo.value, tab.window_hi.value) == before and not tab.use_edited.value
    assert stale.request.target == "bound"

    current = _live_map(loop, "trot")
    assert current.best is not None  # walk -> trot at the paper's couplings has a successful interval
    wait_until(lambda: literal("the live map of walk -> trot") in note.content, 60, "the note on the current map")
    page.get_by_text("the live map of walk", exact=False).first.wait_for(timeout=60_000)
    wait_until(lambda: button.is_enabled(), 60, "the button enabled")
    button.click(force=True, no_wait_after=True, timeout=60_000)
    lo, hi = current.best.as_window()
    wait_until(lambda: (tab.window_lo.value, tab.window_hi.value) == pytest.approx((lo, hi), abs=1e-9), 60,
               "the found interval in the window fields")
    assert tab.use_edited.value
