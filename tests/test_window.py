"""The apps' one pygame window shows the frame it is given, upright (SDL's dummy driver)."""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np
import pygame
import pytest

from robosuite_sa.render.window import Window


@pytest.fixture(autouse=True)
def _quit_pygame() -> Iterator[None]:
    yield
    pygame.quit()


def test_the_window_shows_the_frame_pixel_for_pixel() -> None:
    rng = np.random.default_rng(0)
    frame = rng.integers(0, 256, size=(48, 48, 3), dtype=np.uint8)
    frame[:8] = (255, 0, 0)  # a red band at the top: the image must stay upright
    window = Window(48, "test")
    window.show(frame)
    shown = pygame.surfarray.array3d(window.surface).swapaxes(0, 1)  # (x, y) -> (row, col)
    np.testing.assert_array_equal(shown, frame)
    assert pygame.display.get_caption()[0] == "test"
    window.close()
    assert not pygame.display.get_init()
