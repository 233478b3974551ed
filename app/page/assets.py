"""Any thread (fixed files, read only): what the page shows from static/: help pages, icons as data: URLs, the titlebar and
the row of gait icons. Fixed names only: nothing from the page becomes a path."""

from __future__ import annotations

import base64
import html
import json
from pathlib import Path

from viser.theme import TitlebarConfig, TitlebarImage

from cpg.paper import GAIT_NAMES, GAIT_SYMMETRIES

STATIC_DIR = Path(__file__).resolve().parents[2] / "static"  # app/page/assets.py -> the project
HELP_PAGES = ("gait", "network", "run", "plots", "export", "drive")


def help_text(name: str) -> str:
    """A help page of static/help (fixed names only; nothing from the page becomes a path)."""
    if name not in HELP_PAGES:
        raise ValueError(f"help page {name!r}: unknown")
    return (STATIC_DIR / "help" / f"{name}.md").read_text(encoding="utf-8")


def icon_data_url(name: str) -> str:
    """A PNG of static/icons (drawn by static/make_icons.py) as a data: URL (fixed names only)."""
    if name != "logo" and name not in GAIT_NAMES:
        raise ValueError(f"icon {name!r}: allowed are logo, {', '.join(GAIT_NAMES)}")
    file = "logo.png" if name == "logo" else f"gait_{name}.png"
    data = (STATIC_DIR / "icons" / file).read_bytes()
    return "data:image/png;base64," + base64.b64encode(data).decode("ascii")


PAGE_TITLE = "cpg8 dashboard"
"""The browser tab's title (viser's page says "Viser")."""


def page_title_html(title: str = PAGE_TITLE) -> str:
    """A hidden element that sets the browser tab's title: viser 1.1 has no API for it and its
    bundled ``<title>`` says "Viser", so an image from an empty data: URL sets
    ``document.title`` from its load and error handlers (viser renders HTML with innerHTML,
    which runs a handler but not a script). Fixed text only, escaped; never the page's input."""
    js = html.escape(f"document.title={json.dumps(title)}", quote=True)
    return f'<img src="data:," alt="" style="display:none" onload="{js}" onerror="{js}">'


ARROW_KEY_GUARD_SELECTOR = ("input,textarea,select,[contenteditable],[role=slider],[role=combobox],[role=listbox],"
                            "[role=option],[role=tab],[role=radio],[role=spinbutton]")
"""The page's elements that take the arrow keys themselves (sliders, fields, dropdowns, tab lists)."""


def arrow_key_guard_html() -> str:
    """A hidden element that keeps the arrow keys of a focused slider, field, dropdown or tab
    list from viser's hotkeys (issue 26, defect 1: two presses on the focused gamma slider also
    steered the robot). viser's command palette listens for its hotkeys on the document
    (Mantine's useHotkeys) and ignores only text fields; a keydown listener on the body, which the
    event passes after the focused widget (which still handles it) and before the document, stops
    an arrow key there when its target is such an element. With nothing focused the arrows still
    reach the hotkeys. Installed once per page by the handlers of an image from an empty data:
    URL, as :func:`page_title_html`. Fixed text only."""
    selector = json.dumps(ARROW_KEY_GUARD_SELECTOR)
    js = ("if(!window.cpg8ArrowGuard){window.cpg8ArrowGuard=1;document.body.addEventListener('keydown',"
          "function(e){var t=e.target;if(e.key&&e.key.indexOf('Arrow')===0&&t&&t.closest&&t.closest("
          f"{selector}))e.stopPropagation();}});}}")
    js = html.escape(js, quote=True)
    return f'<img src="data:," alt="" style="display:none" onload="{js}" onerror="{js}">'


def titlebar() -> TitlebarConfig:
    """The titlebar: the logo (the network cube of Fig. "8neuron"), no buttons."""
    image = TitlebarImage(image_url_light=icon_data_url("logo"), image_url_dark=None,
                          image_alt="cpg8: the eight-neuron network", href=None)
    return TitlebarConfig(buttons=None, image=image)


def gait_icons_html() -> str:
    """The five gaits' footfall icons (static/icons/gait_*.png) in one row, laid out like a
    labelled viser input so each icon stands above its button of "Target gait"."""
    figures = []
    for name in GAIT_NAMES:
        lags = ", ".join(f"{v:g}" for v in GAIT_SYMMETRIES[name].lags)
        tip = html.escape(f"{name}: stance of LF, RF, LH, RH over one cycle; "
                          f"phase lags of hip neurons 2, 3, 4 behind 1: {lags}")
        figures.append(f'<div style="flex:1 1 0;min-width:0;text-align:center" title="{tip}">'
                       f'<img src="{icon_data_url(name)}" alt="{name} footfalls" '
                       'style="width:100%;max-width:72px;vertical-align:middle"></div>')
    # Label column as viser's LabeledInput (7.25em, padding xs), inputs beside it (gap 0.375em).
    return (
        '<div style="display:flex;align-items:center;padding:0 var(--mantine-spacing-xs) 0.375em">'
        '<div style="width:7.25em;flex-shrink:0;padding-right:var(--mantine-spacing-xs);box-sizing:border-box;'
        'color:var(--mantine-color-dimmed);line-height:1.2">'
        '<div style="font-size:0.875em">Footfalls</div>'
        '<div style="font-size:0.7em">rows LF RF LH RH, one cycle</div></div>'
        '<div style="display:flex;gap:0.375em;flex:1;min-width:0">' + "".join(figures)
        + "</div></div>"
    )
