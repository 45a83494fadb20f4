"""The belief HUD's geometry: rectangles, the lengths for a text size, and where rows go.

Every length is a multiple of the text size ``t`` (:func:`metrics`); :func:`choose_metrics`
picks the largest ``t`` whose panel fits the frame, and :func:`plan_hud` lays the rows out
with it and places the panel in its corner of the frame (:func:`placed`).
"""

from __future__ import annotations

import dataclasses
import logging
from dataclasses import dataclass
from typing import Any

from robosuite_sa.render.glyphs import GlyphCache
from robosuite_sa.render.modes import MODES
from robosuite_sa.render.style import OverlayStyle

__all__ = [
    "GoalRowLayout",
    "HudLayout",
    "HudPlan",
    "Metrics",
    "Rect",
    "choose_metrics",
    "metrics",
    "placed",
    "plan_hud",
]

logger = logging.getLogger(__name__)


@dataclass(frozen=True)
class Rect:
    """An axis-aligned pixel rectangle: columns ``x .. x+width-1``, rows ``y .. y+height-1``."""

    x: int
    y: int
    width: int
    height: int

    @property
    def right(self) -> int:
        """One past the last column."""
        return self.x + self.width

    @property
    def bottom(self) -> int:
        """One past the last row."""
        return self.y + self.height

    @property
    def slices(self) -> tuple[slice, slice]:
        """``(rows, cols)`` for indexing an image: ``frame[rect.slices]`` (clipped at 0)."""
        return (
            slice(max(self.y, 0), max(self.bottom, 0)),
            slice(max(self.x, 0), max(self.right, 0)),
        )

    def contains(self, other: Rect) -> bool:
        """Whether ``other`` lies entirely inside this rectangle."""
        return (
            self.x <= other.x
            and self.y <= other.y
            and other.right <= self.right
            and other.bottom <= self.bottom
        )

    def shifted(self, dx: int, dy: int) -> Rect:
        """The same rectangle moved by ``(dx, dy)``."""
        return Rect(self.x + dx, self.y + dy, self.width, self.height)


def _shift_rects(obj: Any, dx: int, dy: int, fields: tuple[str, ...]) -> Any:
    """A copy of the dataclass ``obj`` with its :class:`Rect` ``fields`` moved by ``(dx, dy)``."""
    return dataclasses.replace(obj, **{f: getattr(obj, f).shifted(dx, dy) for f in fields})


@dataclass(frozen=True)
class GoalRowLayout:
    """Where one goal's row is drawn, in frame pixels.

    The bar's fill covers the first ``round(belief * bar.width)`` columns of ``bar``.
    """

    name: str
    """The goal's name."""
    label: str
    """The name as drawn in the regular font: cut with an ellipsis when it does not fit
    ``name_box``. The highlighted goal is drawn in bold, cut to the same box."""
    row: Rect
    name_box: Rect
    bar: Rect
    percent: Rect

    def shifted(self, dx: int, dy: int) -> GoalRowLayout:
        """The same row moved by ``(dx, dy)``."""
        return _shift_rects(self, dx, dy, ("row", "name_box", "bar", "percent"))


@dataclass(frozen=True)
class HudLayout:
    """The HUD's geometry for one frame size and goal set, in frame pixels."""

    frame_shape: tuple[int, int]
    """``(H, W)`` of the frame."""
    text_px: int
    """Text size in pixels (Pillow font size) the HUD is rendered at."""
    panel: Rect
    """The whole HUD; nothing outside it is ever changed."""
    header: Rect
    """The mode, then the phase: right of it (``rows``) or on a second line (``stacked``)."""
    goals: tuple[GoalRowLayout, ...]
    alpha_bar: Rect
    """The alpha gauge; its fill covers ``alpha * alpha_bar.width``."""
    alpha_value: Rect
    """Where alpha is printed as a number."""
    fits: bool
    """False when even ``min_text_px`` text does not fit and the panel is clipped."""

    def shifted(self, dx: int, dy: int) -> HudLayout:
        """The same HUD moved by ``(dx, dy)`` within the same frame."""
        moved = _shift_rects(self, dx, dy, ("panel", "header", "alpha_bar", "alpha_value"))
        return dataclasses.replace(moved, goals=tuple(g.shifted(dx, dy) for g in self.goals))


@dataclass(frozen=True)
class Metrics:
    """Every length of the HUD for text size ``t`` (pixels), and the rows built from them."""

    t: int
    stacked: bool
    pad: int
    gap: int
    line_h: int
    bar_h: int
    row_gap: int
    rule: int
    sep: int
    name_w: int
    bar_w: int
    value_w: int
    radius: int

    @property
    def row_h(self) -> int:
        return self.line_h + self.bar_h + self.row_gap if self.stacked else self.line_h

    @property
    def inner_w(self) -> int:
        if self.stacked:
            return self.name_w + self.gap + self.value_w
        return self.name_w + self.gap + self.bar_w + self.gap + self.value_w

    @property
    def panel_w(self) -> int:
        return 2 * self.pad + self.inner_w

    def panel_h(self, n_rows: int, header_lines: int) -> int:
        """Header, rule, ``n_rows`` goal rows, rule, alpha row, with padding."""
        return (
            2 * self.pad
            + header_lines * self.line_h
            + (n_rows + 1) * self.row_h
            - self.row_gap  # none below the alpha gauge: the padding is enough
            + 2 * (2 * self.sep + self.rule)
        )

    def row(self, y: int) -> tuple[Rect, Rect, Rect, Rect]:
        """``(row, name_box, bar, percent)`` of a row whose top is ``y`` (panel coordinates)."""
        x = self.pad
        name = Rect(x, y, self.name_w, self.line_h)
        if self.stacked:
            percent = Rect(x + self.name_w + self.gap, y, self.value_w, self.line_h)
            bar = Rect(x, y + self.line_h, self.inner_w, self.bar_h)
        else:
            bar_x = x + self.name_w + self.gap
            bar = Rect(bar_x, y + (self.line_h - self.bar_h) // 2, self.bar_w, self.bar_h)
            percent = Rect(bar_x + self.bar_w + self.gap, y, self.value_w, self.line_h)
        return Rect(x, y, self.inner_w, self.row_h), name, bar, percent


def metrics(t: int, glyphs: GlyphCache, stacked: bool) -> Metrics:
    """Lengths in units of the text size ``t``.

    ::

        pad = 0.55 t   gap = 0.45 t   value column = width of "100%" in bold (~ 2.9 t)
        stacked (name and percentage on a line, the bar under them, full width):
            text line = max(line box, 1.2 t)   bar height = 0.42 t   gap under it = 0.4 t
            name column = 5.2 t (wider if a bold mode name needs it)
            panel width = 2 pad + name + gap + value   (~ 9.85 t)
        rows (name, bar and percentage on one line):
            text line = max(line box, 1.4 t)   bar height = 0.55 t   bar = 4.2 t
            name column = 5.2 t   panel width = 2 pad + name + 2 gap + bar + value  (~ 13.4 t)
        panel height = 2 pad + text line + (goals + 1) * row height + 2 * (2 sep + rule)
        with sep = 0.3 t and rule = t / 14 (the two dividers).
    """
    value_w = max(glyphs.width("100%", t, bold=True), glyphs.width("0.00", t))
    box = max(glyphs.line_height(t), glyphs.line_height(t, bold=True))
    gap = max(2, round(0.45 * t))
    name_w = round(5.2 * t)
    if stacked:  # the header line must hold every mode name uncut (bold "communication")
        mode_w = max(glyphs.width(mode, t, bold=True) for mode in MODES)
        name_w = max(name_w, mode_w - gap - value_w)
    return Metrics(
        t=t,
        stacked=stacked,
        pad=max(2, round(0.55 * t)),
        gap=gap,
        line_h=max(box, round((1.2 if stacked else 1.4) * t)),
        bar_h=max(3, round((0.42 if stacked else 0.55) * t)),
        row_gap=max(1, round(0.4 * t)) if stacked else 0,
        rule=max(1, round(t / 14)),
        sep=max(1, round(0.3 * t)),
        name_w=name_w,
        bar_w=max(4, round(4.2 * t)),
        value_w=value_w,
        radius=max(1, round(0.45 * t)),
    )


def choose_metrics(
    style: OverlayStyle, glyphs: GlyphCache, height: int, width: int, n_rows: int, header_lines: int
) -> tuple[Metrics, bool]:
    """The largest text size whose panel (and a margin of ``pad``) fits the frame.

    From ``t = max(min_text_px, round(text_height * min(H, W)))`` down one pixel at a time to
    ``min_text_px``; the second value is False when even that does not fit (the panel is
    then clipped).
    """
    t = max(style.min_text_px, round(style.text_height * min(height, width)))
    while True:
        m = metrics(t, glyphs, stacked=style.layout == "stacked")
        ph = m.panel_h(n_rows, header_lines)
        if m.panel_w + 2 * m.pad <= width and ph + 2 * m.pad <= height:
            return m, True
        if t <= style.min_text_px:
            logger.debug(
                "HUD for %d rows does not fit a %dx%d frame; clipping it", n_rows, width, height
            )
            return m, False
        t -= 1


@dataclass(frozen=True)
class HudPlan:
    """Everything about a HUD's geometry for one frame size and goal set."""

    metrics: Metrics
    """The lengths for the chosen text size."""
    layout: HudLayout
    """In frame pixels, the panel in its corner."""
    local: HudLayout
    """The same in panel coordinates (the panel's top-left at 0, 0)."""
    rules: tuple[Rect, Rect]
    """The dividers under the header and above the alpha gauge (panel coordinates)."""
    alpha_label: Rect
    """Where the alpha gauge's label goes (panel coordinates)."""
    no_goals: Rect
    """Where the "no goals" line goes when the goal set is empty (panel coordinates)."""


def plan_hud(
    style: OverlayStyle,
    glyphs: GlyphCache,
    frame_shape: tuple[int, int],
    names: tuple[str, ...],
    header_lines: int,
) -> HudPlan:
    """Header, rule, one row per goal (one "no goals" row if none), rule, alpha row, at the
    largest text size that fits (:func:`choose_metrics`), placed in ``style.corner``."""
    height, width = frame_shape
    n_rows = max(len(names), 1)
    m, fits = choose_metrics(style, glyphs, height, width, n_rows, header_lines)
    header = Rect(m.pad, m.pad, m.inner_w, header_lines * m.line_h)
    rule1 = Rect(m.pad, header.bottom + m.sep, m.inner_w, m.rule)
    goals_y = rule1.bottom + m.sep
    rows = []
    for i, name in enumerate(names):
        row, name_box, bar, percent = m.row(goals_y + i * m.row_h)
        label = glyphs.fit(name, m.t, m.name_w)
        rows.append(GoalRowLayout(name, label, row, name_box, bar, percent))
    rule2 = Rect(m.pad, goals_y + n_rows * m.row_h + m.sep, m.inner_w, m.rule)
    _, alpha_label, alpha_bar, alpha_value = m.row(rule2.bottom + m.sep)
    local = HudLayout(
        frame_shape=(height, width),
        text_px=m.t,
        panel=Rect(0, 0, m.panel_w, m.panel_h(n_rows, header_lines)),
        header=header,
        goals=tuple(rows),
        alpha_bar=alpha_bar,
        alpha_value=alpha_value,
        fits=fits,
    )
    return HudPlan(
        metrics=m,
        layout=placed(local, style.corner, m.pad),
        local=local,
        rules=(rule1, rule2),
        alpha_label=alpha_label,
        no_goals=Rect(m.pad, goals_y, m.inner_w, m.line_h),
    )


def placed(local: HudLayout, corner: str, pad: int) -> HudLayout:
    """``local`` moved into ``corner`` of its frame, ``pad`` pixels from the edges.

    A panel that does not fit keeps its top-left (the mode and the first goals) visible.
    """
    height, width = local.frame_shape
    x0 = pad if corner.endswith("left") else width - pad - local.panel.width
    y0 = pad if corner.startswith("top") else height - pad - local.panel.height
    if not local.fits:
        x0, y0 = max(x0, 0), max(y0, 0)
    return local.shifted(x0, y0)
