"""Issue 12's page defects, measured in the page itself (headless Chromium through Playwright,
a real dashboard): buttons that stay put under changing text, the scene and the plots at
small windows, the cube's labels on their spheres, messages held while paused, the F(x1)
legend. At one software-rendered frame a second, waits poll the page or the server."""

from __future__ import annotations

import time

import pytest

from conftest import require, wait_until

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


CONTROL_PANEL_JS = """() => {
  const tab = [...document.querySelectorAll('[role=tab]')].find(e => e.textContent.trim() === 'Gait');
  let e = tab;
  while (e && !e.textContent.includes('Gait seen:')) e = e.parentElement;
  const r = e.getBoundingClientRect();
  return {x: r.x, y: r.y, width: r.width, height: r.height};
}"""
"""The control panel's box: the smallest element holding both its tabs and its readout."""
PLOT_BOX_JS = """(title) => {
  const u = (window.__viserTestpoints || {}).uplots || {};
  for (const v of Object.values(u)) {
    const t = v.chart.root.querySelector('.u-title');
    if (t && t.textContent.startsWith(title)) {
      const r = v.chart.root.getBoundingClientRect();
      return {x: r.x, y: r.y, width: r.width, height: r.height};
    }
  }
  return null;
}"""
"""A uPlot's box on the page, found by its title (viser's uPlot test point)."""


def _free_scene_px(page) -> float:
    """Width of the widest strip of the scene canvas that the floating control panel leaves free."""
    canvas = page.locator("canvas").first.bounding_box(timeout=60_000)
    panel = page.evaluate(CONTROL_PANEL_JS)
    left = max(0.0, min(panel["x"], canvas["x"] + canvas["width"]) - canvas["x"])
    right = max(0.0, canvas["x"] + canvas["width"] - max(panel["x"] + panel["width"], canvas["x"]))
    return max(left, right)


@pytest.mark.browser
def test_the_scene_and_the_legs_plots_are_in_view_at_small_windows(live):
    """800x600: the plot column starts minimized, so the scene keeps a strip of 300 px or more
    (it was 17 px beside the floating control panel). 1280x720: the footfalls and the phase
    portrait (their own panel below the live plots) lie inside the window, and the scene
    keeps 400 px."""
    from app.view.plot_panel import NARROW_CANVAS_ASPECT

    page = _open(live, 800, 600)
    try:
        strip = wait_until(lambda: (lambda px: px >= 300 and px)(_free_scene_px(page)), 60,
                      "the scene free of panels over 300 px at 800x600")
        canvas = page.locator("canvas").first.bounding_box()
        assert canvas["x"] < 60 and canvas["width"] / canvas["height"] >= NARROW_CANVAS_ASPECT
        print(f"\n800x600: free scene strip {strip:.0f} px, canvas {canvas['width']:.0f}x{canvas['height']:.0f}")
    finally:
        page.close()

    page = _open(live, 1280, 720)
    try:
        boxes = wait_until(lambda: (lambda b: all(b) and b)([page.evaluate(PLOT_BOX_JS, t) for t in
                                                        ("footfalls", "hip-knee phase portrait", "hip neurons")]),
                      60, "the plots on the page")
        canvas = page.locator("canvas").first.bounding_box()
        for box in boxes:
            assert box["y"] >= 0 and box["y"] + box["height"] <= 720, box
            assert box["x"] + box["width"] <= canvas["x"], (box, canvas)
        free = _free_scene_px(page)
        assert free >= 400
        assert canvas["x"] > 300  # the column stays open at 1280x720
        print(f"1280x720: footfalls {boxes[0]}, phase portrait {boxes[1]}; free scene strip {free:.0f} px")
    finally:
        page.close()


@pytest.fixture(scope="module")
def wide_page(live):
    """One 1400x900 page for the tests of the default window (a page load under software WebGL
    costs 10-20 s); each test opens the tab it looks at, none resizes it. Its tests come after the
    small-window test: a second software-rendered page open beside that one starves both."""
    page = _open(live, 1400, 900)
    yield page
    page.close()


BOXES_JS = """(buttons) => {
  const boxes = {};
  for (const b of buttons) {  // in document order: the first button of each name, as a locator's .first
    const name = b.textContent.trim();
    if (!(name in boxes)) { const r = b.getBoundingClientRect(); boxes[name] = {x: r.x, y: r.y, width: r.width, height: r.height}; }
  }
  return boxes;
}"""
"""Each button's box (viewport px, as Playwright's bounding_box) by its text, all in one round trip
to a page that draws about one frame a second."""


def _boxes(page, names) -> dict:
    """The box of the first button named exactly each of ``names`` (Playwright's role locators)."""
    buttons = page.get_by_role("button", name=names[0], exact=True)
    for name in names[1:]:
        buttons = buttons.or_(page.get_by_role("button", name=name, exact=True))
    boxes = wait_until(lambda: (lambda b: set(names) <= set(b) and b)(buttons.evaluate_all(BOXES_JS)), 60,
                       f"the buttons {names} on the page")
    return {name: boxes[name] for name in names}


@pytest.mark.browser
def test_no_message_or_readout_change_moves_a_button(live, wide_page):
    """The buttons under the readout and the message line (target gaits; Pause and Reset in
    the Run tab) stay within 1 px while a long rejection is shown and the readout grows (a
    transition's status, the lag warning): both are blocks of fixed height."""
    from app.protocol import commands as cmd

    dashboard, _ = live
    loop, view = dashboard.loop, dashboard.view
    page = wide_page
    for command in (cmd.Reset("walk"), cmd.Play()):
        dashboard.commands.put(command)
    page.get_by_role("tab", name="Gait").click(force=True, no_wait_after=True, timeout=60_000)
    page.get_by_text("Gait seen: walk").first.wait_for(timeout=120_000)
    gait_buttons = ("walk", "trot", "bound", "Cancel transition")
    before = _boxes(page, gait_buttons)
    readout_before = page.locator("p", has_text="Gait seen:").first.inner_text()
    long = ("Input rejected: " + "a long rejection that wraps over several lines of the control panel " * 4)
    view.say(long)
    page.get_by_text("Input rejected: a long rejection", exact=False).first.wait_for(timeout=60_000)
    dashboard.commands.put(cmd.Transition("trot"))
    wait_until(lambda: loop.readout.transition != "idle", 30, "a transition in the readout")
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


LABELS_JS = """(locals) => new Promise((resolve) => {
  const m = window.__viserMutable;
  let holder = null;
  m.scene.traverse((o) => { if (o.material && o.material.uniforms && o.material.uniforms.uLabelData) holder = o; });
  const before = m.scene.onAfterRender;
  m.scene.onAfterRender = (renderer, scene, camera) => {
    m.scene.onAfterRender = before;
    const Vector3 = camera.position.constructor;
    const rect = m.canvas.getBoundingClientRect();
    const px = (v) => { const p = v.clone().project(camera); return [(p.x + 1) / 2 * rect.width, (1 - p.y) / 2 * rect.height]; };
    const data = holder.material.uniforms.uLabelData.value.image.data;
    const drawn = [];
    for (let k = 0; k < data.length / 4; k++)
      if (data[4 * k + 3] > 0) drawn.push(px(new Vector3(data[4 * k], data[4 * k + 1], data[4 * k + 2])));
    const cube = m.nodeRefFromName['/network'].matrixWorld;  // the spheres' frame, as drawn in this frame
    const wanted = locals.map((p) => px(new Vector3(p[0], p[1], p[2]).applyMatrix4(cube)));
    resolve({drawn, wanted});
  };
  m.requestRender();
})"""
"""At the end of one rendered frame: every label's anchor as the label renderer drew it (its data
texture, viser's GPU labels have no DOM element) and where each neuron label belongs, its place
on the cube through the cube's frame as the spheres were drawn, both projected to canvas px
through the camera that drew the frame."""


def _label_offsets_px(page, locals_m) -> list[float]:
    """For each wanted anchor: the distance (px) to the nearest drawn label anchor."""
    import numpy as np

    shot = page.evaluate(LABELS_JS, [list(map(float, p)) for p in locals_m])
    drawn = np.array(shot["drawn"], float)
    return [float(np.min(np.linalg.norm(drawn - w, axis=1))) for w in np.array(shot["wanted"], float)]


@pytest.mark.browser
def test_neuron_labels_stay_on_their_spheres_while_the_robot_walks(live, wide_page):
    """The eight neuron labels drawn within 3 px of where they belong on the cube (its frame as
    the spheres were drawn in the same frame) in every sampled frame of a trot at 1x, the camera
    following: labels in the cube's moving frame were drawn one frame late (viser's label
    renderer reads the parent's world matrix before the frame updates it), 100 px and more at
    one software-rendered frame a second."""
    from app.protocol import commands as cmd

    dashboard, _ = live
    loop, view = dashboard.loop, dashboard.view
    locals_m = view.scene.network.neuron_label_positions_m
    page = wide_page
    for command in (cmd.Reset("trot"), cmd.Play(), cmd.SetSpeed(1.0)):
        dashboard.commands.put(command)
    page.get_by_text("Gait seen: trot").first.wait_for(timeout=120_000)
    wait_until(lambda: loop.robot_rows.last(0.0)[-1, 7] > 0.1, 60, "the robot walking")
    worst = []
    for _ in range(6):
        offsets = _label_offsets_px(page, locals_m)
        worst.append(max(offsets))
    print(f"\nworst label offset per frame (px): {[round(w, 1) for w in worst]}")
    assert max(worst) < 3.0, worst


@pytest.mark.browser
def test_a_perturbations_message_stays_while_paused(live, wide_page):
    """Paused, a perturbation from the Run tab: its message is still on the page after its hold
    (MESSAGE_HOLD_S) and 2 s more of wall time (it expired after 10 s before); after Play it
    clears."""
    from app.protocol import commands as cmd
    from app.protocol.readout import MESSAGE_HOLD_S

    dashboard, _ = live
    page = wide_page
    dashboard.commands.put(cmd.Pause())
    page.get_by_text("paused at", exact=False).first.wait_for(timeout=60_000)
    page.get_by_role("tab", name="Run").click(force=True, no_wait_after=True, timeout=60_000)
    page.get_by_role("button", name="random", exact=True).click(force=True, no_wait_after=True, timeout=60_000)
    message = page.get_by_text("perturbation: random", exact=False).first
    message.wait_for(timeout=60_000)
    given = time.perf_counter()
    time.sleep(MESSAGE_HOLD_S)  # the hold in wall time, paused
    while time.perf_counter() - given < MESSAGE_HOLD_S + 2.0:  # readouts keep coming while paused (4 Hz)
        assert message.is_visible(), "the message expired while paused"
        time.sleep(0.5)
    dashboard.commands.put(cmd.Play())
    message.wait_for(state="detached", timeout=(MESSAGE_HOLD_S + 60) * 1000)


@pytest.mark.browser
def test_the_f_plot_has_a_key_shorter_than_the_plot(live, wide_page):
    """The F(x1) plot's eleven series: no legend (it was taller than the plot), a two-line key
    in their colours under it, shorter than the plot's canvas."""
    page = wide_page
    legend_px = wait_until(lambda: page.evaluate(F_LEGEND_JS), 60, "the F(x1) plot on the page")
    key = page.get_by_text("waiting for the window", exact=False).first
    key.wait_for(timeout=60_000)
    canvas_px = legend_px["canvas"]
    assert legend_px["legend"] == 0, legend_px
    assert key.bounding_box()["height"] < 0.5 * canvas_px, (key.bounding_box(), canvas_px)
    for name in ("command", "execution", "perturbation", "reflex", "pulse", "interval found live"):
        assert name in key.inner_text()


F_LEGEND_JS = """() => {
  const u = (window.__viserTestpoints || {}).uplots || {};
  for (const v of Object.values(u)) {
    const t = v.chart.root.querySelector('.u-title');
    if (t && t.textContent.startsWith('F(x1)')) {
      const legend = v.chart.root.querySelector('.u-legend');
      return {canvas: v.chart.root.querySelector('canvas').getBoundingClientRect().height,
              legend: legend ? legend.getBoundingClientRect().height : 0};
    }
  }
  return null;
}"""
"""Heights (px) of the F(x1) plot's canvas and of its legend (0: none)."""
