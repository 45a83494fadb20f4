"""Text rendered once per (text, size) into alpha masks, for fast per-frame composition.

Drawing text with Pillow costs tens of microseconds per string; a HUD redrawn every control
step would spend most of its budget there. A :class:`GlyphCache` renders each distinct string
once, at the exact pixel size it is shown at (never upscaled), and keeps the result as a
``float32`` coverage mask in ``[0, 1]`` that the overlay blends with numpy slicing.

Every mask of one size has the same height, the font's line box ``ascent + descent``, with
the baseline ``ascent`` pixels below the top, so strings placed at the same ``y`` share a
baseline.
"""

from __future__ import annotations

import logging
import math
from functools import lru_cache
from pathlib import Path

import numpy as np
from numpy.typing import NDArray
from PIL import Image, ImageDraw, ImageFont

from robosuite_sa.errors import InvalidConfig

__all__ = ["ELLIPSIS", "GlyphCache", "default_font_paths"]

logger = logging.getLogger(__name__)

ELLIPSIS = "\u2026"
"""Appended to text cut to fit its column."""

_MAX_ENTRIES = 8192  # bounds memory if callers feed ever-new strings (e.g. free-form phases)


@lru_cache(maxsize=1)
def default_font_paths() -> tuple[str, str]:
    """Paths of DejaVu Sans and DejaVu Sans Bold, the fonts matplotlib always ships.

    Read from matplotlib's data directory rather than through ``font_manager.findfont`` so
    no font cache is built and no system font can be substituted.

    Raises:
        InvalidConfig: if the matplotlib installation lacks them.
    """
    import matplotlib  # deferred: only needed to locate the font files

    ttf = Path(matplotlib.get_data_path()) / "fonts" / "ttf"
    regular, bold = ttf / "DejaVuSans.ttf", ttf / "DejaVuSans-Bold.ttf"
    for path in (regular, bold):
        if not path.is_file():
            raise InvalidConfig(f"matplotlib's DejaVu font is missing: {path}")
    return str(regular), str(bold)


@lru_cache(maxsize=64)
def _load_font(path: str, size: int) -> ImageFont.FreeTypeFont:
    try:
        return ImageFont.truetype(path, size)
    except OSError as exc:
        raise InvalidConfig(f"cannot load the TrueType font {path!r}: {exc}") from exc


class GlyphCache:
    """Coverage masks of strings, rendered at their display size and memoised.

    Args:
        font_path: a TrueType font for ordinary text.
        bold_font_path: a TrueType font for emphasised text.

    Raises:
        InvalidConfig: if a font cannot be loaded (checked lazily, at first use of a size).
    """

    def __init__(self, font_path: str, bold_font_path: str) -> None:
        self._paths = (font_path, bold_font_path)
        self._masks: dict[tuple[str, int, bool], NDArray[np.float32]] = {}
        self._fitted: dict[tuple[str, int, bool, int], str] = {}

    def font(self, size: int, bold: bool = False) -> ImageFont.FreeTypeFont:
        """The font at ``size`` pixels (Pillow's size: the em square, in pixels)."""
        return _load_font(self._paths[int(bold)], size)

    def line_height(self, size: int, bold: bool = False) -> int:
        """Height of every mask of this size: ``ascent + descent`` in pixels."""
        ascent, descent = self.font(size, bold).getmetrics()
        return int(ascent + descent)

    def width(self, text: str, size: int, bold: bool = False) -> int:
        """Advance width of ``text`` in whole pixels (rounded up)."""
        return math.ceil(self.font(size, bold).getlength(text))

    def mask(self, text: str, size: int, bold: bool = False) -> NDArray[np.float32]:
        """Coverage of ``text`` as a read-only ``(line_height, width)`` array in ``[0, 1]``.

        Empty text gives a ``(line_height, 0)`` mask.
        """
        key = (text, size, bold)
        cached = self._masks.get(key)
        if cached is not None:
            return cached
        font = self.font(size, bold)
        ascent, descent = font.getmetrics()
        height = int(ascent + descent)
        width = self.width(text, size, bold)
        if width == 0:
            mask = np.zeros((height, 0), dtype=np.float32)
        else:
            # One spare column: antialiasing may spill past the advance width.
            image = Image.new("L", (width + 1, height), 0)
            ImageDraw.Draw(image).text((0, ascent), text, font=font, fill=255, anchor="ls")
            mask = np.asarray(image, dtype=np.float32) * np.float32(1.0 / 255.0)
        mask.setflags(write=False)
        if len(self._masks) >= _MAX_ENTRIES:
            logger.debug("glyph cache full (%d strings); clearing it", len(self._masks))
            self._masks.clear()
        self._masks[key] = mask
        return mask

    def fit(self, text: str, size: int, max_width: int, bold: bool = False) -> str:
        """``text`` itself if it fits in ``max_width`` pixels, else its longest prefix + ``…``.

        Returns the empty string when not even the ellipsis fits.
        """
        key = (text, size, bold, max_width)
        cached = self._fitted.get(key)
        if cached is not None:
            return cached
        fitted = self._fit_uncached(text, size, max_width, bold)
        if len(self._fitted) >= _MAX_ENTRIES:
            self._fitted.clear()
        self._fitted[key] = fitted
        return fitted

    def _fit_uncached(self, text: str, size: int, max_width: int, bold: bool) -> str:
        if self.width(text, size, bold) <= max_width:
            return text
        if self.width(ELLIPSIS, size, bold) > max_width:
            return ""
        # Binary search over prefix lengths: width grows with the prefix (no kerning surprise
        # large enough to matter at this scale), so the largest fitting k is well defined.
        lo, hi = 0, len(text)
        while lo < hi:
            k = (lo + hi + 1) // 2
            if self.width(text[:k].rstrip() + ELLIPSIS, size, bold) <= max_width:
                lo = k
            else:
                hi = k - 1
        return text[:lo].rstrip() + ELLIPSIS
