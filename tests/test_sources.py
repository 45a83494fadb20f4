"""The action sources: the pad's two mappings of Back, the keyboard's keys, sim and replay."""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import numpy as np
import pygame
import pytest

from robosuite_sa.devices import KeyboardInput
from robosuite_sa.errors import InvalidConfig, InvalidInput
from robosuite_sa.sources import (
    ActionSource,
    GamepadSource,
    ReplaySource,
    SimSource,
    keyboard_source,
)


class FakeRobot:
    arms = ("right",)

    def create_action_vector(self, action: dict[str, Any]) -> np.ndarray:
        return np.concatenate([action["right"], [action["right_gripper"]]])


class FakeEnv:
    robots = (FakeRobot(),)


class FakePad:
    """A Gamepad's contract: input2action gives dicts until Back or Start ends the episode."""

    def __init__(self, reads: int, back: bool) -> None:
        self.reads, self.back = reads, back
        self.episode_end_requested = False
        self.started = 0

    def start_control(self) -> None:
        self.started += 1
        self.episode_end_requested = False

    def input2action(self) -> dict[str, Any] | None:
        if self.reads == 0:
            self.episode_end_requested = self.back  # Back ends it; Start resets it
            return None
        self.reads -= 1
        return {"right_delta": np.full(6, 0.5), "right_gripper": -1.0}


@pytest.mark.parametrize(
    ("mapping", "back", "reason", "quits"),
    [
        ("save", True, "save", False),
        ("save", False, "discard", False),
        ("quit", True, "quit", True),
        ("quit", False, "discard", False),
    ],
    ids=["collect-back-saves", "collect-start-discards", "teleop-back-quits", "teleop-start"],
)
def test_the_pad_ends_an_episode_as_its_mapping_says(
    mapping: str, back: bool, reason: str, quits: bool
) -> None:
    pad = FakePad(reads=2, back=back)
    source = GamepadSource(FakeEnv(), pad, back=mapping)  # type: ignore[arg-type]
    assert isinstance(source, ActionSource) and source.operator == "gamepad"
    source.start()
    np.testing.assert_array_equal(source.action(None), [0.5] * 6 + [-1.0])
    source.action(None)
    assert source.action(None) is None
    assert source.end_reason() == reason and source.quit_requested == quits
    source.start()  # a new episode clears the end
    assert pad.started == 2 and not source.quit_requested


def test_the_pad_refuses_another_meaning_of_back() -> None:
    with pytest.raises(InvalidConfig, match="save or quit"):
        GamepadSource(FakeEnv(), FakePad(1, True), back="discard")  # type: ignore[arg-type]


@pytest.fixture
def display() -> Iterator[None]:
    pygame.display.init()  # SDL's dummy video driver (tests/conftest.py): no window
    yield
    pygame.quit()


@pytest.mark.usefixtures("display")
@pytest.mark.parametrize(
    ("key", "teleop", "collect"),
    [(pygame.K_RETURN, None, "save"), (pygame.K_r, "discard", "discard")],
    ids=["enter", "r"],
)
def test_enter_saves_only_for_collection(key: int, teleop: str | None, collect: str) -> None:
    for source, expected in ((KeyboardInput(7), teleop), (keyboard_source(7), collect)):
        assert isinstance(source, ActionSource)
        source.start()
        source.process_event(pygame.event.Event(pygame.KEYDOWN, key=key))
        action = source.action(None)
        if expected is None:
            assert action is not None  # teleop: Enter is no key of its
        else:
            assert action is None and source.end_reason() == expected


class Operator:
    def __init__(self) -> None:
        self.resets = 0
        self.huds: list[Any] = []

    def reset(self) -> None:
        self.resets += 1

    def act(self, hud: Any) -> list[float]:
        self.huds.append(hud)
        return [0.1] * 7


def test_a_sim_source_passes_the_hud_and_never_ends() -> None:
    operator = Operator()
    source = SimSource(operator)
    source.start()
    action = source.action("hud")
    assert action.dtype == np.float64 and action.shape == (7,)
    assert operator.resets == 1 and operator.huds == ["hud"] and source.end_reason() == "save"


@pytest.mark.parametrize(
    "actions",
    [np.zeros((0, 7)), np.zeros(7), [[0.0, np.nan]], [["a", "b"]]],
    ids=["empty", "1-d", "nan", "text"],
)
def test_a_replay_refuses_what_is_no_action_array(actions: Any) -> None:
    # A bad array is an input error, not a config error (errors.py).
    with pytest.raises(InvalidInput, match="actions"):
        ReplaySource(actions)
