"""Issue 11 in a real headless Chromium against a real dashboard: the probe's dot on the strip
plot (read from the page's own uPlot data) kept over a reload, the phase wheel's hands against
the classifier's lags, the symmetry card for walk, and an element shown on the cube and in the
lanes. Every wait is on published values or the page, never a fixed sleep (2 loaded cores)."""

from __future__ import annotations

import time

import pytest

from conftest import require, wait_until

from app.screenshot import CHROMIUM, CHROMIUM_ARGS

STRIP_TITLE = "outcome against F(x1) at the command"
STRIP_DATA_JS = """(title) => {
  const u = (window.__viserTestpoints || {}).uplots || {};
  for (const v of Object.values(u)) {
    const t = v.chart.root.querySelector('.u-title');
    if (t && t.textContent.startsWith(title)) return v.chart.data.map(a => Array.from(a));
  }
  return null;
}"""
"""The strip plot's data as the page holds it (viser's uPlot test point)."""




@pytest.fixture(scope="module")
def browser():
    require(module="playwright")
    require(executable=CHROMIUM)
    from playwright.sync_api import sync_playwright

    with sync_playwright() as pw:
        chromium = pw.chromium.launch(executable_path=CHROMIUM, args=list(CHROMIUM_ARGS), headless=True)
        try:
            yield chromium
        finally:
            chromium.close()


def _dashboard_and_page(browser, live_intervals: bool):
    from app.server import Dashboard, free_port

    dashboard = Dashboard(port=free_port(), log=lambda line: None, live_intervals=live_intervals).start()
    page = browser.new_page(viewport={"width": 1400, "height": 900})
    page.goto(dashboard.url)
    page.get_by_text("Gait seen:").first.wait_for(timeout=120_000)
    return dashboard, page


def _page_probe_dots(page):
    """(F, y) of the probe dots in the page's strip plot (both kinds)."""
    from app.view.strip_plot import OFF, ROWS

    data = page.evaluate(STRIP_DATA_JS, STRIP_TITLE)
    if not data:
        return []
    x = data[0]
    return [(x[k], series[k]) for series in data[1 + len(ROWS): 3 + len(ROWS)] for k in range(len(x))
            if series[k] > OFF + 1]


@pytest.mark.browser
def test_a_probe_is_a_dot_on_the_strip_plot_over_its_map_and_stays_after_a_reload(browser):
    from app.protocol import commands as cmd
    from app.view.strip_plot import ROWS, row_of
    from cpg.paper.constants import Couplings

    dashboard, page = _dashboard_and_page(browser, live_intervals=True)
    try:
        loop, view = dashboard.loop, dashboard.view
        for command in (cmd.SetCouplings(Couplings()), cmd.Reset("walk"), cmd.SetProbe("trot"), cmd.Play()):
            dashboard.commands.put(command)

        def walk_trot_map():
            p = loop.handover.intervals
            return p is not None and p.outcome_map is not None and (p.request.source, p.request.target) == (
                "walk", "trot") and p

        progress = wait_until(walk_trot_map, 300, "a first live map of walk -> trot")
        page.get_by_role("button", name="trot", exact=True).click(force=True, no_wait_after=True, timeout=60_000)
        row = wait_until(lambda: next((r for r in loop.probes.rows() if r["early_outcome"] is not None), None), 120,
                    "the probe's early outcome")
        assert row["params_hash"] == progress.request.params_hash  # the map's parameters are the probe's
        f_exec = row["f_at_execution"]
        strip = view.plots.strip
        dot = wait_until(lambda: [p for p in strip.points if abs(p[0] - f_exec) < 1e-9], 60, "the probe on the strip")[0]
        assert dot[1] == row_of(row["early_outcome"])
        assert strip.shown is not None and strip.shown.request.target == "trot"  # its map, though trot runs now
        y_row = len(ROWS) - 1 - dot[1]
        on_page = wait_until(lambda: [d for d in _page_probe_dots(page) if abs(d[0] - f_exec) < 1e-3], 60,
                        "the probe's dot in the page's strip plot")
        assert on_page[0][1] == pytest.approx(y_row)
        page.reload()
        page.get_by_text("Gait seen:").first.wait_for(timeout=120_000)
        page.get_by_text("walk → trot", exact=False).first.wait_for(timeout=60_000)  # the log's table
        wait_until(lambda: [d for d in _page_probe_dots(page) if abs(d[0] - f_exec) < 1e-3], 60,
              "the dot again after the reload")
        assert loop.probes.rows()[0]["key"] == row["key"]
    finally:
        page.close()
        dashboard.stop()


@pytest.mark.browser
def test_phase_wheel_and_symmetry_card_for_walk_and_an_element_on_cube_and_lanes(browser):
    dashboard, page = _dashboard_and_page(browser, live_intervals=False)
    try:
        loop, view = dashboard.loop, dashboard.view
        symmetry = view.panel.symmetry
        page.get_by_text("Gait seen: walk").first.wait_for(timeout=120_000)

        def distance(a, b):
            return abs((a - b + 0.5) % 1.0 - 0.5)

        def agree():  # the wheel's hands (published) against the classifier's lags (the readout)
            lags, hands = loop.readout.lags, symmetry.hands
            return len(lags) == 3 and all(distance(h, v) <= 0.02 for h, v in zip(hands[1:4], lags)) and hands

        hands = wait_until(agree, 60, "the wheel's hands within 0.02 cycle of the classifier's lags")
        page.get_by_role("tab", name="Symmetry").click(force=True, no_wait_after=True, timeout=60_000)
        for neuron in (2, 3, 4):  # the page's SVG hands carry the lag they are drawn at
            hand = page.locator(f"line.hand[data-neuron='{neuron}']").first
            hand.wait_for(state="attached", timeout=60_000)  # a horizontal line has no height
            assert distance(float(hand.get_attribute("data-lag")), loop.readout.lags[neuron - 2]) <= 0.02
        assert page.locator("circle.ghost").count() == 4
        assert len([h for h in hands if h == h]) == 8  # all eight neurons have a hand
        page.get_by_text("H = Z₄(ω), K = 1, H/K = Z₄(ω)", exact=False).first.wait_for(timeout=60_000)
        assert symmetry.measured.H_name == "Z4(omega)" and symmetry.measured.K_name == "1"

        # omega chosen: arrows i -> omega(i) on the cube, the lanes on with the overlay holding
        symmetry.element.value = "ω"
        wait_until(lambda: view.plots.lanes.result is not None, 60, "the overlay in the lanes")
        assert view.scene.network.mapping is not None and view.scene.network.mapping.points.shape == (8, 2, 3)
        assert float(view.plots.lanes.result.rms_error.max()) < 0.1
        page.get_by_role("tab", name="Live plots").click(force=True, no_wait_after=True, timeout=60_000)
        page.get_by_text("of ω(1/4) over", exact=False).first.wait_for(timeout=60_000)
        page.get_by_text("holds at 0.1", exact=False).first.wait_for(timeout=60_000)
        symmetry.element.value = "k"  # not in walk's H: the relation breaks
        page.get_by_text("breaks at 0.1", exact=False).first.wait_for(timeout=60_000)
    finally:
        page.close()
        dashboard.stop()
