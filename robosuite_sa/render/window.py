"""The one pygame window of the interactive apps (teleop, collection, human sessions).

pygame is imported when a window opens, not with this module: importing the collection
package (or this module) must not load pygame in processes that never show a window.

The window is a plain software surface (SDL's framebuffer without OpenGL): MuJoCo renders
offscreen in a GL context of its own, and the window only shows the finished frames.
"""

from __future__ import annotations

import os

import numpy as np
from numpy.typing import NDArray

from robosuite_sa.errors import InvalidInput
from robosuite_sa.render.frames import check_frame

__all__ = ["FRAMEBUFFER_HINT", "Window"]

FRAMEBUFFER_HINT = "SDL_FRAMEBUFFER_ACCELERATION"
"""SDL's hint (read from the environment when the window's surface is made) that decides
whether the window's framebuffer is drawn through a GL context of SDL's own."""


class Window:
    """A pygame window showing the camera frame with the HUD.

    Args:
        size: width and height in pixels.
        caption: the window's title.

    Attributes:
        size: the window's width and height in pixels.
        surface: pygame's display surface.
    """

    def __init__(self, size: int, caption: str) -> None:
        # With framebuffer acceleration (SDL's default on X11) SDL gives the window's surface
        # a GL context of its own, beside MuJoCo's offscreen one in the same process; on an X
        # display with Mesa the two then fail in either order (GLX BadAccess in
        # X_GLXMakeCurrent when the env came first, EGL_BAD_ACCESS in eglMakeCurrent when the
        # window did). The window only shows finished frames: a software surface is enough.
        os.environ[FRAMEBUFFER_HINT] = "0"
        import pygame

        self._pg = pygame
        self.size = int(size)
        pygame.display.init()
        self.surface = pygame.display.set_mode((self.size, self.size))
        pygame.display.set_caption(caption)

    def show(self, frame: NDArray[np.uint8]) -> None:
        """Show ``frame`` (``(size, size, 3)`` uint8, upright).

        Raises:
            InvalidInput: for anything but an ``(H, W, 3)`` uint8 frame of the window's size.
        """
        check_frame(frame)
        if frame.shape[:2] != (self.size, self.size):
            raise InvalidInput(
                f"the window is {self.size}x{self.size}; got a frame of shape {frame.shape}"
            )
        self._pg.surfarray.blit_array(self.surface, frame.swapaxes(0, 1))
        self._pg.display.flip()

    def close(self) -> None:
        """Close the window (pygame's display)."""
        self._pg.display.quit()
