"""The one pygame window of the interactive apps (teleop, collection): a frame, shown.

pygame is imported when a window opens, not with this module: importing the collection
package (or this module) must not load pygame in processes that never show a window.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = ["Window", "show_frame"]


def show_frame(surface: Any, frame: NDArray[np.uint8]) -> None:
    """Draw an upright ``(H, W, 3)`` frame on a pygame display ``surface`` and flip it."""
    import pygame

    pygame.surfarray.blit_array(surface, frame.swapaxes(0, 1))
    pygame.display.flip()


class Window:
    """A pygame window showing the camera frame with the HUD.

    Args:
        size: width and height in pixels.
        caption: the window's title.
    """

    def __init__(self, size: int, caption: str) -> None:
        import pygame

        self._pg = pygame
        pygame.display.init()
        self.surface = pygame.display.set_mode((size, size))
        pygame.display.set_caption(caption)

    def show(self, frame: NDArray[np.uint8]) -> None:
        """Show ``frame`` (``(size, size, 3)``, upright)."""
        show_frame(self.surface, frame)

    def close(self) -> None:
        """Close the window (pygame's display)."""
        self._pg.display.quit()
