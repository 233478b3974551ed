"""Any thread: text for the page: user text shown as written, never rendered as markdown or
HTML (:func:`literal`), and an exception as one line (:func:`error_text`).

viser renders a markdown handle's content as markdown with HTML, so a settings key such as
``![img](http://host/x.png)`` or ``<b>`` would become an image request or bold text on
every page. :func:`literal` writes each ASCII punctuation character as a numeric
character reference.
"""

from __future__ import annotations

import string
import traceback

_ESCAPED = {c: f"&#{ord(c)};" for c in string.punctuation}
"""Every ASCII punctuation character as a numeric character reference: CommonMark decodes it
to the character itself and never reads it as markup, and GFM's literal autolinks
(``http://``, ``www.``, ``a@b``), which backslash escapes do not stop, no longer match."""


_UNLINKED = (("://", ":\u2060//"), ("www.", "www\u2060."), ("@", "\u2060@"))
"""viser's page also turns URL-like text into links after markdown: an invisible word joiner
(U+2060) inside ``://``, ``www.`` and before ``@`` keeps them plain text."""


def literal(text: str) -> str:
    """``text`` escaped so a markdown handle shows exactly these characters."""
    text = str(text).replace("\n", " ")
    for pattern, unlinked in _UNLINKED:
        text = text.replace(pattern, unlinked)
    return "".join(_ESCAPED.get(c, c) for c in text)


def error_text(exc: BaseException) -> str:
    """An exception as one line for the message line: its type, its text and where it was raised."""
    text = f"{type(exc).__name__}: {exc}"
    where = traceback.extract_tb(exc.__traceback__)[-1] if exc.__traceback__ else None
    if where is not None:
        text += f" ({where.filename.rsplit('/', 1)[-1]}:{where.lineno})"
    return text
