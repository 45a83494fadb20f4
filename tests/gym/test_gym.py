"""Gymnasium registration: the ids, the kwargs, reproducible resets and Gymnasium's checker."""

from __future__ import annotations

import warnings

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from robosuite.wrappers import GymWrapper

import robosuite_sa.gym as sa_gym
from robosuite_sa import AssistConfig, SharedAutonomyWrapper
from robosuite_sa.errors import InvalidConfig, UnknownName

pytestmark = pytest.mark.sim


def test_every_task_is_registered() -> None:
    # The ids the README documents resolve, through Gymnasium's registry, to the task named.
    for task in ("Seasoning", "Drink", "Utensil", "ReachCube"):
        spec = gymnasium.spec(f"robosuite_sa/{task}-v0")
        assert spec.entry_point == "robosuite_sa.gym:make_env" and spec.kwargs == {"task": task}


@pytest.mark.render  # the checker renders in every declared render mode
def test_gymnasiums_checker_passes_on_the_registration() -> None:
    env = gymnasium.make("robosuite_sa/ReachCube-v0", mode="communication", preset="reference")
    inner = env.unwrapped
    assert isinstance(inner, sa_gym.SharedAutonomyGymEnv)
    assert inner.env.config == AssistConfig.reference("communication")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(inner)  # also makes the env with render_mode="rgb_array" and renders
    # The only remarks: the observations are unbounded (as in Gymnasium's own MuJoCo envs).
    remarks = {str(w.message) for w in caught}
    assert all("observation space m" in r and "infinity" in r for r in remarks), remarks
    env.close()


@pytest.mark.parametrize("env_id", ["robosuite_sa/Seasoning-v0", "robosuite_sa/Utensil-v0"])
def test_reset_with_a_seed_is_reproducible(env_id: str) -> None:
    env = gymnasium.make(env_id, mode="aligned")
    first, info = env.reset(seed=5)
    assert first.dtype == np.float32 and env.observation_space.contains(first)
    target = env.unwrapped.robosuite_env.target
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
    assert env.observation_space.contains(obs) and isinstance(reward, float)
    assert not terminated and not truncated and "assist" in info
    other, _ = env.reset(seed=6)
    again, _ = env.reset(seed=5)
    np.testing.assert_array_equal(again, first)  # same placements from the same seed
    assert env.unwrapped.robosuite_env.target == target
    assert not np.array_equal(other, first)  # another seed places the items elsewhere
    env.close()


def test_the_wrapper_says_which_order_to_use_around_gymnasium() -> None:
    from helpers import make_env

    env = make_env("ReachCube")
    with pytest.raises(InvalidConfig, match=r"GymWrapper\(SharedAutonomyWrapper\(env\)\)"):
        SharedAutonomyWrapper(GymWrapper(env))
    with pytest.raises(UnknownName, match="aligned"):
        sa_gym.make_env("ReachCube", mode="nonsense")
    env.close()


def test_a_bad_horizon_or_seed_is_named() -> None:
    # Issue 35: horizon 0 or -1 was accepted (every episode over at once) and seed=-3 gave
    # numpy's message, which names no seed.
    for kwargs, words in [
        ({"horizon": 0}, "`horizon` must be an integer in [1, 10000000]"),
        ({"horizon": -1}, "`horizon` must be an integer in [1, 10000000]"),
        ({"seed": -3}, "`seed` must be in the range [0, 2**63), got -3"),
    ]:
        with pytest.raises(InvalidConfig) as err:
            gymnasium.make("robosuite_sa/ReachCube-v0", **kwargs)
        assert words in str(err.value)
    env = gymnasium.make("robosuite_sa/ReachCube-v0")
    with pytest.raises(InvalidConfig, match=r"`seed` of reset\(\) must be in the range"):
        env.reset(seed=-3)
    env.close()
