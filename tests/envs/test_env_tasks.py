"""Each task makes, resets and steps; observables, rewards, phases and markers behave."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from robosuite_sa.assist.goals import GoalSet
from robosuite_sa.envs import KitchenEnv
from robosuite_sa.envs.markers import MARKER_LIFT
from robosuite_sa.envs.oracle import Oracle, run_oracle
from robosuite_sa.errors import InvalidInput

from ._helpers import make_env, run_oracle_trace

pytestmark = pytest.mark.sim

TASK_IDS = ["Seasoning", "Drink", "Utensil", "ReachCube"]


@pytest.fixture(scope="module", params=TASK_IDS)
def env(request: pytest.FixtureRequest) -> Any:
    """One Panda env per task, shared by this module's tests (seed 11)."""
    e = make_env(request.param, seed=11)
    yield e
    e.close()


def test_reset_and_step_on_panda(env: Any) -> None:
    obs = env.reset()
    assert env.action_dim == 7
    for _ in range(5):
        obs, reward, done, info = env.step(np.zeros(env.action_dim))
    assert isinstance(reward, float) and not done
    assert info["task_phase"] == env.task_phase
    assert np.all(np.isfinite(obs["robot0_eef_pos"]))


def test_phase_and_intent_are_well_formed(env: Any) -> None:
    env.reset()
    assert env.task_phase == env.PHASES[0]
    goals = env.goals()
    assert isinstance(goals, GoalSet)
    assert env.intended_goal in goals.names
    assert len(goals) <= env.MAX_GOALS


def test_goal_and_phase_observables(env: Any) -> None:
    obs = env.reset()
    goals = env.goals()
    expected = np.zeros((env.MAX_GOALS, 3))
    expected[: len(goals)] = goals.positions
    np.testing.assert_allclose(obs["goal_pos"], expected.ravel(), atol=1e-9)
    assert float(np.squeeze(obs["phase_index"])) == env.PHASES.index(env.task_phase)
    assert obs["object_pos"].shape == (3 * len(env.object_names),)
    first = env.sim.model.body_name2id(env._observed_objects()[env.object_names[0]].root_body)
    np.testing.assert_allclose(obs["object_pos"][:3], env.sim.data.body_xpos[first])
    assert env.observed_body_ids[0] == first
    assert len(env.observed_body_ids) == len(env.object_names)


def test_eef_pos_is_robosuites_eef_observation(env: Any) -> None:
    obs = env.reset()
    np.testing.assert_allclose(env.eef_pos(), obs["robot0_eef_pos"], atol=1e-9)


def test_phase_does_not_advance_with_time_alone(env: Any) -> None:
    env.reset()
    for _ in range(40):
        env.step(np.zeros(env.action_dim))
    assert env.task_phase == env.PHASES[0]
    assert not env._check_success()


def test_markers_are_visual_only_in_group_one(env: Any) -> None:
    env.reset()
    m = env.sim.model
    for gid in env.goal_marker_geom_ids:
        assert m.geom_group[gid] == 1
        assert m.geom_contype[gid] == 0 and m.geom_conaffinity[gid] == 0
        assert m.geom_rgba[gid, 3] == 0.0  # hidden after reset


def test_markers_follow_the_belief_and_hide(env: Any) -> None:
    env.reset()
    n = len(env.goals())
    belief = np.full(n, 0.5 / (n - 1))
    belief[0] = 0.5
    env.set_goal_markers(belief)
    m, d = env.sim.model, env.sim.data
    sizes = m.geom_size[env.goal_marker_geom_ids[:n], 0]
    assert sizes[0] > sizes[1]
    assert np.all(m.geom_rgba[env.goal_marker_geom_ids[:n], 3] > 0)
    # Discs on the table, under their goals.
    pos = d.mocap_pos[env.goal_marker_mocap_ids[:n]]
    np.testing.assert_allclose(pos[:, :2], env.goals().positions[:, :2])
    np.testing.assert_allclose(pos[:, 2], env.TABLE_TOP_Z + MARKER_LIFT)
    env.set_goal_markers(None)
    assert np.all(m.geom_rgba[env.goal_marker_geom_ids, 3] == 0)


def test_markers_reject_a_belief_of_the_wrong_length(env: Any) -> None:
    env.reset()
    with pytest.raises(InvalidInput, match="shape"):
        env.set_goal_markers(np.ones(len(env.goals()) + 1))


def test_markers_switch_to_uniform_at_their_next_update_and_hide_at_reset(env: Any) -> None:
    env.reset()
    m = env.sim.model
    n = len(env.goals())
    ids = env.goal_marker_geom_ids[:n]
    env.make_goal_markers_uniform()  # hidden markers stay hidden
    env.forget_goals()
    env.refresh_goal_markers()
    assert np.all(m.geom_rgba[ids, 3] == 0)
    belief = np.full(n, 0.5 / (n - 1))
    belief[0] = 0.5
    env.set_goal_markers(belief)
    assert m.geom_rgba[ids[0], 3] > m.geom_rgba[ids[1], 3]  # the likeliest is the most opaque
    env.make_goal_markers_uniform()
    env.refresh_goal_markers()  # the goals are those shown: nothing to redraw
    assert m.geom_rgba[ids[0], 3] > m.geom_rgba[ids[1], 3]
    env.forget_goals()
    env.refresh_goal_markers()
    np.testing.assert_array_equal(m.geom_rgba[ids], np.broadcast_to(m.geom_rgba[ids[0]], (n, 4)))
    env.reset_goal_markers()
    assert np.all(m.geom_rgba[env.goal_marker_geom_ids, 3] == 0)


def test_the_accessors_hand_out_nothing_that_changes_the_env(env: Any) -> None:
    env.reset()
    with pytest.raises(ValueError, match="read-only"):
        env.observed_body_ids[0] = 0
    with pytest.raises(TypeError):
        env.task_state_qpos["phase"] = slice(0, 1)
    env.goal_marker_geom_ids[:] = 0  # a copy
    assert len(set(env.goal_marker_geom_ids.tolist())) == env.MAX_GOALS


def test_shaped_reward_is_between_zero_and_one_before_success() -> None:
    shaped = make_env("Seasoning", seed=11, target="salt", reward_shaping=True)
    shaped.reset()
    rewards = [shaped.step(np.zeros(7))[1] for _ in range(3)]
    assert all(0.0 < r < 1.0 for r in rewards)
    # Nearer the intended goal, the shaped reward is higher.
    oracle = Oracle(shaped)
    far = shaped.reward()
    for _ in range(25):
        shaped.step(oracle.act())
    assert shaped.task_phase == "reach_item"
    assert shaped.reward() > far
    shaped.close()


def test_reward_scale_scales_the_success_reward() -> None:
    env = make_env("ReachCube", seed=0, layout=0, reward_scale=2.5)
    trace = run_oracle_trace(env)
    assert trace.success[-1] and trace.rewards[-1] == pytest.approx(2.5)
    env.close()


@pytest.fixture(scope="module")
def ur5e_drink() -> Any:
    e = make_env("Drink", robots="UR5e", seed=5)
    yield e
    e.close()


def test_kitchen_task_on_ur5e_makes_resets_and_steps(ur5e_drink: Any) -> None:
    env = ur5e_drink
    obs = env.reset()
    assert isinstance(env, KitchenEnv) and env.robots[0].name == "UR5e"
    for _ in range(5):
        obs, _, _, _ = env.step(np.zeros(env.action_dim))
    assert env.intended_goal in env.goals().names
    assert obs["goal_pos"].shape == (3 * env.MAX_GOALS,)


def test_kitchen_goals_move_with_the_arm_on_ur5e(ur5e_drink: Any) -> None:
    """The oracle's first moves on UR5e bring the gripper towards the can's grasp point."""
    env = ur5e_drink
    env.reset()
    oracle = Oracle(env)
    start = np.linalg.norm(env.eef_pos()[:2] - env.goals().position("can")[:2])
    for _ in range(30):
        env.step(oracle.act())
    end = np.linalg.norm(env.eef_pos()[:2] - env.goals().position("can")[:2])
    assert end < 0.5 * start


def test_oracle_reaches_the_green_cube_on_ur5e() -> None:
    env = make_env("ReachCube", robots="UR5e", seed=5, layout=1)
    trace = run_oracle_trace(env)
    assert trace.success[-1]
    env.close()


def test_dropping_the_item_goes_back_to_reach_item() -> None:
    """Phases follow the state both ways: let go mid-carry and the item is a goal again."""
    env = make_env("Seasoning", seed=3, target="pepper")
    env.reset()
    oracle = Oracle(env)
    for _ in range(env.horizon):
        env.step(oracle.act())
        if env.task_phase == "carry_to_target":
            break
    assert env.task_phase == "carry_to_target"
    for _ in range(10):  # lift a little higher, then let go
        env.step(np.array([0, 0, 0.5, 0, 0, 0, 1.0]))
    for _ in range(40):
        env.step(np.array([0, 0, 0, 0, 0, 0, -1.0]))
    assert env.task_phase == "reach_item"
    assert env.intended_goal == "pepper" and env.goals().names == env.ITEMS
    assert not env._check_success()
    env.close()


def test_run_oracle_returns_the_phases_up_to_done() -> None:
    env = make_env("ReachCube", seed=0, layout=2)
    phases = run_oracle(env)
    assert phases[-1] == "done" and set(phases[:-1]) == {"reach"}
    env.close()
