"""app.page.roles: presenter and viewer pages, on a real viser server with real headless Chromium."""

from __future__ import annotations

import threading
import time

import pytest

from conftest import require, wait_until

from app.page.roles import REFUSED, VIEWER_NOTICE, ControlToken, Gate, Roles, check_control_mode, presenter_url
from app.screenshot import CHROMIUM, CHROMIUM_ARGS



def test_token_url_and_mode_checks():
    token = ControlToken("abc_DEF-123")
    assert presenter_url("http://127.0.0.1:8080", token) == \
        "http://127.0.0.1:8080/?websocket=ws://127.0.0.1:8080/control/abc_DEF-123"
    assert token.matches("/control/abc_DEF-123") and token.matches("/control/abc_DEF-123/")
    for path in (None, "", "/", "/control/abc", "/control/abc_DEF-1234", "/x/control/abc_DEF-123"):
        assert not token.matches(path), path
    assert ControlToken.new() != ControlToken.new() and len(ControlToken.new().value) >= 16
    with pytest.raises(ValueError, match="control = 'everyone': allowed are all, presenter"):
        check_control_mode("everyone")


@pytest.mark.browser
def test_a_viewer_page_is_refused_and_a_presenter_page_is_not(server):
    require(module="playwright")
    require(executable=CHROMIUM)
    from playwright.sync_api import sync_playwright

    roles = Roles(server, mode="presenter")
    gate = Gate(roles)
    clicks, values = [], []
    lock = threading.Lock()
    button = server.gui.add_button("Pause")
    slider = server.gui.add_slider("Speed", min=0.0, max=4.0, step=0.5, initial_value=1.0)
    gate.click(button, lambda e: clicks.append(e.client_id))

    def on_value(e):
        with lock:
            values.append((e.client_id, slider.value))

    gate.update(slider, on_value)
    base = f"http://127.0.0.1:{server.get_port()}"
    with sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=CHROMIUM, args=list(CHROMIUM_ARGS), headless=True)
        try:
            viewer = browser.new_page()
            viewer.goto(base)
            viewer.get_by_text(VIEWER_NOTICE[1]).wait_for(timeout=60_000)
            presenter = browser.new_page()
            presenter.goto(presenter_url(base, roles.token))
            presenter.get_by_role("button", name="Pause").wait_for(timeout=60_000)
            wait_until(lambda: roles.counts() == (1, 1), 30, "one presenter and one viewer")
            assert presenter.get_by_text(VIEWER_NOTICE[1]).count() == 0

            viewer.get_by_role("button", name="Pause").click(timeout=60_000)
            viewer.get_by_text(REFUSED).wait_for(timeout=30_000)
            presenter.get_by_role("button", name="Pause").click(timeout=60_000)
            wait_until(lambda: len(clicks) == 1, 30, "the presenter's click")
            time.sleep(0.5)  # a refused click would have arrived before the presenter's
            assert len(clicks) == 1

            viewer.locator('[role="slider"]').first.focus(timeout=60_000)
            viewer.keyboard.press("End")  # the viewer moves the slider to 4: refused, put back
            viewer.get_by_text(REFUSED).first.wait_for(timeout=30_000)
            wait_until(lambda: slider.value == 1.0 and viewer.locator('[role="slider"][aria-valuenow="1"]').count() == 1,
                  30, "the viewer's slider put back to 1")
            presenter.locator('[role="slider"]').first.focus(timeout=60_000)
            presenter.keyboard.press("End")
            wait_until(lambda: slider.value == 4.0, 30, "the presenter's value in force")
            with lock:
                from_pages = [(cid, v) for cid, v in values if cid is not None]
                assert from_pages and all(roles.may_control(cid) and v == 4.0 for cid, v in from_pages), values

            presenter.reload()  # the token stays in the address: still a presenter
            presenter.get_by_role("button", name="Pause").wait_for(timeout=60_000)
            wait_until(lambda: roles.counts() == (1, 1), 30, "the reloaded presenter")
            assert "websocket=" in presenter.url
        finally:
            browser.close()


@pytest.mark.browser
def test_in_presenter_mode_a_viewer_cannot_pause_the_dashboard_and_the_presenter_can():
    """The real dashboard with control for the presenter: a viewer page's Pause is refused on its
    page and the simulation runs on; the page opened with the presenter's URL pauses it."""
    require(module="playwright")
    require(executable=CHROMIUM)
    from playwright.sync_api import sync_playwright

    from app.server import Dashboard, free_port

    dashboard = Dashboard(port=free_port(), log=lambda line: None, live_intervals=False, control="presenter").start()
    loop = dashboard.loop
    assert dashboard.url != dashboard.viewer_urls[0] and dashboard.roles.token.value in dashboard.url
    try:
        with sync_playwright() as pw:
            browser = pw.chromium.launch(executable_path=CHROMIUM, args=list(CHROMIUM_ARGS), headless=True)
            try:
                viewer = browser.new_page(viewport={"width": 1400, "height": 900})
                viewer.goto(dashboard.viewer_urls[0])
                viewer.get_by_text(VIEWER_NOTICE[1]).wait_for(timeout=60_000)
                viewer.get_by_text("Gait seen:").first.wait_for(timeout=60_000)
                presenter = browser.new_page(viewport={"width": 1400, "height": 900})
                presenter.goto(dashboard.url)
                presenter.get_by_text("Gait seen:").first.wait_for(timeout=60_000)
                wait_until(lambda: dashboard.roles.counts() == (1, 1), 30, "one presenter and one viewer")
                assert presenter.get_by_text(VIEWER_NOTICE[1]).count() == 0

                viewer.get_by_role("tab", name="Run").click(force=True, no_wait_after=True, timeout=60_000)
                viewer.get_by_role("button", name="pause", exact=True).click(force=True, no_wait_after=True,
                                                                             timeout=60_000)
                viewer.get_by_text(REFUSED).wait_for(timeout=30_000)  # said by the gate: the click has arrived
                t_refused_s = loop.sim.t_s
                wait_until(lambda: loop.sim.t_s > t_refused_s + 1.0, 60, "the simulation to run on after the viewer's Pause")
                assert loop.clock.playing
                assert "Pause" not in [name for _, _, name in list(loop.applied_log)]

                presenter.get_by_role("tab", name="Run").click(force=True, no_wait_after=True, timeout=60_000)
                presenter.get_by_role("button", name="pause", exact=True).click(force=True, no_wait_after=True,
                                                                                timeout=60_000)
                wait_until(lambda: not loop.clock.playing, 30, "the presenter's Pause")
                assert "Pause" in [name for _, _, name in list(loop.applied_log)]
                viewer.get_by_text("paused at 1x").first.wait_for(timeout=60_000)  # the viewer sees it live
                t_paused_s = loop.sim.t_s
                time.sleep(1.0)  # server-side: a running loop advances 1 s of simulated time meanwhile
                assert loop.sim.t_s == t_paused_s
                assert presenter.get_by_text(REFUSED).count() == 0
            finally:
                browser.close()
    finally:
        dashboard.stop()
    assert not loop.alive


def test_every_control_of_the_page_goes_through_the_gate_but_the_downloads(urdf, server):
    """Each input widget of the dashboard (every tab, the Drive tab's follower choice among them)
    has only Gate-wrapped callbacks (app.page.roles: presenters only), except the per-page downloads
    and the export span that roles.py's docstring lists as not gated. Reads viser 1.1's private
    handle registry (no public one): this test fails, not passes, if that changes."""
    from app.protocol import commands as cmd
    from app.page.gui import DashboardView
    from app.protocol.settings import Settings

    DashboardView(server, cmd.Commands(), Settings(), urdf)
    not_gated = {"Download probe log CSV", "Download probe log as a trial store", "Last N seconds", "Download CSV",
                 "Download CSV before the last reset", "Download settings JSON"}
    handles = list(server.gui._gui_input_handle_from_uuid.values())
    labels = {h.label for h in handles}
    assert {"Steered by", "Follow the figure-eight", "Steering", "Terrain"} <= labels
    assert not_gated <= labels
    for h in handles:
        names = [getattr(c, "__qualname__", repr(c)) for c in h._impl.update_cb]
        if h.label in not_gated:
            continue
        assert names and all(n.startswith("Gate.") for n in names), (h.label, names)
