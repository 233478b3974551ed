"""The dashboard in a real headless Chromium (Playwright) against a real viser server.

Software WebGL draws about one frame a second here: every wait is on an element or on
server-side state, never a fixed sleep for the page.
"""

from __future__ import annotations

import re
import time
from pathlib import Path

import numpy as np
import pytest

from conftest import require, wait_until

from app.screenshot import CHROMIUM, CHROMIUM_ARGS  # the one home of the browser flags




def _hip_knee_lag(rows: np.ndarray) -> float:
    """Phase of x5 behind x1 in cycles, at the fundamental of x1 (Hann-windowed FFT)."""
    t, x1, x5 = rows[:, 0], rows[:, 1] - rows[:, 1].mean(), rows[:, 5] - rows[:, 5].mean()
    window = np.hanning(len(t))
    s1, s5 = np.fft.rfft(x1 * window), np.fft.rfft(x5 * window)
    k = int(np.argmax(np.abs(s1[1:]))) + 1
    return float(((np.angle(s1[k]) - np.angle(s5[k])) / (2 * np.pi)) % 1.0)


def _cycle_distance(a: float, b: float) -> float:
    return abs((a - b + 0.5) % 1.0 - 0.5)


def _dismiss_toasts(page) -> None:
    """Close viser's notifications (e.g. "Software WebGL rendering detected") before a screenshot."""
    toasts = page.locator(".mantine-Notification-root")
    for k in range(toasts.count()):
        close = toasts.nth(k).locator("button")
        if close.count():
            close.first.click(force=True, no_wait_after=True, timeout=30_000)
    page.get_by_text("Software WebGL rendering detected").wait_for(state="detached", timeout=30_000)


@pytest.fixture(scope="module")
def live():
    """One dashboard and one headless Chromium for every browser test of this module."""
    require(module="playwright")
    require(executable=CHROMIUM)
    from playwright.sync_api import sync_playwright

    from app.server import Dashboard, free_port

    t_start = time.perf_counter()
    # The live map (a worker process) is off here: on 2 cores beside the physics and a
    # software-rendered page it would slow every test; test_successful_intervals_... has its own.
    dashboard = Dashboard(port=free_port(), log=lambda line: None, live_intervals=False).start()
    try:
        with sync_playwright() as pw:
            browser = pw.chromium.launch(executable_path=CHROMIUM, args=list(CHROMIUM_ARGS), headless=True)
            try:
                yield dashboard, browser, t_start
            finally:
                browser.close()
    finally:
        dashboard.stop()
    assert not dashboard.loop.alive


@pytest.fixture(scope="module")
def page(live):
    """The first page, loaded once (a page load under software WebGL costs seconds)."""
    dashboard, browser, t_start = live
    page = browser.new_page(viewport={"width": 1400, "height": 900})
    page.goto(dashboard.url)
    page.get_by_text("Gait seen:").first.wait_for(timeout=60_000)
    page.locator("canvas").first.wait_for(timeout=60_000)
    page.t_page_s = time.perf_counter() - t_start
    yield page
    page.close()


@pytest.mark.browser
def test_dashboard_in_chromium(live, page, tmp_path):
    dashboard, _, _ = live
    loop = dashboard.loop
    # the websocket may register a moment after the page has drawn (seen under load)
    wait_until(lambda: len(dashboard.server.get_clients()) >= 1, 30, "the page's client on the server")
    assert len(dashboard.server.get_clients()) == 1
    assert loop.sim.mapping == "fitted"  # the paper's mapping-function library by default

    # The controls are there.
    for gait in ("walk", "trot", "pace", "bound", "pronk"):
        assert page.get_by_role("button", name=gait, exact=True).count() == 1
    for tab in ("Gait", "Network", "Run", "Export"):
        assert page.get_by_role("tab", name=tab).count() == 1

    # Walk, then trot: the classifier's readout becomes trot and the base moves.
    page.get_by_text("Gait seen: walk").first.wait_for(timeout=60_000)
    page.get_by_role("button", name="trot", exact=True).click(force=True, no_wait_after=True, timeout=60_000)
    wait_until(lambda: loop.sim.network.gait == "trot", 30, "the network to take trot")
    x_trot = loop.robot_rows.last(0.0)[-1, 1:3].copy()
    page.get_by_text("Gait seen: trot").first.wait_for(timeout=60_000)
    wait_until(lambda: np.linalg.norm(loop.robot_rows.last(0.0)[-1, 1:3] - x_trot) > 0.1, 30,
          "the robot's base to move 10 cm")

    # A screenshot (as `python -m app.screenshot` takes the README's): paused (so labels
    # and meshes of a slow software-rendered page agree), toasts closed, two fresh frames.
    from app.protocol import commands as cmd

    dashboard.commands.put(cmd.Pause())
    page.get_by_text("paused at 1x").first.wait_for(timeout=60_000)
    _dismiss_toasts(page)
    page.evaluate("() => new Promise(r => requestAnimationFrame(() => requestAnimationFrame(r)))")
    shot = tmp_path / "dashboard.png"
    page.screenshot(path=str(shot), timeout=120_000)
    assert shot.stat().st_size > 20_000
    dashboard.commands.put(cmd.Play())

    # gamma: the slider at the paper's -0.6, moved to its maximum +1 from the keyboard; an
    # excitatory hip-to-knee coupling moves the hip-knee phase (Fig. "phase relation":
    # measured here from about 0.72 to about 0.15 of a cycle in trot).
    lag_before = _hip_knee_lag(loop.network_rows.last(2.0))
    # gamma = +1 drives the Go1 backwards and it may fall; no automatic reset meanwhile
    # (a reset would clear the traces and restart the network this compares).
    dashboard.commands.put(cmd.SetAutoReset(False))
    page.get_by_role("tab", name="Network").click(force=True, no_wait_after=True, timeout=60_000)
    gamma = page.locator('[role="slider"][aria-valuenow="-0.6"]')
    assert gamma.count() == 1
    gamma.first.focus(timeout=60_000)
    t_key = time.perf_counter()
    page.keyboard.press("End")
    wait_until(lambda: loop.sim.network.couplings.gamma == 1.0, 30, "gamma = +1 in the network")
    applied = [a for _, a, name in list(loop.applied_log) if name == "SetCouplings" and a >= t_key]
    assert applied, ("the slider's change reached the network without a SetCouplings command", t_key, list(loop.applied_log)[-6:])
    slider_latency_s = applied[0] - t_key
    t_changed = loop.sim.t_s
    wait_until(lambda: loop.network_rows.last(0.0)[-1, 0] > t_changed + 2.0, 60, "2 s of new network")
    lag_after = _hip_knee_lag(loop.network_rows.last(1.0))
    assert _cycle_distance(lag_after, lag_before) > 0.2, (lag_before, lag_after)

    print(f"\npage with robot {page.t_page_s:.1f} s; slider -> network {slider_latency_s * 1000:.0f} ms "
          f"(key press to applied in the network; server put->applied max {max(loop.latencies_s) * 1000:.1f} ms); "
          f"RTF {loop.rtf():.3f}, lag {loop.clock.lag_s() * 1000:.0f} ms; pose pushes {loop.publisher.pose_pushes}, "
          f"plot pushes {loop.publisher.plot_pushes} in {loop.sim.t_s:.1f} s sim; hip-knee lag {lag_before:.3f} -> {lag_after:.3f}")
    # A fall is allowed here, an error is not.
    assert loop.alive and "error" not in loop.readout.message
    dashboard.commands.put(cmd.SetAutoReset(True))

    # Reset from the page's Run tab: the robot jumps back to the start and the following
    # camera comes with it (a stale camera report from the page must not become its offset).
    from cpg.paper.constants import Couplings

    dashboard.commands.put(cmd.SetCouplings(Couplings()))  # forward again, at 4x, 8 m out
    dashboard.commands.put(cmd.SetSpeed(4.0))
    wait_until(lambda: np.linalg.norm(loop.robot_rows.last(0.0)[-1, 1:3]) > 8.0, 60, "the robot 8 m out")
    dashboard.commands.put(cmd.SetSpeed(1.0))
    far_m = float(np.linalg.norm(loop.robot_rows.last(0.0)[-1, 1:3]))
    page.get_by_role("tab", name="Run").click(force=True, no_wait_after=True, timeout=60_000)
    page.get_by_role("button", name="reset", exact=True).click(force=True, no_wait_after=True, timeout=60_000)
    wait_until(lambda: loop.sim.t_s < 1.0, 30, "the reset")
    client = next(iter(dashboard.server.get_clients().values()))

    def camera_near_robot():
        rows = loop.robot_rows.last(0.0)
        if not len(rows):
            return False
        return np.linalg.norm(np.asarray(client.camera.position)[:2] - rows[-1, 1:3]) < 3.0

    wait_until(camera_near_robot, 30, f"the camera within 3 m of the reset robot (it was {far_m:.1f} m out)")
    time.sleep(1.5)  # past the settling time: late camera reports must not pull it away again
    assert camera_near_robot(), (client.camera.position, loop.robot_rows.last(0.0)[-1, 1:3])
    # Nobody orbited: after the whole walk the orbit is still the start's (the page reports the
    # new look-at with an older position while it catches up; that must not drift the camera).
    from app.view.camera import CAMERA_OFFSET_M

    follow = dashboard.view.scene.camera
    np.testing.assert_allclose(follow.orbit_of(client.client_id), CAMERA_OFFSET_M, atol=1e-6)


@pytest.mark.browser
def test_two_pages_share_one_simulation(live, page):
    """A second browser page on the same server: a change made in one is seen in the other."""
    dashboard, browser, _ = live
    loop = dashboard.loop
    other = browser.new_page(viewport={"width": 1000, "height": 700})
    try:
        other.goto(dashboard.url)
        other.get_by_text("Gait seen:").first.wait_for(timeout=60_000)
        wait_until(lambda: len(dashboard.server.get_clients()) == 2, 30, "two clients")
        target = "pace" if loop.sim.network.gait != "pace" else "bound"
        # Click a gait in the second page (its Gait tab is open on load); the first page's
        # readout shows the command.
        other.get_by_role("button", name=target, exact=True).click(force=True, no_wait_after=True, timeout=60_000)
        wait_until(lambda: loop.readout.gait_command == target, 30, f"the loop to take the {target} command")
        page.get_by_text(f"Command: {target}").first.wait_for(timeout=60_000)
        # A slider moved in the first page (Network tab, alpha at the paper's -0.15, the first
        # slider at that value) moves in the second.
        page.get_by_role("tab", name="Network").click(force=True, no_wait_after=True, timeout=60_000)
        alpha = page.locator('[role="slider"][aria-valuenow="-0.15"]').first
        alpha.focus(timeout=60_000)
        page.keyboard.press("Home")
        wait_until(lambda: loop.sim.network.couplings.alpha == -1.0, 30, "alpha = -1 in the network")
        other.get_by_role("tab", name="Network").click(force=True, no_wait_after=True, timeout=60_000)
        other.locator('[role="slider"][aria-valuenow="-1"]').first.wait_for(timeout=60_000)
        assert loop.alive
    finally:
        other.close()


@pytest.mark.browser
def test_export_buttons_download_files(live, page):
    """The Export tab's buttons save files in the browser at once (no second click on a
    notification): the settings JSON loads back, the CSV has the trace columns."""
    from app.protocol import commands as cmd
    from app.protocol.settings import Settings
    from app.simulation.record import NETWORK_COLUMNS

    page.get_by_role("tab", name="Export").click(force=True, no_wait_after=True, timeout=60_000)
    with page.expect_download(timeout=60_000) as settings_download:
        page.get_by_role("button", name="Download settings JSON").click(force=True, no_wait_after=True, timeout=60_000)
    settings = Settings.from_json(Path(settings_download.value.path()).read_text(encoding="utf-8"))
    assert settings.gait in ("walk", "trot", "pace", "bound", "pronk")
    with page.expect_download(timeout=60_000) as csv_download:
        page.get_by_role("button", name="Download CSV", exact=True).click(force=True, no_wait_after=True, timeout=60_000)
    assert csv_download.value.suggested_filename.endswith(".csv")
    with open(csv_download.value.path(), encoding="utf-8") as fh:
        header = fh.readline().strip().split(",")
    assert tuple(header[:len(NETWORK_COLUMNS)]) == NETWORK_COLUMNS


@pytest.mark.browser
def test_uploaded_text_is_shown_literally_and_fetches_nothing(live, page):
    """A settings file whose key is markdown and HTML (an image, bold, a dunder): the page
    quotes the key as written, renders no image and no bold, and no request reaches the
    image's address (a listener on loopback counts them)."""
    import http.server
    import json
    import threading

    from app.server import free_port

    hits = []

    class Listener(http.server.BaseHTTPRequestHandler):
        def do_GET(self):  # noqa: N802 - http.server's name
            hits.append(self.path)
            self.send_response(404)
            self.end_headers()

        def log_message(self, *args):
            pass

    from app.protocol import commands as cmd

    dashboard, _, _ = live
    # Paused, so that no fall, lap or reset message replaces the message line while the page is
    # read (CI saw the line found, then gone before its text was read, twice).
    dashboard.commands.put(cmd.Pause())
    wait_until(lambda: not dashboard.loop.clock.playing, 30, "paused")
    port = free_port()
    server = http.server.HTTPServer(("127.0.0.1", port), Listener)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    try:
        key = f"![img](http://127.0.0.1:{port}/pwned.png) <b>bold</b> __class__"
        page.get_by_role("tab", name="Export").click(force=True, no_wait_after=True, timeout=60_000)
        page.locator("xpath=//button[normalize-space()='Load settings JSON']/preceding-sibling::input[@type='file']").set_input_files(
            files=[{"name": "evil.json", "mimeType": "application/json", "buffer": json.dumps({key: 1}).encode()}])
        shown = page.get_by_text("Settings rejected", exact=False).first
        shown.wait_for(timeout=60_000)
        text = shown.inner_text().replace("\u2060", "")  # invisible word joiners keep URLs unlinked
        assert f"![img](http://127.0.0.1:{port}/pwned.png)" in text and "<b>bold</b>" in text and "__class__" in text
        message = page.locator("p", has_text="Settings rejected").first
        assert message.locator("img").count() == 0 and message.locator("b, strong em, em").count() == 0
        assert message.locator("a").count() == 0  # no autolink of the URL either
        assert page.locator(f"img[src*='127.0.0.1:{port}']").count() == 0
        time.sleep(2.0)
        assert hits == []
    finally:
        server.shutdown()
        dashboard.commands.put(cmd.Play())


@pytest.mark.browser
def test_typing_a_number_applies_the_value_typed_not_each_keystroke(live, page):
    """Typing 45 into f^h's field reports 4, then 45: nothing reaches the network until the
    field has been quiet for app.page.debounce.SETTLE_S, and what does is 45. (A page so starved
    that its keystrokes arrive more than SETTLE_S apart still applies each: the server sees
    no Enter or blur from viser's fields.)"""
    from app.page.debounce import SETTLE_S

    from app.protocol import commands as cmd

    dashboard, _, _ = live
    loop = dashboard.loop
    # walk, and no automatic reset: a fall's reset would restore Table 4's f^h
    for command in (cmd.SetAutoReset(False), cmd.Reset("walk"), cmd.Play()):
        dashboard.commands.put(command)
    wait_until(lambda: loop.sim.network.gait == "walk" and loop.sim.network.hip.drive == 40 and not loop.auto_reset, 30,
          "walk with Table 4's f^h = 40")
    page.get_by_role("tab", name="Network").click(force=True, no_wait_after=True, timeout=60_000)
    field = page.locator("xpath=//label[normalize-space()='fʰ']/ancestor::div[contains(@class,'mantine-Flex-root')][1]"
                         "//input[contains(@class,'NumberInput-input')]").first
    field.click(force=True, timeout=60_000)
    field.press("Control+a")
    t_key = time.perf_counter()
    field.press_sequentially("45", delay=50)  # far less than SETTLE_S between keys
    wait_until(lambda: loop.sim.network.hip.drive == 45.0, 30, "f^h = 45 in the network")
    applied = [a for _, a, name in list(loop.applied_log) if a >= t_key and name == "SetLayers"]
    assert applied and min(applied) - t_key >= SETTLE_S  # no keystroke applied at once
    time.sleep(1.0)
    assert loop.sim.network.hip.drive == 45.0
    dashboard.commands.put(cmd.SetAutoReset(True))


@pytest.fixture()
def mapping_page(live):
    """A dashboard of its own with the live map on, and a page on it. The module's dashboard is
    paused meanwhile (its physics and its page's frames took the cores from the map's worker,
    which runs at WORKER_NICENESS) and plays again after."""
    from app.protocol import commands as cmd
    from app.server import Dashboard, free_port

    shared, browser, _ = live
    shared.commands.put(cmd.Pause())
    wait_until(lambda: not shared.loop.clock.playing, 30, "the module's dashboard paused")
    dashboard = Dashboard(port=free_port(), log=lambda line: None).start()
    page = browser.new_page(viewport={"width": 1400, "height": 900})
    try:
        page.goto(dashboard.url)
        page.get_by_text("Gait seen:").first.wait_for(timeout=60_000)
        yield dashboard, page
    finally:
        page.close()
        dashboard.stop()
        shared.commands.put(cmd.Play())
        wait_until(lambda: shared.loop.clock.playing, 30, "the module's dashboard playing again")


@pytest.mark.browser
def test_successful_intervals_follow_the_sliders(mapping_page):
    """The live map (app.simulation.intervals) for walk -> trot: computed, shown on the page with what
    it was computed for; a gamma typed on the page restarts it and the found interval moves;
    one click takes the found interval as the Wait window."""
    from app.protocol import commands as cmd
    from cpg.paper.constants import Couplings

    dashboard, page = mapping_page
    loop = dashboard.loop

    def finished_for(gamma):  # a map of at least 128 command times done for this gamma
        p = loop.handover.intervals
        done = p is not None and p.outcome_map is not None and p.outcome_map.n_trials >= 128
        return done and p.request.couplings.gamma == gamma and p.request.source == "walk" and p

    for command in (cmd.SetCouplings(Couplings()), cmd.Reset("walk"), cmd.SetProbe("trot"), cmd.Play()):
        dashboard.commands.put(command)
    first = wait_until(lambda: finished_for(-0.6), 180, "the map at gamma = -0.6")
    # the page's progress line with what the map was computed for (from the preview on: "0 of
    # 256 commands (shown: a preview ...)", then each stage's "N of M"; waiting for the exact
    # 256-command stage would wait for work this test does not look at)
    page.get_by_text(re.compile(r"successful intervals: \d+ of \d+ commands.*gamma -0\.6,")).first.wait_for(
        timeout=60_000)
    assert first.best is not None
    page.get_by_role("tab", name="Network").click(force=True, no_wait_after=True, timeout=60_000)
    # -0.6 -> -0.8, typed into gamma's field as its hint says (-.8: viser's field drops the sign
    # of a typed -0); twenty arrow keys on the slider took 38 s of this page. walk -> trot keeps
    # a found interval at -0.8 (measured from live walks at 6 and 9.3 s: 53-56 of 128 commands
    # reach trot), not towards -0.3 (0-2 of 128)
    field = _labelled(page, "gamma", "input[contains(@class,'NumberInput-input')]")
    field.click(force=True, timeout=60_000)
    field.press("Control+a")
    field.press_sequentially("-.8", delay=50)
    second = wait_until(lambda: finished_for(-0.8), 180, "the map at gamma = -0.8")
    page.get_by_text("gamma -0.8", exact=False).first.wait_for(timeout=60_000)
    assert second.best is not None and second.best != first.best
    page.get_by_role("tab", name="Gait").click(force=True, no_wait_after=True, timeout=60_000)
    page.get_by_text("Wait interval of F(x1)").first.click(force=True, no_wait_after=True, timeout=60_000)
    page.get_by_role("button", name="Use the interval found live").click(force=True, no_wait_after=True,
                                                                         timeout=60_000)
    tab = dashboard.view.gait_tab
    lo, hi = dashboard.view.last_intervals.best.as_window()
    wait_until(lambda: (tab.window_lo.value, tab.window_hi.value) == pytest.approx((lo, hi), abs=1e-9), 30,
          "the found interval in the window fields")
    assert tab.use_edited.value


@pytest.mark.browser
def test_probe_log_row_shows_and_survives_a_reload(live, page):
    """A transition clicked on the page becomes a row of the probe log with its F values; the
    log is the server's, so a reloaded page shows it again."""
    from app.protocol import commands as cmd

    from cpg.paper.constants import Couplings

    dashboard, _, _ = live
    loop = dashboard.loop
    # the paper's walk and strategy: earlier tests may have left another gamma or a window in use
    dashboard.view.gait_tab.use_edited.value = False
    for command in (cmd.SetCouplings(Couplings()), cmd.Reset("walk"), cmd.Play()):
        dashboard.commands.put(command)
    wait_until(lambda: loop.sim.network.gait == "walk" and loop.sim.network.couplings == Couplings()
          and loop.sim.t_s > 2.0, 60, "2 s of the paper's walk")
    before = len(loop.probes.rows())
    page.get_by_role("tab", name="Gait").click(force=True, no_wait_after=True, timeout=60_000)
    page.get_by_role("button", name="trot", exact=True).click(force=True, no_wait_after=True, timeout=60_000)
    wait_until(lambda: len(loop.probes.rows()) == before + 1 and loop.probes.rows()[-1]["f_at_execution"] is not None,
          60, "the probe row with its execution")
    row = loop.probes.rows()[-1]
    page.get_by_text("walk → trot", exact=False).first.wait_for(timeout=60_000)
    table = page.locator("table").last.inner_text()
    assert f"{row['f_at_command']:.2f}" in table and f"{row['f_at_execution']:.2f}" in table
    page.reload()
    page.get_by_text("Gait seen:").first.wait_for(timeout=60_000)
    page.get_by_text("walk → trot", exact=False).first.wait_for(timeout=60_000)
    assert f"{row['f_at_execution']:.2f}" in page.locator("table").last.inner_text()


def _labelled(page, label: str, inner: str):
    """The widget ``inner`` (an xpath step) beside the label ``label`` in viser's GUI."""
    return page.locator(f"xpath=//label[normalize-space()='{label}']/ancestor::div[contains(@class,'mantine-Flex-root')]"
                        f"[1]//{inner}").first


def _choose(page, label: str, option: str) -> None:
    """Pick ``option`` in viser's dropdown ``label`` (a Mantine combobox) as a user does."""
    _labelled(page, label, "input[@role='combobox']").click(force=True, timeout=60_000)
    page.get_by_role("option", name=option, exact=True).click(force=True, no_wait_after=True, timeout=60_000)


@pytest.mark.browser
def test_drive_tab_steers_walks_backward_builds_terrain_and_logs_reflex_switches(live, page):
    """Issue 13 on the page: the steering slider turns the robot (heading from the loop's
    snapshots), the arrow keys step it, backward moves the gamma/delta sliders and the cube's
    labels, a terrain is built and drawn, the reflex's switches reach the probe log and the
    F(x1) plot, the track is drawn, and a bad value is one line with the old value kept."""
    import math

    from app.protocol import commands as cmd
    from app.protocol import feature_commands as fc
    from app.view.plots import MARK_COLOURS
    from cpg.paper.constants import NETWORK_SETTINGS, Couplings
    from robots.model.frames import roll_pitch_yaw_xyzw

    dashboard, _, _ = live
    loop, view = dashboard.loop, dashboard.view
    dashboard.view.gait_tab.use_edited.value = False
    for command in (cmd.SetCouplings(Couplings()), cmd.SetMapping("fitted"), cmd.Reset("trot"), cmd.Play(),
                    cmd.SetSpeed(1.0)):
        dashboard.commands.put(command)
    wait_until(lambda: loop.sim.network.gait == "trot" and loop.sim.t_s > 1.5, 60, "1.5 s of the fitted trot")
    page.get_by_role("tab", name="Run").click(force=True, no_wait_after=True, timeout=60_000)
    _labelled(page, "Plot window (s)", "*[@role='slider']").focus(timeout=60_000)
    page.keyboard.press("End")  # 20 s of plots: the reflex's switch stays in the F(x1) plot's window
    wait_until(lambda: view.plot_window_s == 20.0, 30, "a plot window of 20 s")
    page.get_by_role("tab", name="Drive").click(force=True, no_wait_after=True, timeout=60_000)

    def yaw() -> float:
        return roll_pitch_yaw_xyzw(loop.handover.state.base_quat_xyzw)[2]

    # The slider, full left (its Home end: the turn input +1): the heading grows by 20 degrees.
    steering = _labelled(page, "Steering", "*[@role='slider']")
    steering.focus(timeout=60_000)
    page.keyboard.press("Home")
    wait_until(lambda: loop.features.turn == 1.0, 30, "turn +1 in the loop")
    yaw0 = yaw()
    wait_until(lambda: math.degrees(math.remainder(yaw() - yaw0, 2 * math.pi)) > 20.0, 90, "a left turn of 20 degrees")
    # Arrow keys (viser's hotkeys), with nothing focused: up is straight, right steers right by 0.25.
    page.evaluate("() => document.activeElement && document.activeElement.blur()")
    page.keyboard.press("ArrowUp")
    wait_until(lambda: loop.features.turn == 0.0, 30, "straight after the up arrow")
    page.keyboard.press("ArrowRight")
    wait_until(lambda: loop.features.turn == -0.25, 30, "turn -0.25 after the right arrow")
    page.locator('[role="slider"][aria-valuenow="0.25"]').first.wait_for(timeout=60_000)

    # Backward: the named setting through the sliders' command; the gamma and delta sliders and the cube show it.
    page.get_by_role("checkbox", name="Walk backward (γ ↔ δ)").check(force=True, timeout=60_000)
    wait_until(lambda: loop.sim.network.couplings == NETWORK_SETTINGS["backward"], 30, "the backward couplings")
    assert [n for _, _, n in list(loop.applied_log)[-3:]].count("SetCouplings") >= 1
    wait_until(lambda: view.scene.network.coupling_labels["gamma"].text == "γ \u22120.10", 30, "the cube's gamma label")
    page.get_by_role("tab", name="Network").click(force=True, no_wait_after=True, timeout=60_000)
    _labelled(page, "gamma", "*[@role='slider'][@aria-valuenow='-0.1']").wait_for(timeout=60_000)
    _labelled(page, "delta", "*[@role='slider'][@aria-valuenow='-0.6']").wait_for(timeout=60_000)
    page.get_by_role("tab", name="Drive").click(force=True, no_wait_after=True, timeout=60_000)
    page.get_by_role("checkbox", name="Walk backward (γ ↔ δ)").uncheck(force=True, timeout=60_000)
    wait_until(lambda: loop.sim.network.couplings == NETWORK_SETTINGS["forward"], 30, "forward again")

    # The slope with heading hold and the measured reflex: a new world, drawn; the reflex's switch
    # is a probe row ("(reflex)" in the page's table) and a mark on the F(x1) plot.
    before = len(loop.probes.rows())
    old_sim = loop.sim
    page.evaluate("() => document.activeElement && document.activeElement.blur()")
    page.keyboard.press("ArrowUp")
    wait_until(lambda: loop.features.turn == 0.0, 30, "straight again")
    page.get_by_role("checkbox", name="Hold heading").check(force=True, timeout=60_000)
    _choose(page, "Slope reflex", "measured")
    _choose(page, "Terrain", "slope")
    wait_until(lambda: loop.sim is not old_sim and loop.sim.world.terrain == "slope", 120,
          f"the world on the slope (applied {[n for _, _, n in list(loop.applied_log)[-4:]]})")
    wait_until(lambda: view.drive.scene._mesh is not None, 30, "the terrain mesh in the scene")
    wait_until(lambda: loop.features.reflex_setting == "measured" and loop.features.hold_heading, 30, "reflex and hold on")
    wait_until(lambda: any(r["origin"] == "reflex" for r in loop.probes.rows()[before:]), 120, "a switch by the reflex")
    row = next(r for r in loop.probes.rows()[before:] if r["origin"] == "reflex")
    assert (row["source"], row["target"]) == ("trot", "walk") and not loop.sim.fallen()
    wait_until(lambda: view.panel.reflex_plot.handle.data[0].size > 100, 30, "the reflex's signals plotted")
    marks = 8 + tuple(MARK_COLOURS).index("reflex")  # after t, F and six band lines
    wait_until(lambda: view.plots.plot_f.data[marks].max() > 0, 30, "the switch marked at the top of the F(x1) plot")
    page.get_by_role("tab", name="Gait").click(force=True, no_wait_after=True, timeout=60_000)
    page.get_by_text("trot → walk (reflex)", exact=False).first.wait_for(timeout=60_000)

    # The track: following starts over at its start and the figure-eight is drawn.
    page.get_by_role("tab", name="Drive").click(force=True, no_wait_after=True, timeout=60_000)
    page.get_by_role("checkbox", name="Follow the figure-eight").check(force=True, timeout=60_000)
    wait_until(lambda: loop.features.track == "figure8" and view.drive.scene._track is not None, 30,
          f"the track drawn ({list(loop.applied_log)[-4:]}, {view.drive.tab.track.value})")
    page.get_by_text("Steering: track follower", exact=False).first.wait_for(timeout=60_000)

    # A bad value (as a client could send): one line on the page's message line, the old value in force.
    # Paused first, so that no lap, fall or reflex message replaces the line before the page draws it.
    dashboard.commands.put(cmd.Pause())
    wait_until(lambda: not loop.clock.playing, 30, "paused")
    view.drive.tab.turn.value = 5.0
    assert not view.drive.send_turn()
    page.get_by_text("Input rejected: steering = 5.0: allowed range is [-1.0, 1.0]", exact=False).first.wait_for(
        timeout=60_000)
    assert view.drive.tab.turn.value == 0.0 and loop.features.turn == 0.0
    dashboard.commands.put(cmd.Play())

    for command in (fc.SetTrack(None), fc.SetReflex(None), fc.SetHeadingHold(False), fc.SetTerrain("flat")):
        dashboard.commands.put(command)
    wait_until(lambda: loop.sim.world.terrain == "flat" and loop.features.guided.reflex is None, 60, "back on flat ground")
    view.run_tab.plot_window.value = view.plot_window_s = 4.0
    assert loop.alive


@pytest.mark.browser
def test_the_browser_tab_is_titled_for_the_dashboard(page):
    """The tab says what it shows (app.page.assets.PAGE_TITLE), not viser's "Viser"."""
    from app.page.assets import PAGE_TITLE

    wait_until(lambda: page.title() == PAGE_TITLE, 60, f"the tab titled {PAGE_TITLE!r} (it is {page.title()!r})")
