"""``python -m app replay``: a headless run written as one self-contained HTML file (issue 25,
item 2), opened in a real headless Chromium with every network request refused.

Software WebGL draws about one frame a second here: waits are hang guards, never timings.
"""

from __future__ import annotations

import io
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from conftest import ROOT, require

from app.screenshot import CHROMIUM, CHROMIUM_ARGS

RUN_TIMEOUT_S = 900
"""Hang guard of one replay command (a few simulated seconds; a loaded 2-core machine)."""


def _replay(*args: str, timeout_s: float = RUN_TIMEOUT_S) -> subprocess.CompletedProcess:
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    return subprocess.run([sys.executable, "-m", "app", "replay", *args], cwd=ROOT, env=env,
                          capture_output=True, text=True, timeout=timeout_s)


@pytest.mark.parametrize("args, named", [
    (["--gait", "gallop"], "'gallop'"),
    (["--seconds", "0"], "--seconds 0.0"),
    (["--seconds", "-3"], "--seconds -3.0"),
    (["--from", "trot", "--to", "trot", "--command-time", "1"], "--from trot --to trot"),
    (["--from", "bound", "--to", "canter", "--command-time", "1"], "'canter'"),
    (["--from", "bound", "--command-time", "1"], "--from and --to"),
    (["--from", "bound", "--to", "trot", "--command-time", "30"], "--command-time 30.0"),
    (["--seconds", "abc"], "'abc'"),
])
def test_bad_input_is_one_line_and_exit_2(tmp_path, args, named):
    out = tmp_path / "bad.html"
    result = _replay(*args, "--out", str(out), timeout_s=120)
    assert result.returncode == 2, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and named in lines[0], result.stderr
    assert "allowed" in lines[0] or "give" in lines[0] or "not a number" in lines[0]
    assert "Traceback" not in result.stderr
    assert not out.exists()


TOAST_PX = (170, 330)
"""Rows and columns of the page's top left corner that viser's notification covers."""
TIMELINE_PX = 60
"""Rows at the page's bottom that the player's time line covers."""


def _shot(page) -> np.ndarray:
    from PIL import Image

    png = page.screenshot(timeout=120_000, animations="allow")
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"))[:-TIMELINE_PX]


def _robot_box(rgb: np.ndarray) -> tuple[slice, slice] | None:
    """Bounding box (padded) of the Go1's dark parts: the grid and the background are light."""
    dark = rgb.mean(axis=2) < 70
    dark[:TOAST_PX[0], :TOAST_PX[1]] = False  # viser's "Software WebGL" notification, top left
    rows, cols = np.flatnonzero(dark.any(axis=1)), np.flatnonzero(dark.any(axis=0))
    if len(rows) < 5 or len(cols) < 5:
        return None
    pad = 20
    return (slice(max(rows[0] - pad, 0), rows[-1] + pad), slice(max(cols[0] - pad, 0), cols[-1] + pad))


def test_replay_plays_offline_in_chromium(tmp_path):
    require(module="playwright")
    require(executable=CHROMIUM)
    from playwright.sync_api import sync_playwright

    out = tmp_path / "trot.html"
    result = _replay("--gait", "trot", "--seconds", "3", "--out", str(out))
    assert result.returncode == 0, result.stderr
    assert out.is_file() and str(out) in result.stdout and "MB" in result.stdout
    html = out.read_text(encoding="utf-8")
    assert "__VISER_EMBED_DATA__" in html  # viser's serializer wrote it, with the recording inside

    refused = []

    def route(r):
        if r.request.url.startswith("file://"):
            r.continue_()
        else:
            refused.append(r.request.url)
            r.abort()

    with sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=CHROMIUM, args=list(CHROMIUM_ARGS), headless=True)
        try:
            page = browser.new_page(viewport={"width": 1000, "height": 700})
            page.route("**/*", route)
            page.goto(out.as_uri(), timeout=120_000)
            page.locator("canvas").first.wait_for(timeout=120_000)
            shots, box = [], None
            deadline = time.time() + 180  # hang guard: the meshes decoded, the Go1 drawn
            while box is None and time.time() < deadline:
                time.sleep(1.0)
                first = _shot(page)
                box = _robot_box(first)
            assert box is not None, "the Go1 was never drawn"
            shots.append(first)
            time.sleep(1.0)
            shots.append(_shot(page))
        finally:
            browser.close()
    a, b = (s[box].astype(int) for s in shots)
    changed = np.abs(a - b).max(axis=2) > 30
    assert changed.sum() > 50, f"the robot's region did not change: {changed.sum()} pixels"
    assert refused == [] or all(not u.startswith("file://") for u in refused)
