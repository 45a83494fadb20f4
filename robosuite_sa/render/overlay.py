"""The belief HUD: the paper's "interface", drawn on an offscreen frame.

In the paper's user studies the robot "communicated its current belief b(theta) as percentages
using a digital interface". :class:`BeliefOverlay` draws that interface on an upright RGB
frame: one row per candidate goal with its name, a bar of length ``b(theta_i)`` and the
percentage; the most likely goal highlighted (amber while the robot is unsure, green once it
is confident); the arbitration weight alpha as a gauge; the mode and the task phase. It is
shown only in the modes that show the belief (``communication`` and ``aligned``, see
:func:`~robosuite_sa.render.shows_interface`).

Speed: a draw must fit in a control step next to the simulator (target 1 ms at 512x512 with
five goals). Everything that does not change from frame to frame (panel, bar tracks, labels)
is composed once per frame size and goal set into a premultiplied layer; text is rendered once
per string and size into coverage masks (:class:`~robosuite_sa.render.glyphs.GlyphCache`).
A draw then costs one blend of the cached layer over the HUD region plus a few small blends
for the bar fills and the changing text, all numpy slicing; pixels outside the panel are never
touched.
"""

from __future__ import annotations

import dataclasses
import logging
import math
from collections import OrderedDict
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from robosuite_sa.assist.goals import check_goal_names
from robosuite_sa.checks import check_color, check_number
from robosuite_sa.errors import InvalidConfig, InvalidInput, unknown_name
from robosuite_sa.render.frames import check_frame
from robosuite_sa.render.glyphs import GlyphCache, default_font_paths
from robosuite_sa.render.modes import MODES, check_mode, shows_interface

__all__ = [
    "CORNERS",
    "LAYOUTS",
    "BeliefOverlay",
    "GoalRowLayout",
    "HudLayout",
    "HudState",
    "OverlayStyle",
    "Rect",
]

logger = logging.getLogger(__name__)

Color = tuple[int, int, int]

CORNERS: tuple[str, ...] = ("top-left", "top-right", "bottom-left", "bottom-right")
"""Where the HUD panel can sit in the frame."""

LAYOUTS: tuple[str, ...] = ("stacked", "rows")
"""How a goal's name, bar and percentage are arranged (see ``OverlayStyle.layout``)."""

ALPHA_LABEL = "assist \u03b1"
"""Label of the alpha gauge (``α``: the share of the robot's action in the blend)."""

NO_GOALS_LABEL = "no goals"
"""Shown in place of the goal rows when the phase has no candidate goal."""

_BELIEF_TOLERANCE = 1e-6  # belief entries may exceed 1 by float round-off
_TIE_TOLERANCE = 1e-9  # a lead smaller than this is a tie: nothing is highlighted
_TRACK_OPACITY = 0.9
_RULE_OPACITY = 0.45
_LAYOUT_CACHE_SIZE = 8
_MAX_STAMP_BYTES = 64 * 2**20  # bounds memory when callers feed ever-new strings (phases)


# ----------------------------------------------------------------------------------- style


@dataclass(frozen=True, kw_only=True)
class OverlayStyle:
    """How the HUD looks and where it sits. Every field has a working default.

    Sizes scale with the frame: the text is ``text_height * min(H, W)`` pixels (never below
    ``min_text_px``) and every other length is a multiple of that text size ``t`` (see
    :meth:`BeliefOverlay.layout`), so a 1024x1024 frame shows the same HUD as a 256x256
    one, four times larger and rendered at that size.

    Raises:
        InvalidConfig: on a value out of its range.
        UnknownName: on an unknown ``corner``, listing :data:`CORNERS`.
    """

    corner: str = "top-left"
    """Corner of the frame the panel sits in; one of :data:`CORNERS`."""
    layout: str = "stacked"
    """``stacked``: each goal's name and percentage on a line with its bar underneath, a
    narrow panel (about 40% of a square frame) that leaves robosuite's frontview robot in the
    middle visible. ``rows``: name, bar and percentage on one line, a wider, shorter panel
    (about 60% of the width) for wide frames. One of :data:`LAYOUTS`."""
    confident_threshold: float = 0.6
    """Belief at or above which the most likely goal turns green ("confident"). 0.6 is above
    one half, so a confident goal always holds more belief than all the others together, and
    below the 0.95 clip of the paper's reference code, so the green state is reachable."""
    panel_opacity: float = 0.62
    """Opacity of the dark panel behind the HUD, in [0, 1]: the scene stays visible."""
    opacity: float = 1.0
    """Opacity of the whole HUD (panel, bars and text), in [0, 1]."""
    text_height: float = 0.04
    """Text size as a fraction of the frame's shorter side: 10 px at 256, 41 px at 1024."""
    min_text_px: int = 8
    """Smallest text size in pixels; below it text is unreadable, so the panel is clipped."""
    show_intended_goal: bool = False
    """Mark the operator's intended goal. Off by default: the robot does not know it, and
    showing it would tell the operator what the robot cannot."""
    font_path: str | None = None
    """TrueType font for ordinary text; ``None`` uses matplotlib's DejaVu Sans."""
    bold_font_path: str | None = None
    """TrueType font for the mode and the highlighted goal; ``None``: DejaVu Sans Bold
    (or ``font_path`` when only that is given)."""
    panel_color: Color = (14, 18, 26)
    text_color: Color = (236, 239, 244)
    muted_color: Color = (150, 160, 178)
    track_color: Color = (60, 68, 84)
    bar_color: Color = (170, 184, 206)
    """Bar of every goal but the most likely one."""
    leading_color: Color = (245, 180, 60)
    """Highlight of the most likely goal while its belief is below ``confident_threshold``."""
    confident_color: Color = (70, 212, 105)
    """Highlight of the most likely goal once its belief reaches ``confident_threshold``."""
    alpha_color: Color = (86, 170, 255)
    intended_color: Color = (236, 96, 200)

    def __post_init__(self) -> None:
        if self.corner not in CORNERS:
            raise unknown_name("corner", self.corner, CORNERS)
        if self.layout not in LAYOUTS:
            raise unknown_name("layout", self.layout, LAYOUTS)
        set_ = object.__setattr__
        set_(
            self,
            "confident_threshold",
            check_number("confident_threshold", self.confident_threshold, 0.0, 1.0, lo_open=True),
        )
        set_(self, "panel_opacity", check_number("panel_opacity", self.panel_opacity, 0.0, 1.0))
        set_(self, "opacity", check_number("opacity", self.opacity, 0.0, 1.0))
        text_height = float(self.text_height)
        if not (math.isfinite(text_height) and 0.0 < text_height <= 0.25):
            raise InvalidConfig(f"`text_height` must be in (0, 0.25], got {self.text_height!r}")
        set_(self, "text_height", text_height)
        if isinstance(self.min_text_px, bool) or not isinstance(self.min_text_px, int):
            raise InvalidConfig(f"`min_text_px` must be an int, got {self.min_text_px!r}")
        if not 4 <= self.min_text_px <= 200:
            raise InvalidConfig(f"`min_text_px` must be in [4, 200], got {self.min_text_px}")
        for f in dataclasses.fields(self):
            if f.name.endswith("_color"):
                set_(self, f.name, check_color(f.name, getattr(self, f.name)))


# ------------------------------------------------------------------------------- HUD state


@dataclass(frozen=True, eq=False)
class HudState:
    """What the HUD shows at one instant.

    Args:
        goal_names: the candidate goals of the current phase, unique strings.
        belief: ``(G,)`` belief per goal, each in ``[0, 1]`` (normally summing to 1, which is
            not enforced: the HUD shows what it is given). Stored as a read-only copy.
        alpha: the arbitration weight in ``[0, 1]``.
        mode: one of ``teleop``, ``learning``, ``communication``, ``aligned``.
        phase: the task phase, shown as text (empty: not shown).
        intended_goal: the operator's goal, one of ``goal_names`` or ``None``. Drawn only
            with ``OverlayStyle.show_intended_goal``.

    Raises:
        InvalidInput: on a belief of the wrong length, with NaN/inf or out of ``[0, 1]``, an
            alpha out of ``[0, 1]``, or goal names that are not unique strings.
        UnknownName: on an unknown mode or an intended goal not among ``goal_names``.
    """

    goal_names: tuple[str, ...]
    belief: NDArray[np.float64]
    alpha: float
    mode: str
    phase: str = ""
    intended_goal: str | None = None

    def __init__(
        self,
        *,
        goal_names: Sequence[str],
        belief: ArrayLike,
        alpha: float,
        mode: str,
        phase: str = "",
        intended_goal: str | None = None,
    ) -> None:
        names = check_goal_names(goal_names, allow_none=True)
        try:
            b = np.array(belief, dtype=np.float64)
        except (TypeError, ValueError) as exc:
            raise InvalidInput(f"`belief` must be a numeric (G,) array: {exc}") from exc
        if b.shape != (len(names),):
            raise InvalidInput(
                f"`belief` must have shape ({len(names)},) for {len(names)} goal "
                f"names, got shape {b.shape}"
            )
        if not np.all(np.isfinite(b)):
            raise InvalidInput(f"`belief` must be finite (no NaN or inf), got {b.tolist()}")
        if np.any(b < 0.0) or np.any(b > 1.0 + _BELIEF_TOLERANCE):
            raise InvalidInput(f"`belief` entries must be in [0, 1], got {b.tolist()}")
        b.setflags(write=False)
        try:
            a = float(alpha)
        except (TypeError, ValueError) as exc:
            raise InvalidInput(f"`alpha` must be a number in [0, 1], got {alpha!r}") from exc
        if not (math.isfinite(a) and 0.0 <= a <= 1.0):
            raise InvalidInput(f"`alpha` must be in [0, 1], got {alpha!r}")
        if not isinstance(phase, str):
            raise InvalidInput(f"`phase` must be a string, got {phase!r}")
        if intended_goal is not None and intended_goal not in names:
            raise unknown_name("intended goal", intended_goal, names)
        set_ = object.__setattr__
        set_(self, "goal_names", names)
        set_(self, "belief", b)
        set_(self, "alpha", a)
        set_(self, "mode", check_mode(mode))
        set_(self, "phase", phase)
        set_(self, "intended_goal", intended_goal)

    @classmethod
    def from_mapping(
        cls,
        belief: Mapping[str, float],
        *,
        alpha: float,
        mode: str,
        phase: str = "",
        intended_goal: str | None = None,
    ) -> HudState:
        """Build from a belief keyed by goal name (e.g. ``info["assist"]["belief"]``).

        Goals keep the mapping's order.
        """
        return cls(
            goal_names=tuple(belief),
            belief=list(belief.values()),
            alpha=alpha,
            mode=mode,
            phase=phase,
            intended_goal=intended_goal,
        )

    @property
    def most_likely(self) -> int | None:
        """Index of the goal with the highest belief, or ``None`` on a tie or with no goals."""
        if len(self.belief) == 0:
            return None
        top = int(np.argmax(self.belief))
        if len(self.belief) > 1:
            runner_up = np.partition(self.belief, -2)[-2]
            if self.belief[top] - runner_up <= _TIE_TOLERANCE:
                return None
        return top


# ---------------------------------------------------------------------------------- layout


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


@dataclass(frozen=True)
class _Metrics:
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


def _metrics(t: int, glyphs: GlyphCache, stacked: bool) -> _Metrics:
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
    return _Metrics(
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


def _rounded_rect_mask(height: int, width: int, radius: float) -> NDArray[np.float32]:
    """Antialiased coverage of a rectangle with rounded corners.

    Coverage of the pixel centred at ``p`` is ``clip(r - d(p) + 1/2, 0, 1)`` where ``d`` is
    the distance from ``p`` to the rectangle shrunk by ``r`` on every side.
    """
    r = min(radius, height / 2.0, width / 2.0)
    ys = np.arange(height, dtype=np.float32) + 0.5
    xs = np.arange(width, dtype=np.float32) + 0.5
    dy = np.maximum(np.maximum(r - ys, ys - (height - r)), 0.0)
    dx = np.maximum(np.maximum(r - xs, xs - (width - r)), 0.0)
    d = np.sqrt(dy[:, None] ** 2 + dx[None, :] ** 2)
    return np.clip(r - d + 0.5, 0.0, 1.0).astype(np.float32)


class _Layer:
    """A premultiplied RGBA layer the static parts are composed into ("over" operator)."""

    def __init__(self, height: int, width: int) -> None:
        self.alpha = np.zeros((height, width), dtype=np.float32)
        self.color = np.zeros((height, width, 3), dtype=np.float32)

    def over(self, rect: Rect, mask: NDArray[np.float32], color: Color, opacity: float) -> None:
        """Composite ``color`` with coverage ``mask * opacity`` over ``rect``."""
        m = mask[: rect.height, : rect.width] * np.float32(opacity)
        rows, cols = rect.slices
        self.alpha[rows, cols] = self.alpha[rows, cols] * (1.0 - m) + m
        self.color[rows, cols] = (
            self.color[rows, cols] * (1.0 - m[..., None])
            + np.asarray(color, np.float32) * m[..., None]
        )


class _Stamp:
    """A coloured coverage mask ready to blend: ``out <- out * keep + add``.

    ``keep = 1 - m`` and ``add = m * (colour + 1/2)`` for coverage ``m``, both stored as
    contiguous ``(h, w, 3)`` arrays: numpy is several times slower when it must broadcast a
    length-3 colour axis, and these two in-place operations are the whole per-pixel cost.
    Rows and columns without ink are trimmed off (``dx``, ``dy`` locate what is kept inside
    the nominal ``shape``), since blending them would change nothing.
    """

    __slots__ = ("add", "dx", "dy", "keep", "shape")

    def __init__(self, mask: NDArray[np.float32], color: NDArray[np.float32]) -> None:
        self.shape: tuple[int, int] = (mask.shape[0], mask.shape[1])
        rows = np.flatnonzero(mask.any(axis=1))
        cols = np.flatnonzero(mask.any(axis=0))
        if rows.size:
            self.dy, self.dx = int(rows[0]), int(cols[0])
            mask = mask[rows[0] : rows[-1] + 1, cols[0] : cols[-1] + 1]
        else:
            self.dy, self.dx = 0, 0
            mask = mask[:0, :0]
        m = np.repeat(mask[..., None], 3, axis=2).astype(np.float32)
        self.keep = 1.0 - m
        self.add = m * color
        self.keep.setflags(write=False)
        self.add.setflags(write=False)

    def apply(self, buf: NDArray[np.float32], x: int, y: int, width: int | None = None) -> None:
        """Blend the stamp with the top-left of its nominal shape at ``(x, y)`` of ``buf``,
        only its first ``width`` nominal columns (all by default), clipped to ``buf``."""
        h, w = self.keep.shape[0], self.keep.shape[1]
        x += self.dx
        y += self.dy
        if width is not None:
            w = min(w, width - self.dx)
        y0, x0 = max(y, 0), max(x, 0)
        y1, x1 = min(y + h, buf.shape[0]), min(x + w, buf.shape[1])
        if y1 <= y0 or x1 <= x0:
            return
        dst = buf[y0:y1, x0:x1]
        src = (slice(y0 - y, y1 - y), slice(x0 - x, x1 - x))
        # ufuncs with out=: measurably faster than the augmented operators on these views.
        np.multiply(dst, self.keep[src], out=dst)
        np.add(dst, self.add[src], out=dst)


@dataclass(frozen=True, eq=False)
class _Compiled:
    """Everything precomputed for one frame size and goal set (local = panel coordinates)."""

    layout: HudLayout
    local: HudLayout
    metrics: _Metrics
    keep: NDArray[np.float32]  # (h, w, 3): 1 - alpha of the static layer
    add: NDArray[np.float32]  # (h, w, 3): premultiplied static colour + 0.5 (rounding)
    bar_mask: NDArray[np.float32]  # (bar_h, bar_w) coverage of a full bar, opacity included
    bar_stamps: dict[str, _Stamp]  # full bar per colour name, filled lazily


# --------------------------------------------------------------------------------- overlay


class BeliefOverlay:
    """Draws the belief HUD on frames.

    Args:
        style: the look; ``None`` for the defaults.
        **overrides: fields of :class:`OverlayStyle` replacing those of ``style``, e.g.
            ``BeliefOverlay(corner="top-right", confident_threshold=0.7)``.

    Raises:
        UnknownName: on an override that is not a field of :class:`OverlayStyle`.
        InvalidConfig: on a style value out of range or a font that cannot be loaded.

    One instance keeps caches (the static layer of the last 8 frame sizes and goal sets,
    24 bytes per panel pixel: about 1 MB at 256x256, 8 MB at 1024x1024; text stamps up to
    64 MB); reuse it across frames. It is not thread-safe.
    """

    def __init__(self, style: OverlayStyle | None = None, **overrides: Any) -> None:
        style = style if style is not None else OverlayStyle()
        if overrides:
            fields = [f.name for f in dataclasses.fields(OverlayStyle)]
            for key in overrides:
                if key not in fields:
                    raise unknown_name("overlay style option", key, fields)
            style = dataclasses.replace(style, **overrides)
        self._style = style
        regular, bold = (
            default_font_paths()
            if style.font_path is None
            else (style.font_path, style.bold_font_path or style.font_path)
        )
        if style.font_path is None and style.bold_font_path is not None:
            bold = style.bold_font_path
        self._glyphs = GlyphCache(regular, bold)
        self._glyphs.font(style.min_text_px)  # fail now, not at the first frame, on a bad font
        self._compiled: OrderedDict[tuple[int, int, tuple[str, ...], int], _Compiled] = (
            OrderedDict()
        )

        # +0.5: the final float -> uint8 cast truncates, so this rounds.
        self._colors: dict[str, NDArray[np.float32]] = {
            name: np.asarray(getattr(style, f"{name}_color"), np.float32) + np.float32(0.5)
            for name in ("text", "muted", "bar", "leading", "confident", "alpha", "intended")
        }
        self._stamps: dict[tuple[str, int, bool, str], _Stamp] = {}
        self._stamp_bytes = 0

    @property
    def style(self) -> OverlayStyle:
        """The style this overlay draws with."""
        return self._style

    # ------------------------------------------------------------------------- public API

    def draw(self, frame: NDArray[np.uint8], hud: HudState) -> NDArray[np.uint8]:
        """A copy of ``frame`` with the HUD; an unchanged copy in modes without interface.

        Args:
            frame: upright RGB ``(H, W, 3)`` uint8 image; not modified.
            hud: what to show.

        Raises:
            InvalidInput: if ``frame`` is not an ``(H, W, 3)`` uint8 array.
        """
        check_frame(frame)
        return self.draw_into(np.array(frame, copy=True), hud)

    def draw_into(self, frame: NDArray[np.uint8], hud: HudState) -> NDArray[np.uint8]:
        """Draw the HUD onto ``frame`` in place and return ``frame``.

        Nothing is drawn in ``teleop`` and ``learning`` (see :func:`shows_interface`).
        Only pixels inside ``layout(frame.shape, hud).panel`` can change.

        Raises:
            InvalidInput: if ``frame`` is not a writeable ``(H, W, 3)`` uint8 array, or
                ``hud`` is not a :class:`HudState`.
        """
        check_frame(frame, writeable=True)
        if not isinstance(hud, HudState):
            raise InvalidInput(f"`hud` must be a HudState, got {type(hud).__name__}")
        if not shows_interface(hud.mode):
            return frame
        comp = self._compile(frame.shape[0], frame.shape[1], hud)
        self._compose(frame, comp, hud)
        return frame

    def layout(self, frame_shape: Sequence[int], hud: HudState) -> HudLayout:
        """Where the HUD is drawn on a frame of ``frame_shape`` (``(H, W)`` or ``(H, W, 3)``).

        Depends on the frame size and ``hud.goal_names`` only (not on the mode: it is the
        geometry the HUD has when it is shown).

        The text size is ``t = max(min_text_px, round(text_height * min(H, W)))``, reduced
        one pixel at a time (down to ``min_text_px``) until the panel and a margin of
        ``0.55 t`` fit the frame; see ``_metrics`` for the lengths as multiples of ``t``.
        """
        if len(frame_shape) < 2 or int(frame_shape[0]) < 1 or int(frame_shape[1]) < 1:
            raise InvalidInput(f"`frame_shape` must start with (H, W) >= 1, got {frame_shape}")
        return self._compile(int(frame_shape[0]), int(frame_shape[1]), hud).layout

    def warm_up(self, frame_shape: Sequence[int], hud: HudState) -> None:
        """Render in advance every percentage and alpha value for this frame size and goals.

        Optional: without it the first frame showing a new value pays about 0.1 ms per new
        string. Useful before a real-time loop. Costs about 400 cached strings (roughly 2 MB
        at 256x256, 30 MB at 1024x1024).
        """
        t = self.layout(frame_shape, hud).text_px
        for p in range(101):
            self._text(f"{p}%", t, "text")
            self._text(f"{p}%", t, "leading", bold=True)
            self._text(f"{p}%", t, "confident", bold=True)
            self._text(f"{p / 100:.2f}", t, "text")

    # ---------------------------------------------------------------------------- layout

    def _header_lines(self, hud: HudState) -> int:
        """The stacked layout puts the phase on its own line (the panel is too narrow for
        both); the rows layout puts it right of the mode."""
        return 2 if hud.phase and self._style.layout == "stacked" else 1

    def _compile(self, height: int, width: int, hud: HudState) -> _Compiled:
        key = (height, width, hud.goal_names, self._header_lines(hud))
        comp = self._compiled.get(key)
        if comp is not None:
            self._compiled.move_to_end(key)
            return comp
        comp = self._build(height, width, hud.goal_names, key[3])
        self._compiled[key] = comp
        if len(self._compiled) > _LAYOUT_CACHE_SIZE:
            self._compiled.popitem(last=False)
        return comp

    def _choose_metrics(
        self, height: int, width: int, n_rows: int, header_lines: int
    ) -> tuple[_Metrics, bool]:
        style = self._style
        t = max(style.min_text_px, round(style.text_height * min(height, width)))
        while True:
            m = _metrics(t, self._glyphs, stacked=style.layout == "stacked")
            ph = m.panel_h(n_rows, header_lines)
            if m.panel_w + 2 * m.pad <= width and ph + 2 * m.pad <= height:
                return m, True
            if t <= style.min_text_px:
                logger.debug(
                    "HUD for %d rows does not fit a %dx%d frame; clipping it", n_rows, width, height
                )
                return m, False
            t -= 1

    def _build(
        self, height: int, width: int, names: tuple[str, ...], header_lines: int
    ) -> _Compiled:
        style, glyphs = self._style, self._glyphs
        n_rows = max(len(names), 1)  # an empty goal set shows one "no goals" row
        m, fits = self._choose_metrics(height, width, n_rows, header_lines)
        pw, ph = m.panel_w, m.panel_h(n_rows, header_lines)
        header = Rect(m.pad, m.pad, m.inner_w, header_lines * m.line_h)
        rule1 = Rect(m.pad, header.bottom + m.sep, m.inner_w, m.rule)
        goals_y = rule1.bottom + m.sep
        rows = []
        for i, name in enumerate(names):
            row, name_box, bar, percent = m.row(goals_y + i * m.row_h)
            rows.append(
                GoalRowLayout(
                    name=name,
                    label=glyphs.fit(name, m.t, m.name_w),
                    row=row,
                    name_box=name_box,
                    bar=bar,
                    percent=percent,
                )
            )
        rule2 = Rect(m.pad, goals_y + n_rows * m.row_h + m.sep, m.inner_w, m.rule)
        _, alpha_label, alpha_bar, alpha_value = m.row(rule2.bottom + m.sep)
        local = HudLayout(
            frame_shape=(height, width),
            text_px=m.t,
            panel=Rect(0, 0, pw, ph),
            header=header,
            goals=tuple(rows),
            alpha_bar=alpha_bar,
            alpha_value=alpha_value,
            fits=fits,
        )

        # Static layer: panel, rules, bar tracks, fixed labels.
        layer = _Layer(ph, pw)
        layer.over(
            local.panel,
            _rounded_rect_mask(ph, pw, m.radius),
            style.panel_color,
            style.panel_opacity * style.opacity,
        )
        for rule in (rule1, rule2):
            layer.over(
                rule,
                np.ones((rule.height, rule.width), np.float32),
                style.muted_color,
                _RULE_OPACITY * style.opacity,
            )
        bar_mask = _rounded_rect_mask(alpha_bar.height, alpha_bar.width, alpha_bar.height / 2.0)
        for bar in [r.bar for r in rows] + [local.alpha_bar]:
            layer.over(bar, bar_mask, style.track_color, _TRACK_OPACITY * style.opacity)
        labels = [(ALPHA_LABEL, alpha_label)]
        if not names:
            labels.append((NO_GOALS_LABEL, Rect(m.pad, goals_y, m.inner_w, m.line_h)))
        for text, box in labels:
            mask = glyphs.mask(glyphs.fit(text, m.t, box.width), m.t)
            dy = (box.height - mask.shape[0]) // 2
            w = min(mask.shape[1], box.width)
            layer.over(
                Rect(box.x, box.y + dy, w, mask.shape[0]), mask, style.muted_color, style.opacity
            )

        if style.opacity != 1.0:  # the foreground inherits the HUD's opacity
            bar_mask = bar_mask * np.float32(style.opacity)

        x0 = m.pad if style.corner.endswith("left") else width - m.pad - pw
        y0 = m.pad if style.corner.startswith("top") else height - m.pad - ph
        if not fits:  # keep the top-left of the panel (the mode and first goals) visible
            x0, y0 = max(x0, 0), max(y0, 0)
        public = HudLayout(
            frame_shape=(height, width),
            text_px=m.t,
            panel=local.panel.shifted(x0, y0),
            header=header.shifted(x0, y0),
            goals=tuple(
                dataclasses.replace(
                    r,
                    row=r.row.shifted(x0, y0),
                    name_box=r.name_box.shifted(x0, y0),
                    bar=r.bar.shifted(x0, y0),
                    percent=r.percent.shifted(x0, y0),
                )
                for r in rows
            ),
            alpha_bar=local.alpha_bar.shifted(x0, y0),
            alpha_value=local.alpha_value.shifted(x0, y0),
            fits=fits,
        )
        keep = np.repeat((1.0 - layer.alpha)[..., None], 3, axis=2)
        add = layer.color + np.float32(0.5)
        keep.setflags(write=False)
        add.setflags(write=False)
        return _Compiled(
            layout=public,
            local=local,
            metrics=m,
            keep=keep,
            add=add,
            bar_mask=bar_mask,
            bar_stamps={},
        )

    # --------------------------------------------------------------------------- drawing

    def _text(self, text: str, t: int, color: str, bold: bool = False) -> _Stamp:
        """The stamp of ``text`` at size ``t`` in the style colour called ``color``."""
        key = (text, t, bold, color)
        stamp = self._stamps.get(key)
        if stamp is None:
            mask = self._glyphs.mask(text, t, bold)
            if self._style.opacity != 1.0:
                mask = mask * np.float32(self._style.opacity)
            stamp = _Stamp(mask, self._colors[color])
            if self._stamp_bytes > _MAX_STAMP_BYTES:
                logger.debug("text stamp cache over %d bytes; clearing it", _MAX_STAMP_BYTES)
                self._stamps.clear()
                self._stamp_bytes = 0
            self._stamps[key] = stamp
            self._stamp_bytes += stamp.keep.nbytes + stamp.add.nbytes
        return stamp

    def _compose(self, frame: NDArray[np.uint8], comp: _Compiled, hud: HudState) -> None:
        """Blend the static layer over the panel region, then draw the changing parts.

        Per pixel ``out = frame * (1 - A) + C + 1/2`` with the static layer's coverage ``A``
        and premultiplied colour ``C``; each changing element then blends
        ``out <- out * (1 - m) + m * (colour + 1/2)`` with its coverage ``m``; the final cast
        truncates, so the ``+1/2`` rounds to the nearest integer and pixels with zero coverage
        keep their exact value.
        """
        panel = comp.layout.panel
        height, width = frame.shape[:2]
        if comp.layout.fits:
            region = frame[panel.slices]
            buf = region.astype(np.float32)
            inside: tuple[slice, slice] = (slice(None), slice(None))
        else:
            rows, cols = panel.slices
            rows = slice(rows.start, min(rows.stop, height))
            cols = slice(cols.start, min(cols.stop, width))
            region = frame[rows, cols]
            inside = (slice(0, rows.stop - rows.start), slice(0, cols.stop - cols.start))
            buf = np.zeros((panel.height, panel.width, 3), dtype=np.float32)
            buf[inside] = region
        np.multiply(buf, comp.keep, out=buf)
        np.add(buf, comp.add, out=buf)
        self._draw_dynamic(buf, comp, hud)
        np.copyto(region, buf[inside], casting="unsafe")

    def _draw_dynamic(self, buf: NDArray[np.float32], comp: _Compiled, hud: HudState) -> None:
        local, m = comp.local, comp.metrics
        t = m.t
        belief = np.clip(hud.belief, 0.0, 1.0)
        lead = hud.most_likely
        highlight = "leading"
        if lead is not None and belief[lead] >= self._style.confident_threshold:
            highlight = "confident"

        for i, row in enumerate(local.goals):
            is_lead = i == lead
            color = highlight if is_lead else "bar"
            self._fill_bar(buf, comp, row.bar, float(belief[i]), color)
            if is_lead:
                label = self._glyphs.fit(row.name, t, row.name_box.width, bold=True)
                name = self._text(label, t, highlight, bold=True)
            else:
                name = self._text(row.label, t, "text")
            box = row.name_box
            name.apply(buf, box.x, box.y + (box.height - name.shape[0]) // 2)
            pct = self._text(
                f"{int(belief[i] * 100.0 + 0.5)}%", t, highlight if is_lead else "text", is_lead
            )
            box = row.percent
            pct.apply(buf, box.right - pct.shape[1] + 1, box.y + (box.height - pct.shape[0]) // 2)

        if self._style.show_intended_goal and hud.intended_goal is not None:
            row = local.goals[hud.goal_names.index(hud.intended_goal)].row
            w = max(2, round(0.3 * m.pad))
            mark = np.full((row.height - 2 * m.rule, w), self._style.opacity, np.float32)
            _Stamp(mark, self._colors["intended"]).apply(
                buf, max(0, (m.pad - w) // 2), row.y + m.rule
            )

        self._fill_bar(buf, comp, local.alpha_bar, hud.alpha, "alpha")
        value = self._text(f"{hud.alpha:.2f}", t, "text")
        box = local.alpha_value
        value.apply(buf, box.right - value.shape[1] + 1, box.y + (box.height - value.shape[0]) // 2)

        header = local.header
        mode = self._text(self._glyphs.fit(hud.mode, t, header.width, bold=True), t, "text", True)
        mode.apply(buf, header.x, header.y + (m.line_h - mode.shape[0]) // 2)
        if hud.phase:
            if header.height > m.line_h:  # a line of its own, left-aligned
                room, y = header.width, header.y + m.line_h
            else:  # right of the mode, right-aligned
                room, y = header.width - mode.shape[1] - m.gap, header.y
            phase = self._text(self._glyphs.fit(hud.phase, t, room), t, "muted")
            x = header.x if header.height > m.line_h else header.right - phase.shape[1] + 1
            phase.apply(buf, x, y + (m.line_h - phase.shape[0]) // 2)

    def _fill_bar(
        self, buf: NDArray[np.float32], comp: _Compiled, bar: Rect, fraction: float, color: str
    ) -> None:
        """Fill ``round(fraction * bar.width)`` columns of ``bar``.

        The fill is the bar's own rounded mask cut at the fill's end, so its left end is
        round like the track and a full bar covers the track exactly. Whole columns only: a
        column is at most 1/46 of the bar at 256x256, finer than the percentage printed.
        """
        stamp = comp.bar_stamps.get(color)
        if stamp is None:
            stamp = comp.bar_stamps[color] = _Stamp(comp.bar_mask, self._colors[color])
        columns = min(int(fraction * bar.width + 0.5), bar.width)
        if columns > 0:
            stamp.apply(buf, bar.x, bar.y, width=columns)
