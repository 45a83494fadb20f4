"""Seeds fix placements and intent; deterministic resets redraw neither."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from ._helpers import make_env

pytestmark = pytest.mark.sim


def _object_pos(env: Any) -> np.ndarray:
    """World positions of every object of the scene (movable items and fixtures)."""
    objs = [i.obj for i in env.items.values()] if hasattr(env, "items") else env.cubes.values()
    return np.concatenate([env._body_pos(o) for o in objs])


@pytest.fixture(scope="module")
def seasoning_envs() -> dict[str, Any]:
    """Three Seasoning envs with a drawn target: seed 3 twice, seed 4 once."""
    envs = {
        "a": make_env("Seasoning", seed=3),
        "b": make_env("Seasoning", seed=3),
        "c": make_env("Seasoning", seed=4),
    }
    yield envs
    for e in envs.values():
        e.close()


def test_same_seed_same_xml_and_initial_state(seasoning_envs: dict[str, Any]) -> None:
    a, b = seasoning_envs["a"], seasoning_envs["b"]
    assert a.sim.model.get_xml() == b.sim.model.get_xml()
    np.testing.assert_array_equal(a.sim.get_state().flatten(), b.sim.get_state().flatten())
    assert a.target == b.target
    assert a.goals() == b.goals()


def test_different_seeds_differ_in_placement(seasoning_envs: dict[str, Any]) -> None:
    a, c = seasoning_envs["a"], seasoning_envs["c"]
    assert np.abs(_object_pos(a) - _object_pos(c)).max() > 1e-3


def test_same_seed_same_episodes_after_resets(seasoning_envs: dict[str, Any]) -> None:
    a, b = seasoning_envs["a"], seasoning_envs["b"]
    targets = []
    for _ in range(4):
        a.reset()
        b.reset()
        np.testing.assert_array_equal(_object_pos(a), _object_pos(b))
        assert a.target == b.target
        targets.append(a.target)
    assert set(targets) <= {"salt", "pepper"}


@pytest.mark.parametrize("with_meta", [True, False], ids=["with-ep-meta", "without-ep-meta"])
def test_deterministic_reset_redraws_nothing(with_meta: bool) -> None:
    env = make_env("Utensil", seed=21)
    env.reset()
    target, base = env.target, {k: v.copy() for k, v in env.base_pos.items()}
    xml, state = env.sim.model.get_xml(), env.sim.get_state().flatten()
    rng_state = env.rng.bit_generator.state
    if with_meta:
        env.set_ep_meta(env.get_ep_meta())
    env.reset_from_xml_string(xml)
    env.sim.set_state_from_flattened(state)
    env.sim.forward()
    assert env.rng.bit_generator.state == rng_state  # nothing was drawn
    assert env.target == target
    for k, v in base.items():
        np.testing.assert_array_equal(env.base_pos[k], v)
    assert env.task_phase == "reach_item" and env.intended_goal == target
    env.close()


def test_data_collection_wrapper_keeps_intent_and_base(tmp_path: Any) -> None:
    from robosuite.wrappers import DataCollectionWrapper

    env = DataCollectionWrapper(make_env("Seasoning", seed=8), str(tmp_path))
    for _ in range(2):
        env.reset()
        inner = env.env
        pos = inner._body_pos(inner.items[inner.target].obj)
        # The base position is where the wanted shaker really stands after the reload.
        np.testing.assert_allclose(inner.base_pos[inner.target], pos, atol=2e-3)
        assert inner.get_ep_meta()["robosuite_sa"]["target"] == inner.target
        env.step(np.zeros(7))
    env.close()


@pytest.mark.parametrize("hard_reset", [True, False], ids=["hard-reset", "soft-reset"])
@pytest.mark.parametrize("task", ["Seasoning", "ReachCube"])
def test_reseed_makes_the_next_episode_depend_on_the_seed_alone(
    task: str, hard_reset: bool
) -> None:
    """``reseed(s)`` then ``reset()`` gives the same episode whatever the env ran before, with
    or without a hard reset (without one robosuite keeps its samplers, which must follow)."""
    env = make_env(task, seed=0, hard_reset=hard_reset)
    try:
        episodes = []
        for warmup in (0, 3):  # a different history before each reseed
            for _ in range(warmup):
                env.reset()
            env.reseed(11)
            env.reset()
            episodes.append((_object_pos(env).copy(), env.intended_goal))
        np.testing.assert_array_equal(episodes[0][0], episodes[1][0])
        assert episodes[0][1] == episodes[1][1]
        env.reseed(12)
        env.reset()
        assert np.abs(_object_pos(env) - episodes[0][0]).max() > 1e-4
    finally:
        env.close()


@pytest.mark.parametrize("seed", [-1, 1.5, "3", None, True])
def test_reseed_refuses_what_is_no_seed(seed: object) -> None:
    from robosuite_sa.envs import ReachCube
    from robosuite_sa.envs.base import SharedAutonomyEnv
    from robosuite_sa.errors import InvalidInput

    # An unbuilt instance of a concrete task (the abstract base cannot be instantiated).
    with pytest.raises(InvalidInput, match="`seed` must be an int >= 0"):
        SharedAutonomyEnv.reseed(object.__new__(ReachCube), seed)  # type: ignore[arg-type]
