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
from collections import OrderedDict
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from robosuite_sa.errors import InvalidInput, unknown_name
from robosuite_sa.render.drawing import Layer, Stamp, rounded_rect_mask
from robosuite_sa.render.frames import check_frame
from robosuite_sa.render.glyphs import GlyphCache, default_font_paths
from robosuite_sa.render.hud_state import HudState
from robosuite_sa.render.layout import HudLayout, HudPlan, Metrics, Rect, plan_hud
from robosuite_sa.render.modes import shows_interface
from robosuite_sa.render.style import OverlayStyle

__all__ = ["ALPHA_LABEL", "NO_GOALS_LABEL", "WAITING_LABEL", "BeliefOverlay"]

logger = logging.getLogger(__name__)

ALPHA_LABEL = "assist \u03b1"  # the alpha gauge's label (the robot's share of the blend)
NO_GOALS_LABEL = "no goals"  # shown in place of the goal rows when the phase has none
#: Shown in place of the alpha gauge's label while the robot waits for the operator's first
#: input of the phase (``HudState.waiting``): it will not move until they do.
WAITING_LABEL = "waiting"
_TRACK_OPACITY = 0.9
_RULE_OPACITY = 0.45
_LAYOUT_CACHE_SIZE = 8
_MAX_STAMP_BYTES = 64 * 2**20  # bounds memory when callers feed ever-new strings (phases)


@dataclass(frozen=True, eq=False)
class _Compiled:
    """Everything precomputed for one frame size and goal set (local = panel coordinates)."""

    layout: HudLayout
    local: HudLayout
    metrics: Metrics
    keep: NDArray[np.float32]  # (h, w, 3): 1 - alpha of the static layer
    add: NDArray[np.float32]  # (h, w, 3): premultiplied static colour + 0.5 (rounding)
    bar_mask: NDArray[np.float32]  # (bar_h, bar_w) coverage of a full bar, opacity included
    bar_stamps: dict[str, Stamp]  # full bar per colour name, filled lazily
    alpha_label: Rect  # where the alpha gauge's label goes (panel coordinates)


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
        self._stamps: dict[tuple[str, int, bool, str], Stamp] = {}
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
        ``0.55 t`` fit the frame; see :func:`~robosuite_sa.render.layout.metrics` for the
        lengths as multiples of ``t``.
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
        key = (height, width, hud.goal_names, self._header_lines(hud), hud.waiting)
        comp = self._compiled.get(key)
        if comp is not None:
            self._compiled.move_to_end(key)
            return comp
        comp = self._build(height, width, hud.goal_names, key[3], hud.waiting)
        self._compiled[key] = comp
        if len(self._compiled) > _LAYOUT_CACHE_SIZE:
            self._compiled.popitem(last=False)
        return comp

    def _build(
        self, height: int, width: int, names: tuple[str, ...], header_lines: int, waiting: bool
    ) -> _Compiled:
        style = self._style
        plan = plan_hud(style, self._glyphs, (height, width), names, header_lines)
        layer, bar_mask = self._static_layer(plan, waiting)
        if style.opacity != 1.0:  # the foreground inherits the HUD's opacity
            bar_mask = bar_mask * np.float32(style.opacity)
        keep = np.repeat((1.0 - layer.alpha)[..., None], 3, axis=2)
        add = layer.color + np.float32(0.5)
        keep.setflags(write=False)
        add.setflags(write=False)
        return _Compiled(
            layout=plan.layout,
            local=plan.local,
            metrics=plan.metrics,
            keep=keep,
            add=add,
            bar_mask=bar_mask,
            bar_stamps={},
            alpha_label=plan.alpha_label,
        )

    def _static_layer(self, plan: HudPlan, waiting: bool) -> tuple[Layer, NDArray[np.float32]]:
        """What does not change from frame to frame (panel, rules, bar tracks, fixed labels)
        in one layer, and the coverage mask of a full bar. While the robot waits, the alpha
        gauge's label is :data:`WAITING_LABEL`, drawn highlighted with the changing parts."""
        style, glyphs, local, m = self._style, self._glyphs, plan.local, plan.metrics
        panel = local.panel
        layer = Layer(panel.height, panel.width)
        layer.over(
            panel,
            rounded_rect_mask(panel.height, panel.width, m.radius),
            style.panel_color,
            style.panel_opacity * style.opacity,
        )
        for rule in plan.rules:
            layer.over(
                rule,
                np.ones((rule.height, rule.width), np.float32),
                style.muted_color,
                _RULE_OPACITY * style.opacity,
            )
        alpha_bar = local.alpha_bar
        bar_mask = rounded_rect_mask(alpha_bar.height, alpha_bar.width, alpha_bar.height / 2.0)
        for bar in [r.bar for r in local.goals] + [alpha_bar]:
            layer.over(bar, bar_mask, style.track_color, _TRACK_OPACITY * style.opacity)
        labels = [] if waiting else [(ALPHA_LABEL, plan.alpha_label)]
        if not local.goals:
            labels.append((NO_GOALS_LABEL, plan.no_goals))
        for text, box in labels:
            mask = glyphs.mask(glyphs.fit(text, m.t, box.width), m.t)
            dy = (box.height - mask.shape[0]) // 2
            w = min(mask.shape[1], box.width)
            layer.over(
                Rect(box.x, box.y + dy, w, mask.shape[0]), mask, style.muted_color, style.opacity
            )
        return layer, bar_mask

    # --------------------------------------------------------------------------- drawing

    def _text(self, text: str, t: int, color: str, bold: bool = False) -> Stamp:
        """The stamp of ``text`` at size ``t`` in the style colour called ``color``."""
        key = (text, t, bold, color)
        stamp = self._stamps.get(key)
        if stamp is None:
            mask = self._glyphs.mask(text, t, bold)
            if self._style.opacity != 1.0:
                mask = mask * np.float32(self._style.opacity)
            stamp = Stamp(mask, self._colors[color])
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
            Stamp(mark, self._colors["intended"]).apply(
                buf, max(0, (m.pad - w) // 2), row.y + m.rule
            )

        if hud.waiting:
            box = comp.alpha_label
            fitted = self._glyphs.fit(WAITING_LABEL, t, box.width, bold=True)
            label = self._text(fitted, t, "leading", bold=True)
            label.apply(buf, box.x, box.y + (box.height - label.shape[0]) // 2)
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
            stamp = comp.bar_stamps[color] = Stamp(comp.bar_mask, self._colors[color])
        columns = min(int(fraction * bar.width + 0.5), bar.width)
        if columns > 0:
            stamp.apply(buf, bar.x, bar.y, width=columns)
