"""Fixtures for the gamepad tests: a shared Lift env and a clean SDL state per test."""

from __future__ import annotations

from collections.abc import Callable, Iterator
from typing import Any

import pygame
import pytest


@pytest.fixture(autouse=True)
def _quit_pygame() -> Iterator[None]:
    """Shut SDL down after every test, so no virtual pad or event leaks into the next one."""
    yield
    pygame.quit()


def _make_lift() -> Any:
    """A headless Lift/Panda env with robosuite's default (OSC_POSE) controller."""
    import robosuite as suite

    return suite.make(
        "Lift",
        robots="Panda",
        has_renderer=False,
        has_offscreen_renderer=False,
        use_camera_obs=False,
        ignore_done=True,
        control_freq=20,
    )


@pytest.fixture
def make_lift() -> Callable[[], Any]:
    """A factory of fresh Lift envs, for tests that close theirs."""
    return _make_lift


@pytest.fixture(scope="session")
def lift_env() -> Iterator[Any]:
    """One Lift env for every device test that only needs robots to map actions onto."""
    env = _make_lift()
    env.reset()
    yield env
    env.close()
