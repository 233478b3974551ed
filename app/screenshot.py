"""Main thread: ``python -m app.screenshot [--out static/screenshot.png] [--gait trot]``: the README's
screenshot of the dashboard, taken in headless Chromium (Playwright) from a dashboard
served on a free port.

Software WebGL draws about one frame a second here: every wait is on an element of the
page, never a fixed sleep. The run is paused before the picture, so labels and meshes
of a slow page agree.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from cpg.paper import GAIT_NAMES, check_gait

from .protocol import commands as cmd
from .protocol.settings import Settings

ROOT = Path(__file__).resolve().parent.parent
DEFAULT_OUT = ROOT / "static" / "screenshot.png"
CHROMIUM = "/usr/bin/chromium"
CHROMIUM_ARGS = (
    "--headless=new", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
    "--disable-component-update", "--disable-sync", "--no-first-run", "--disable-dev-shm-usage",
    "--enable-unsafe-swiftshader",
)
"""Debian's Chromium without a GPU: the flags the browser test, the benchmark and this command share."""
VIEWPORT = {"width": 1400, "height": 900}
PAGE_TIMEOUT_MS = 120_000
"""Longest wait for one element of the page (a cold page under software WebGL: seconds)."""


def parse_args(argv=None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(prog="python -m app.screenshot",
                                     description="Save a screenshot of the dashboard (headless Chromium).")
    parser.add_argument("--out", type=Path, default=DEFAULT_OUT, help="PNG to write (default static/screenshot.png)")
    parser.add_argument("--gait", default="trot", help=f"gait shown ({', '.join(GAIT_NAMES)}; default trot)")
    return parser.parse_args(argv)


def check_args(args: argparse.Namespace) -> None:
    """One-line ValueError for an unknown gait or an --out that cannot be written."""
    check_gait(args.gait, "--gait")
    out = Path(args.out)
    if out.suffix.lower() != ".png":
        raise ValueError(f"--out {out}: must end in .png")
    if not out.parent.is_dir():
        raise ValueError(f"--out {out}: directory {out.parent} does not exist")
    if out.is_dir():
        raise ValueError(f"--out {out}: is a directory")


def dismiss_toasts(page) -> None:
    """Close viser's notifications (e.g. "Software WebGL rendering detected")."""
    toasts = page.locator(".mantine-Notification-root")
    for k in range(toasts.count()):
        close = toasts.nth(k).locator("button")
        if close.count():
            close.first.click(force=True, no_wait_after=True, timeout=PAGE_TIMEOUT_MS)
    page.locator(".mantine-Notification-root").first.wait_for(state="detached", timeout=PAGE_TIMEOUT_MS)


def take(out: Path, gait: str, log=print) -> Path:
    """Serve a dashboard in ``gait``, load it in headless Chromium, save ``out``; stops both."""
    from playwright.sync_api import sync_playwright

    from .server import Dashboard, free_port

    settings = Settings().with_gait_defaults(gait)
    dashboard = Dashboard(settings, port=free_port(), log=lambda line: None)
    try:
        dashboard.start()
        log(f"serving {dashboard.url}")
        with sync_playwright() as pw:
            browser = pw.chromium.launch(executable_path=CHROMIUM, args=list(CHROMIUM_ARGS), headless=True)
            try:
                page = browser.new_page(viewport=VIEWPORT)
                try:
                    page.goto(dashboard.url)
                    page.locator("canvas").first.wait_for(timeout=PAGE_TIMEOUT_MS)
                    page.get_by_text(f"Gait seen: {gait}").first.wait_for(timeout=PAGE_TIMEOUT_MS)
                    dashboard.commands.put(cmd.Pause())
                    page.get_by_text("paused at").first.wait_for(timeout=PAGE_TIMEOUT_MS)
                    dismiss_toasts(page)
                    page.evaluate("() => new Promise(r => requestAnimationFrame(() => requestAnimationFrame(r)))")
                    page.screenshot(path=str(out), timeout=PAGE_TIMEOUT_MS)
                finally:
                    page.close()
            finally:
                browser.close()
    finally:
        dashboard.stop()
    return out


def main(argv=None) -> int:
    args = parse_args(argv)
    try:
        check_args(args)
    except ValueError as exc:
        print(f"app.screenshot: error: {exc}", file=sys.stderr)
        return 2
    if not Path(CHROMIUM).exists():
        print(f"app.screenshot: error: no Chromium at {CHROMIUM} (apt-get install chromium)", file=sys.stderr)
        return 2
    try:
        import playwright  # noqa: F401
    except ImportError:
        print("app.screenshot: error: playwright is not installed (pip install playwright)", file=sys.stderr)
        return 2
    from playwright.sync_api import Error as PlaywrightError

    try:
        path = take(args.out, args.gait, log=lambda line: print(f"app.screenshot: {line}", file=sys.stderr))
    except (OSError, PlaywrightError) as exc:
        print(f"app.screenshot: error: {str(exc).splitlines()[0]}", file=sys.stderr)
        return 1
    print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
