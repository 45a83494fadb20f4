"""How the belief HUD looks and where it sits: :class:`OverlayStyle`, checked when made."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from robosuite_sa.checks import check_color, check_number
from robosuite_sa.errors import InvalidConfig, unknown_name

__all__ = ["CORNERS", "LAYOUTS", "Color", "OverlayStyle"]

Color = tuple[int, int, int]

CORNERS: tuple[str, ...] = ("top-left", "top-right", "bottom-left", "bottom-right")
"""Where the HUD panel can sit in the frame."""

LAYOUTS: tuple[str, ...] = ("stacked", "rows")
"""How a goal's name, bar and percentage are arranged (see ``OverlayStyle.layout``)."""


@dataclass(frozen=True, kw_only=True)
class OverlayStyle:
    """How the HUD looks and where it sits. Every field has a working default.

    Sizes scale with the frame: the text is ``text_height * min(H, W)`` pixels (never below
    ``min_text_px``) and every other length is a multiple of that text size ``t`` (see
    :meth:`~robosuite_sa.render.BeliefOverlay.layout`), so a 1024x1024 frame shows the same
    HUD as a 256x256 one, four times larger and rendered at that size.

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
        set_(
            self,
            "text_height",
            check_number("text_height", self.text_height, 0.0, 0.25, lo_open=True),
        )
        if isinstance(self.min_text_px, bool) or not isinstance(self.min_text_px, int):
            raise InvalidConfig(f"`min_text_px` must be an int, got {self.min_text_px!r}")
        if not 4 <= self.min_text_px <= 200:
            raise InvalidConfig(f"`min_text_px` must be in [4, 200], got {self.min_text_px}")
        for f in dataclasses.fields(self):
            if f.name.endswith("_color"):
                set_(self, f.name, check_color(f.name, getattr(self, f.name)))
