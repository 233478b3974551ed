"""User text on the page, shown as written: never rendered as markdown or HTML.

viser renders a markdown handle's content as markdown with HTML, so a settings key such as
``![img](http://host/x.png)`` or ``<b>`` would become an image request or bold text on
every page. :func:`literal` escapes it for CommonMark (a backslash before each ASCII
punctuation character) and for HTML (``<``, ``>`` and ``&`` as entities).
"""

from __future__ import annotations

import re

_MARKDOWN_PUNCTUATION = re.compile(r"([\\`*_{}\[\]()#+\-.!|~>])")
_HTML = {"&": "&amp;", "<": "&lt;", ">": "&gt;"}


def literal(text: str) -> str:
    """``text`` escaped so a markdown handle shows exactly these characters."""
    text = "".join(_HTML.get(c, c) for c in str(text))
    text = _MARKDOWN_PUNCTUATION.sub(r"\\\1", text)
    return text.replace("\n", " ")
