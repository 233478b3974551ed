"""app.text.literal: user text rendered by a CommonMark renderer with HTML shows as written."""

from hypothesis import given, strategies as st
from markdown_it import MarkdownIt

from app.text import literal

RENDER = MarkdownIt("commonmark", {"html": True})


def _rendered_text(markdown: str) -> str:
    """The text a browser shows for ``markdown`` (entities decoded, tags dropped)."""
    import html
    import re

    out = RENDER.render(markdown)
    assert "<img" not in out and "<b>" not in out and "<strong>" not in out and "<em>" not in out
    return html.unescape(re.sub(r"<[^>]+>", "", out)).replace("\u2060", "").strip()  # word joiners: invisible


def test_markdown_and_html_in_user_text_stay_literal():
    for text in ("![img](http://127.0.0.1:9999/pwned.png)", "<b>bold</b>", "**x**", "`code`", "__class__",
                 "[link](javascript:alert(1))", "# heading", "a | b", "1. item", "- item", "&amp;"):
        assert _rendered_text(literal(text)) == text


@given(st.text(alphabet=st.characters(min_codepoint=32, max_codepoint=126), max_size=40))
def test_any_printable_ascii_renders_as_itself(text):
    assert _rendered_text(literal(text)) == text.strip()
