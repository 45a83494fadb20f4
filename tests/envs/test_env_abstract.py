"""The tasks' base declares its hooks abstract: an incomplete task fails at once, by name."""

from __future__ import annotations

import inspect

import pytest

from robosuite_sa.envs import Drink, KitchenEnv, ReachCube, Seasoning, SharedAutonomyEnv, Utensil

HOOKS = {
    "_check_success",
    "_current_goals",
    "_draw_intent",
    "_phase_from_state",
    "_sample_placements",
    "_scene_objects",
    "intended_goal",
}


def test_the_base_declares_every_hook_abstract() -> None:
    assert SharedAutonomyEnv.__abstractmethods__ == HOOKS
    assert inspect.isabstract(KitchenEnv) is False  # the kitchen implements them all


@pytest.mark.parametrize("task", [Seasoning, Drink, Utensil, ReachCube], ids=lambda t: t.__name__)
def test_every_task_is_concrete(task: type) -> None:
    assert not inspect.isabstract(task)


def test_an_incomplete_task_cannot_be_made_and_says_what_it_lacks() -> None:
    class HalfTask(SharedAutonomyEnv):
        _abstract = True  # not registered with robosuite: this test leaves no trace there
        PHASES = ("reach",)

        def _scene_objects(self) -> list:
            return []

        def _draw_intent(self) -> None:
            pass

    # Refused before robosuite's __init__ runs: no MuJoCo model is built.
    with pytest.raises(TypeError, match="abstract") as err:
        HalfTask(robots="Panda")
    message = str(err.value)
    for missing in HOOKS - {"_scene_objects", "_draw_intent"}:
        assert missing in message
    assert "_scene_objects" not in message
