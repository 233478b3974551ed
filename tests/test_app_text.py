"""app.protocol.text.literal: user text rendered by a CommonMark renderer with HTML shows as written."""

from hypothesis import given, strategies as st
from markdown_it import MarkdownIt

from app.protocol.text import literal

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


def test_the_gait_help_explains_omega_and_k_as_the_library_defines_them():
    """The page's explanation of omega and k (static/help/gait.md) names the legs each moves,
    as cpg.analysis.d4's permutations do with cpg.paper.constants.LEG_OF_PAIR (neurons 1-4)."""
    import re

    from app.page.assets import help_text
    from cpg.paper.constants import LEG_OF_PAIR
    from cpg.analysis.d4 import D4

    text = help_text("gait")
    legs = re.search(r"\((LH(?: -> \w\w)+)\)", text.replace("\n", " ")).group(1).split(" -> ")
    omega = D4["omega"]
    assert legs[0] == legs[-1] and len(legs) == 5
    for a, b in zip(legs, legs[1:]):
        assert LEG_OF_PAIR[omega(LEG_OF_PAIR.index(a) + 1) - 1] == b
    k = D4["k"]
    for a, b in re.findall(r"\b([LR][HF]) with ([LR][HF])\b", text):
        assert LEG_OF_PAIR[k(LEG_OF_PAIR.index(a) + 1) - 1] == b
    assert "*omega* = (1324)" in text and "*k* = (13)(24)" in text and "Walk: H = Z4(omega), K = 1" in text
