"""Synthetic frames and HUD states for the render tests (no simulator needed)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pytest

from robosuite_sa.render import BeliefOverlay, HudState

FIVE_GOALS = ("salt", "pepper", "plate", "mug", "soda can")


def gradient_frame(height: int, width: int | None = None) -> np.ndarray:
    """A smooth colour gradient: every pixel differs from its neighbours somewhere, so a
    change anywhere is visible, and nothing in it looks like the HUD's text colour."""
    width = height if width is None else width
    y, x = np.mgrid[0:height, 0:width]
    y = y / max(height - 1, 1)
    x = x / max(width - 1, 1)
    rgb = np.stack([40 + 150 * x, 60 + 130 * y, 190 - 100 * x * y], axis=-1)
    return rgb.astype(np.uint8)


def make_hud(
    belief: Sequence[float] = (0.5, 0.2, 0.1, 0.1, 0.1),
    names: Sequence[str] = FIVE_GOALS,
    *,
    alpha: float = 0.4,
    mode: str = "aligned",
    phase: str = "grasp",
    intended_goal: str | None = None,
) -> HudState:
    return HudState(
        goal_names=names,
        belief=belief,
        alpha=alpha,
        mode=mode,
        phase=phase,
        intended_goal=intended_goal,
    )


def changed(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``(H, W)`` mask of pixels that differ in any channel."""
    return np.any(a != b, axis=-1)


def rect_mask(shape: tuple[int, ...], *rects, grow: int = 0) -> np.ndarray:
    """``(H, W)`` mask of the union of ``rects``, each grown by ``grow`` pixels."""
    m = np.zeros(shape[:2], dtype=bool)
    for r in rects:
        m[max(r.y - grow, 0) : r.bottom + grow, max(r.x - grow, 0) : r.right + grow] = True
    return m


@pytest.fixture(scope="module")
def overlay() -> BeliefOverlay:
    return BeliefOverlay()
