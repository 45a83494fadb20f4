"""goals() is computed once per simulation instant, and never stale after a step or a reset."""

from __future__ import annotations

import numpy as np
import pytest

import robosuite_sa  # noqa: F401

from ._helpers import make_env

pytestmark = pytest.mark.sim


@pytest.fixture(scope="module")
def env():
    env = make_env("Seasoning", seed=3)
    env.reset()
    return env


def test_goals_are_shared_within_one_instant(env) -> None:
    assert env.goals() is env.goals()


def test_moving_an_item_by_hand_gives_fresh_goals(env) -> None:
    # The cache is keyed on qpos (which holds the task's state), so a restored or edited
    # state gives its own goals once forwarded; only fixtures moved in the model need
    # forget_goals.
    env.reset()
    before = env.goals().position("salt").copy()
    salt = env.items["salt"].obj
    qpos = env.sim.data.get_joint_qpos(salt.joints[0]).copy()
    qpos[:3] += np.array([0.0, 0.05, 0.0])
    env.sim.data.set_joint_qpos(salt.joints[0], qpos)
    env.sim.forward()
    assert env.goals().position("salt")[1] == pytest.approx(before[1] + 0.05, abs=1e-6)


def test_a_step_and_a_reset_give_fresh_goals(env) -> None:
    env.reset()
    first = env.goals()
    env.step(np.zeros(env.action_dim))
    assert env.goals() is not first
    placed = env.goals().positions.copy()
    env.reset()  # new placements at the same simulation time 0
    assert not np.array_equal(env.goals().positions, placed)


def test_markers_set_once_follow_a_moved_item_at_the_next_step(env) -> None:
    env.reset()
    env.set_goal_markers(np.full(len(env.goals()), 1.0 / len(env.goals())))
    salt = env.items["salt"].obj
    qpos = env.sim.data.get_joint_qpos(salt.joints[0]).copy()
    qpos[:3] += np.array([0.0, 0.05, 0.0])
    env.sim.data.set_joint_qpos(salt.joints[0], qpos)
    env.sim.forward()
    env.forget_goals()
    marker = env.goal_marker_mocap_ids[env.goals().index("salt")]
    before = env.sim.data.mocap_pos[marker].copy()
    env.step(np.zeros(env.action_dim))
    assert env.sim.data.mocap_pos[marker][1] - before[1] == pytest.approx(0.05, abs=2e-3)
