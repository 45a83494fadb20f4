"""The screens a participant sees between trials: messages in large type and Likert items.

:class:`ScreenPainter` draws each screen into an upright RGB frame (what
:class:`~robosuite_sa.render.window.Window` shows) with pygame's own font (FreeSans bold,
bundled with pygame), and returns the screen's :class:`ScreenLayout` beside it: where each
line of text went and, for a Likert item, the box of each answer and which one is marked.
The text is drawn on the flat background, so a line's pixels are exactly what
:meth:`ScreenPainter.text` renders for that string (the tests read the screens that way).

Type is large on purpose (a 512-pixel window: 40-pixel titles, 30-pixel text): the
participant reads it at arm's length from a gamepad, not at a desk.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from robosuite_sa.errors import InvalidConfig
from robosuite_sa.render.layout import Rect

__all__ = ["BACKGROUND", "MARK", "TEXT", "ScreenLayout", "ScreenPainter", "TextLine"]

Color = tuple[int, int, int]
BACKGROUND: Color = (24, 26, 32)
TEXT: Color = (240, 240, 240)
DIM: Color = (160, 164, 176)
MARK: Color = (250, 200, 40)
"""The marked answer's box (the HUD's highlight yellow)."""
BOX: Color = (70, 74, 88)
"""An answer's box that is not marked."""


@dataclass(frozen=True)
class TextLine:
    """One line of text on a screen."""

    text: str
    rect: Rect
    px: int
    """The font's size in pixels."""
    color: Color
    background: Color = BACKGROUND


@dataclass(frozen=True)
class ScreenLayout:
    """What a screen shows and where."""

    lines: tuple[TextLine, ...] = ()
    boxes: tuple[Rect, ...] = ()
    """A Likert item's answer boxes, 1 to N from left to right."""
    marked: int | None = None
    """The marked answer (1-based), if any."""
    extra: dict[str, Any] = field(default_factory=dict)

    def text(self) -> str:
        """Every line's text, in reading order, one per line."""
        return "\n".join(line.text for line in self.lines)


class ScreenPainter:
    """Draws the session's screens at ``size`` x ``size`` pixels.

    Args:
        size: the window's width and height, 256 to 2048.
    """

    def __init__(self, size: int) -> None:
        if isinstance(size, bool) or not isinstance(size, int) or not 256 <= size <= 2048:
            raise InvalidConfig(f"screens need a window of 256 to 2048 pixels, got {size!r}")
        os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
        import pygame

        self._pg = pygame
        pygame.font.init()
        self.size = size
        self.margin = size // 16
        self.title_px = size // 12
        self.body_px = size // 17
        self.hint_px = size // 26
        self._fonts: dict[int, Any] = {}

    # ------------------------------------------------------------------ primitives
    def font(self, px: int) -> Any:
        """pygame's default font at ``px`` pixels (cached)."""
        if px not in self._fonts:
            self._fonts[px] = self._pg.font.Font(None, px)
        return self._fonts[px]

    def text(
        self, text: str, px: int, color: Color = TEXT, background: Color = BACKGROUND
    ) -> NDArray[np.uint8]:
        """One line of text as an upright ``(h, w, 3)`` image on ``background``."""
        surface = self.font(px).render(text, True, color, background)
        return np.ascontiguousarray(self._pg.surfarray.array3d(surface).swapaxes(0, 1))

    def wrap(self, text: str, px: int, width: int) -> list[str]:
        """``text`` broken into lines of at most ``width`` pixels at ``px`` (words kept whole;
        a blank line of the text starts a new paragraph)."""
        font, lines = self.font(px), []
        for paragraph in text.split("\n"):
            words, line = paragraph.split(), ""
            for word in words:
                candidate = f"{line} {word}".strip()
                if line and font.size(candidate)[0] > width:
                    lines.append(line)
                    line = word
                else:
                    line = candidate
            lines.append(line)
        return lines

    def _item_rows(self) -> tuple[int, int, int]:
        """``(top, step, most)`` of a Likert item's text: its first row, the rows' pitch and
        how many rows fit above the row of boxes (the layout scales with the size, so what
        fits at one size fits at every size, give or take a line's rounding)."""
        step = int(self.body_px * 1.15)
        top = self.margin + int(self.hint_px * 2.2)
        bottom = self.size * 11 // 20 + self.body_px  # the boxes' row, a little lower at most
        return top, step, (bottom - top) // step

    def item_lines(self, text: str) -> tuple[int, int]:
        """``(lines, most)``: how many lines a Likert item's ``text`` takes on the question
        screen, and how many fit above its row of boxes."""
        lines = len(self.wrap(text, self.body_px, self.size - 2 * self.margin))
        return lines, self._item_rows()[2]

    def check_item_fits(self, text: str, item_id: str = "") -> None:
        """Refuse a Likert item whose text does not fit its screen (InvalidConfig)."""
        lines, most = self.item_lines(text)
        if lines > most:
            _item_too_long(item_id, lines, most, len(text))

    def _canvas(self) -> NDArray[np.uint8]:
        return np.full((self.size, self.size, 3), BACKGROUND, dtype=np.uint8)

    def _put(
        self,
        frame: NDArray[np.uint8],
        text: str,
        px: int,
        x: int,
        y: int,
        color: Color = TEXT,
        background: Color = BACKGROUND,
        *,
        centre: bool = False,
    ) -> TextLine:
        image = self.text(text, px, color, background)
        h, w = image.shape[:2]
        if centre:
            x = x - w // 2
        x, y = max(0, min(x, self.size - w)), max(0, min(y, self.size - h))
        w, h = min(w, self.size - x), min(h, self.size - y)
        frame[y : y + h, x : x + w] = image[:h, :w]
        return TextLine(text, Rect(x, y, w, h), px, color, background)

    def _paragraph(
        self, frame: NDArray[np.uint8], text: str, px: int, y: int, color: Color = TEXT
    ) -> tuple[list[TextLine], int]:
        """``text`` wrapped and left-aligned from row ``y``; the lines and the next row."""
        lines = []
        step = int(px * 1.15)
        for line in self.wrap(text, px, self.size - 2 * self.margin):
            if line:
                lines.append(self._put(frame, line, px, self.margin, y, color))
            y += step
        return lines, y

    # ------------------------------------------------------------------ screens
    def message(
        self, title: str, body: str = "", hint: str = "", footer: str = ""
    ) -> tuple[NDArray[np.uint8], ScreenLayout]:
        """A title, a paragraph (``\\n`` separates paragraphs), the key to press at the bottom
        and an optional small footer (the researcher's keys)."""
        frame = self._canvas()
        lines = [self._put(frame, title, self.title_px, self.size // 2, self.margin, centre=True)]
        body_lines, _ = self._paragraph(
            frame, body, self.body_px, self.margin + int(self.title_px * 1.8)
        )
        lines += body_lines
        lines += self._bottom(frame, hint, footer)
        return frame, ScreenLayout(tuple(lines))

    def _bottom(self, frame: NDArray[np.uint8], hint: str, footer: str) -> list[TextLine]:
        lines = []
        y = self.size - self.margin - self.hint_px
        if footer:
            lines.append(
                self._put(frame, footer, self.hint_px, self.size // 2, y, DIM, centre=True)
            )
            y -= int(self.hint_px * 1.6)
        if hint:
            lines.append(
                self._put(
                    frame,
                    hint,
                    self.body_px,
                    self.size // 2,
                    y - self.body_px // 2,
                    MARK,
                    centre=True,
                )
            )
        return lines

    def likert(
        self,
        header: str,
        text: str,
        points: int,
        low: str,
        high: str,
        marked: int,
        *,
        labels: Sequence[str] = (),
        hint: str = "",
    ) -> tuple[NDArray[np.uint8], ScreenLayout]:
        """One Likert item: a small header (``Question 2 of 4``), the item's text, a row of
        ``points`` numbered boxes with ``marked`` filled, the two anchors under the ends, the
        marked answer's label (when the scale has labels) and the keys at the bottom."""
        if not 1 <= marked <= points:
            raise InvalidConfig(f"`marked` must be 1 to {points}, got {marked!r}")
        frame = self._canvas()
        lines = [self._put(frame, header, self.hint_px, self.margin, self.margin, DIM)]
        top, step, most = self._item_rows()
        item_lines, y = self._paragraph(frame, text, self.body_px, top)
        if y > top + most * step:  # the paragraph's rows, read off its end (no second wrap)
            _item_too_long("", (y - top) // step, most, len(text))
        lines += item_lines
        width = self.size - 2 * self.margin
        gap = max(2, width // (points * 8))
        side = min((width - gap * (points - 1)) // points, self.size // 9)
        row_w = points * side + (points - 1) * gap
        x0, y0 = (self.size - row_w) // 2, max(y + self.body_px // 2, self.size * 11 // 20)
        boxes = []
        for k in range(1, points + 1):
            box = Rect(x0 + (k - 1) * (side + gap), y0, side, side)
            boxes.append(box)
            fill = MARK if k == marked else BOX
            frame[box.slices] = fill
            ink = BACKGROUND if k == marked else TEXT
            number = self.text(str(k), self.body_px, ink, fill)
            h, w = number.shape[:2]
            ny, nx = box.y + (side - h) // 2, box.x + (side - w) // 2
            frame[ny : ny + h, nx : nx + w] = number
            lines.append(TextLine(str(k), Rect(nx, ny, w, h), self.body_px, ink, fill))
        anchor_y = y0 + side + self.hint_px // 2
        half = self.size // 2 - self.margin
        for anchor, left in ((low, True), (high, False)):
            for n, part in enumerate(self.wrap(anchor, self.hint_px, half)):
                image = self.text(part, self.hint_px, DIM)
                x = x0 if left else x0 + row_w - image.shape[1]
                lines.append(
                    self._put(
                        frame, part, self.hint_px, x, anchor_y + n * int(self.hint_px * 1.2), DIM
                    )
                )
        if labels:
            lines.append(
                self._put(
                    frame,
                    labels[marked - 1],
                    self.body_px,
                    self.size // 2,
                    anchor_y + int(self.hint_px * 3),
                    MARK,
                    centre=True,
                )
            )
        lines += self._bottom(frame, hint, "")
        return frame, ScreenLayout(tuple(lines), tuple(boxes), marked)


def _item_too_long(item_id: str, lines: int, most: int, chars: int) -> None:
    name = f" `{item_id}`" if item_id else ""
    raise InvalidConfig(
        f"questionnaire item{name} takes {lines} lines on the question screen ({chars} "
        f"characters); at most {most} fit: shorten it"
    )
