"""The per-step functions SharedAutonomy.step is made of, called through their public names."""

from __future__ import annotations

import numpy as np
import pytest

from robosuite_sa.assist import AssistConfig, GoalSet, SharedAutonomy, model

K = 0.0128
GOALS = np.array([[0.4, 0.1, 0.0], [0.4, -0.1, 0.05], [0.1, 0.3, 0.2]])


def test_goal_offsets_are_the_differences_and_their_norms() -> None:
    s = np.array([0.1, -0.2, 0.3])
    off = model.goal_offsets(s, GOALS)
    np.testing.assert_allclose(off.diff, GOALS - s)
    np.testing.assert_allclose(off.distance, np.linalg.norm(GOALS - s, axis=1))


def test_log_likelihood_is_minus_beta_cost_minus_log_z() -> None:
    s, u = np.array([0.0, 0.05, 0.0]), np.array([K, 0.0, 0.0])
    off = model.goal_offsets(s, GOALS)
    w = np.array([0.2, 0.5, 0.3])
    ll = model.log_likelihood(off, u, w, 60.0, K)
    expected = -60.0 * model.cost(off, u, w) - model.log_normalizer(off.distance, w, 60.0, K)
    np.testing.assert_allclose(ll, expected, rtol=1e-12)
    literal = model.log_likelihood(off, u, w, 60.0, K, normalize=False)
    np.testing.assert_allclose(literal, -60.0 * model.cost(off, u, w), rtol=1e-12)


def test_the_normalizer_weight_changes_only_log_z() -> None:
    off = model.goal_offsets(np.zeros(3), GOALS)
    u, w, ones = np.array([0.0, K, 0.0]), np.array([0.8, 0.1, 0.1]), np.ones(3)
    ll = model.log_likelihood(off, u, w, 60.0, K, normalizer_weight=ones)
    expected = -60.0 * model.cost(off, u, w) - model.log_normalizer(off.distance, ones, 60.0, K)
    np.testing.assert_allclose(ll, expected, rtol=1e-12)


def test_a_zero_input_is_informative_only_with_the_normalizer() -> None:
    off = model.goal_offsets(np.zeros(3), GOALS)
    w = np.array([0.7, 0.2, 0.1])  # aligned: the effort weight is the belief
    literal = model.log_likelihood(off, np.zeros(3), w, 60.0, K, normalize=False)
    np.testing.assert_allclose(literal, 0.0)
    exact = model.log_likelihood(off, np.zeros(3), w, 60.0, K)
    assert int(np.argmax(exact)) == 0  # letting go favours the goal the robot believes in


@pytest.mark.parametrize("target", ["expected", "argmax"])
def test_robot_action_points_where_the_target_says(target: str) -> None:
    belief = np.array([0.2, 0.7, 0.1])
    off = model.goal_offsets(np.zeros(3), GOALS)
    a = model.robot_action(off, belief, K, 0.5, target)
    delta = GOALS[1] if target == "argmax" else belief @ GOALS
    np.testing.assert_allclose(a / np.linalg.norm(a), delta / np.linalg.norm(delta))


@pytest.mark.parametrize("mode", ["learning", "aligned"])
def test_a_step_is_the_public_functions_composed(mode: str) -> None:
    cfg = AssistConfig.paper(mode)
    sa = SharedAutonomy(cfg)
    sa.reset(GoalSet(["a", "b", "c"], GOALS))
    s, a_h = np.array([0.05, 0.0, 0.02]), np.array([0.6, 0.3, 0.0])
    prior = sa.belief
    out = sa.step(s, a_h)
    off = model.goal_offsets(s, GOALS)
    weight = prior if cfg.effort_weighted_by_belief else np.ones(3)
    z_weight = np.ones(3) if mode == "aligned" and cfg.aligned_model == "release" else weight
    ll = model.log_likelihood(off, a_h * cfg.k, weight, cfg.beta, cfg.k, normalizer_weight=z_weight)
    belief = model.update_belief(prior, ll, cfg.max_belief)
    np.testing.assert_array_equal(out.belief, belief)
    a_r = model.robot_action(off, belief, cfg.k, cfg.gain, cfg.target)
    np.testing.assert_array_equal(out.robot_action, a_r)
    np.testing.assert_array_equal(out.blended_action, model.blend(a_h, a_r, out.alpha))
