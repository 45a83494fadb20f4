"""Fixtures for the gamepad tests: a shared Lift env and a clean SDL state per test."""

from __future__ import annotations

from collections.abc import Callable, Iterator
from typing import Any

import pytest
from helpers import make_env


@pytest.fixture(autouse=True)
def _quit_pygame(quit_pygame: None) -> None:
    """Shut SDL down after every test, so no virtual pad or event leaks into the next one."""


def _make_lift() -> Any:
    """A headless Lift/Panda env with robosuite's default (OSC_POSE) controller."""
    return make_env("Lift", ignore_done=True, control_freq=20)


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
