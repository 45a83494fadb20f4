"""The one frame format the render package works with: upright RGB, ``(H, W, 3)`` uint8."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from robosuite_sa.errors import InvalidInput

__all__ = ["check_frame"]


def check_frame(frame: object, *, writeable: bool = False) -> NDArray[np.uint8]:
    """Check that ``frame`` is an ``(H, W, 3)`` uint8 image and return it.

    Args:
        frame: the candidate image.
        writeable: also require that it can be drawn on in place.

    Raises:
        InvalidInput: saying what was given instead.
    """
    if not isinstance(frame, np.ndarray):
        raise InvalidInput(
            f"`frame` must be an (H, W, 3) uint8 numpy array, got {type(frame).__name__}"
        )
    if frame.ndim != 3 or frame.shape[2] != 3 or frame.dtype != np.uint8 or frame.size == 0:
        raise InvalidInput(
            "`frame` must be an (H, W, 3) uint8 RGB array with H, W >= 1, got "
            f"shape {frame.shape} and dtype {frame.dtype}"
        )
    if writeable and not frame.flags.writeable:
        raise InvalidInput("`frame` is read-only; use draw() to get a copy with the HUD")
    return frame
