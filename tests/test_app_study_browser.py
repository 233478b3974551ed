"""A ``cpg study`` store loaded on the dashboard (issue 10, app.page.study_view) in a real headless
Chromium against a real viser server: the store is made here by a real small study (the real
command line function), uploaded through the page's file input, listed in a table, and its
points drawn on the strip plot and as the F(x1) plot's band; a file that is not a store is one
line on the page."""

from __future__ import annotations

import numpy as np
import pytest

from conftest import wait_until
from test_app_browser import _choose, live, page  # noqa: F401 - live and page are the fixtures
from test_study_results import small_study


def _upload(page, name: str, data: bytes) -> None:
    page.locator("xpath=//button[normalize-space()='Load a study store']/preceding-sibling::input[@type='file']") \
        .set_input_files(files=[{"name": name, "mimeType": "application/json", "buffer": data}])


@pytest.mark.browser
def test_a_study_store_uploaded_is_listed_and_its_points_drawn(live, page, tmp_path):
    from app.protocol import commands as cmd
    from app.view.strip_plot import OFF, ROWS
    from cpg.edge.store import read_store
    from cpg.sweeps.study_results import interval_text, stored_study

    dashboard, _, _ = live
    loop, view = dashboard.loop, dashboard.view
    store = tmp_path / "small_study.jsonl"
    small_study(store)
    points = stored_study(*read_store(str(store))[:2], store.name)
    first = points[0]
    assert first.label == "gamma=-1.0" and first.best is not None  # measured (tests/test_study_results.py)

    # the page runs pace with target trot: the study's walk -> trot is another pair
    for command in (cmd.Reset("pace"), cmd.Play()):
        dashboard.commands.put(command)
    wait_until(lambda: view.last_readout is not None and view.last_readout.gait == "pace", 60, "pace on the page")
    page.get_by_role("tab", name="Gait").click(force=True, no_wait_after=True, timeout=60_000)
    page.get_by_text("Study store", exact=True).first.click(force=True, no_wait_after=True, timeout=60_000)
    _upload(page, store.name, store.read_bytes())

    table = page.locator("table", has_text="best F(x1) interval").first
    table.wait_for(timeout=60_000)
    rows = [r.inner_text() for r in table.locator("tr").all()]
    assert len(rows) == 1 + len(points)
    for row, p in zip(rows[1:], points):
        cells = [c.strip() for c in row.split("\t")]
        assert cells[1] == "walk → trot (another pair)" and cells[2] == p.label and cells[3] == "6"
        assert cells[4] == f"{100 * p.rates['early_rate']:.1f}" and cells[6] == interval_text(p.best)
    page.get_by_text("This is another pair than the page's (pace → trot)", exact=False).first.wait_for(timeout=60_000)

    # the first point: the loop hands it to the plots as the live map; the strip and the band draw it
    strip, plot_f = view.plots.strip, view.plots.plot_f
    wait_until(lambda: strip.study is not None and strip.study.point.label == first.label, 60, "the strip drawing the study")
    lo, hi = first.best.as_window()
    wait_until(lambda: np.allclose([plot_f.data[5][-1], plot_f.data[4][-1]], [lo, hi], atol=1e-6), 60,
          "the study's best interval as the F(x1) plot's band")
    strip_rows = np.array(strip.plot.data[1:1 + len(ROWS)])
    assert int((strip_rows > OFF).sum()) == first.outcome_map.n_trials  # one dot per trial of the map
    legend = page.get_by_text("map of the loaded study", exact=False).first
    legend.wait_for(timeout=60_000)
    text = legend.inner_text()
    assert "small_study.jsonl" in text and "walk → trot at gamma=-1.0" in text
    assert f"[{first.best.low:.3f}, {first.best.high:.3f}]" in text

    # another point from the dropdown, then the live map again
    _choose(page, "Study point", f"2: walk → trot, {points[1].label}")
    wait_until(lambda: loop.handover.study is not None and loop.handover.study.point.label == points[1].label, 60,
          "the second point in the loop's handover")
    wait_until(lambda: strip.study is not None and strip.study.point.label == points[1].label, 60, "the strip on point 2")
    _choose(page, "Study point", "none: the live map")
    wait_until(lambda: loop.handover.study is None and strip.study is None, 60, "the live map again")
    page.get_by_text("Strip plot and blue band: the live map.").first.wait_for(timeout=60_000)

    # not a store: one line on the message line, the study stays listed
    _upload(page, "notes.txt", b"these are notes, not a store\n{}\n")
    message = page.get_by_text("Study store rejected", exact=False).first
    message.wait_for(timeout=60_000)
    assert message.inner_text().replace("\u2060", "").strip() == (
        "Study store rejected: file 'notes.txt': not a trial store (its first line is not a cpg8-trials header)")
    assert "Traceback" not in page.content() and table.is_visible()

    # a second store replaces the first: its name in the table, its first point drawn
    _upload(page, "again.jsonl", store.read_bytes())
    page.get_by_text("Study again.jsonl", exact=False).first.wait_for(timeout=60_000)
    wait_until(lambda: strip.study is not None and strip.study.name == "again.jsonl"
          and strip.study.point.label == first.label, 60, "the second store's first point on the strip")
    assert len(page.locator("table", has_text="best F(x1) interval").first.locator("tr").all()) == 1 + len(points)
