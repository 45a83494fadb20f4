"""Text masks and fitting text into a column."""

from __future__ import annotations

import pytest

from robosuite_sa.render.glyphs import ELLIPSIS, GlyphCache, default_font_paths


@pytest.fixture(scope="module")
def glyphs() -> GlyphCache:
    return GlyphCache(*default_font_paths())


@pytest.mark.parametrize("size", [8, 11, 23, 46])
def test_masks_share_the_line_height_and_cover_the_advance(glyphs: GlyphCache, size: int) -> None:
    for text in ("salt", "100%", "Äg", "assist \u03b1"):
        mask = glyphs.mask(text, size)
        assert mask.shape == (glyphs.line_height(size), glyphs.width(text, size) + 1)
        assert 0.0 <= mask.min() and mask.max() <= 1.0 and mask.max() > 0.9
        assert not mask.flags.writeable


def test_masks_are_cached(glyphs: GlyphCache) -> None:
    assert glyphs.mask("pepper", 20) is glyphs.mask("pepper", 20)
    assert glyphs.mask("pepper", 20) is not glyphs.mask("pepper", 20, bold=True)


def test_empty_text_has_an_empty_mask(glyphs: GlyphCache) -> None:
    assert glyphs.mask("", 12).shape == (glyphs.line_height(12), 0)


def test_bold_is_wider(glyphs: GlyphCache) -> None:
    assert glyphs.width("communication", 20, bold=True) > glyphs.width("communication", 20)


@pytest.mark.parametrize("max_width", [10, 25, 40, 80, 120])
def test_fit_cuts_with_an_ellipsis_to_the_longest_fitting_prefix(
    glyphs: GlyphCache, max_width: int
) -> None:
    text = "left of the plate"
    fitted = glyphs.fit(text, 12, max_width)
    assert glyphs.width(fitted, 12) <= max_width
    if fitted != text:
        assert fitted == "" or fitted.endswith(ELLIPSIS)
        prefix = fitted[:-1]
        assert text.startswith(prefix)
        longer = text[: len(prefix) + 1].rstrip() + ELLIPSIS
        if longer != fitted:
            assert glyphs.width(longer, 12) > max_width


def test_fit_keeps_text_that_fits(glyphs: GlyphCache) -> None:
    assert glyphs.fit("mug", 12, 100) == "mug"


def test_fit_gives_nothing_when_not_even_the_ellipsis_fits(glyphs: GlyphCache) -> None:
    assert glyphs.fit("salt", 12, 2) == ""
