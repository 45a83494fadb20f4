"""The drawing primitives of the belief HUD: antialiased masks, layers and stamps.

Colours are blended in float32 with premultiplied alpha; the final cast to uint8 truncates, so
every colour carries ``+1/2`` and rounds.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from robosuite_sa.render.layout import Rect
from robosuite_sa.render.style import Color

__all__ = ["Layer", "Stamp", "rounded_rect_mask"]


def rounded_rect_mask(height: int, width: int, radius: float) -> NDArray[np.float32]:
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


class Layer:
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


class Stamp:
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
