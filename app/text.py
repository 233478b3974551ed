"""User text on the page, shown as written: never rendered as markdown or HTML.

viser renders a markdown handle's content as markdown with HTML, so a settings key such as
``![img](http://host/x.png)`` or ``<b>`` would become an image request or bold text on
every page. :func:`literal` escapes it for CommonMark (a backslash before each ASCII
punctuation character) and for HTML (``<``, ``>`` and ``&`` as entities).
"""

from __future__ import annotations

import string

_HTML = {"&": "&amp;", "<": "&lt;", ">": "&gt;"}
_ESCAPED = {c: "\\" + c for c in string.punctuation if c not in _HTML}
"""Every other ASCII punctuation character gets a backslash: CommonMark allows it before any
of them, and it also breaks GFM's literal autolinks (``http\\://``, ``www\\.``, ``a\\@b``),
inside which escapes would not be processed."""


def literal(text: str) -> str:
    """``text`` escaped so a markdown handle shows exactly these characters."""
    return "".join(_HTML.get(c) or _ESCAPED.get(c, c) for c in str(text).replace("\n", " "))
