"""The keyboard source's collection keys, through constructed pygame events."""

from __future__ import annotations

import numpy as np
import pygame
import pytest

from robosuite_sa.collection import keyboard_source


@pytest.fixture(autouse=True)
def _display(quit_pygame: None) -> None:
    pygame.display.init()  # SDL's dummy video driver (tests/conftest.py): no window


@pytest.mark.parametrize(
    ("key", "reason"),
    [(pygame.K_RETURN, "save"), (pygame.K_r, "discard"), (pygame.K_ESCAPE, "quit")],
    ids=["enter-saves", "r-discards", "esc-quits"],
)
def test_keys_end_the_episode_as_documented(key: int, reason: str) -> None:
    source = keyboard_source(7)
    source.start()
    source.process_event(pygame.event.Event(pygame.KEYDOWN, key=pygame.K_UP))
    action = source.action(None)
    assert action is not None and action[0] > 0 and action[6] == -1.0
    source.process_event(pygame.event.Event(pygame.KEYDOWN, key=key))
    assert source.action(None) is None
    assert source.end_reason() == reason
    assert source.operator == "keyboard"


def test_start_clears_a_save_request() -> None:
    source = keyboard_source(7)
    source.process_event(pygame.event.Event(pygame.KEYDOWN, key=pygame.K_RETURN))
    source.start()
    np.testing.assert_array_equal(source.action(None), [0, 0, 0, 0, 0, 0, -1])
