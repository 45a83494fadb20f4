"""The per-step functions SharedAutonomy.step is made of, called through their public names."""

from __future__ import annotations

import math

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
def test_a_push_is_the_public_functions_composed(mode: str) -> None:
    cfg = AssistConfig.paper(mode)
    sa = SharedAutonomy(cfg)
    sa.reset(GoalSet(["a", "b", "c"], GOALS))
    s, a_h = np.array([0.05, 0.0, 0.02]), np.array([0.6, 0.3, 0.0])
    prior = sa.belief
    out = sa.step(s, a_h)
    off = model.goal_offsets(s, GOALS)
    rebut = prior if mode == "aligned" else 0.0
    ll = model.push_log_likelihood(off, a_h * cfg.k, rebut, cfg.beta)
    belief = model.update_belief(prior, ll, cfg.max_belief)
    np.testing.assert_array_equal(out.belief, belief)
    a_r = model.robot_action(off, belief, cfg.k, cfg.gain, cfg.target)
    np.testing.assert_array_equal(out.robot_action, a_r)
    np.testing.assert_array_equal(out.blended_action, model.blend(a_h, a_r, out.alpha))


@pytest.mark.parametrize("mode", ["learning", "aligned"])
def test_letting_go_is_the_release_likelihood_in_aligned_and_nothing_else(mode: str) -> None:
    cfg = AssistConfig.paper(mode)
    sa = SharedAutonomy(cfg)
    sa.reset(GoalSet(["a", "b", "c"], GOALS), [0.5, 0.3, 0.2])
    prior = sa.belief
    out = sa.step(np.array([0.05, 0.0, 0.02]), np.array([0.02, 0.0, 0.03]))  # below 0.05
    if mode == "aligned":
        ll = model.release_log_likelihood(prior, cfg.beta, cfg.k)
        np.testing.assert_array_equal(out.belief, model.update_belief(prior, ll, cfg.max_belief))
        assert out.belief[0] > prior[0]
    else:
        np.testing.assert_array_equal(out.belief, prior)


def test_the_far_normalizer_is_the_limit_of_the_per_goal_one() -> None:
    w = np.array([0.0, 0.3, 1.0])
    far = model.log_normalizer_far(w, 60.0, K)
    at_5m = model.log_normalizer(np.full(3, 5.0), w, 60.0, K)
    np.testing.assert_allclose(far, at_5m, rtol=0, atol=5e-3)
    assert far[0] > far[1] > far[2]  # a larger effort weight makes letting go likelier


@pytest.mark.parametrize(
    ("u", "expected"),
    [
        ([K, 0.0, 0.0], [0.0, K]),  # toward the first goal, straight away from the second
        ([0.0, K, 0.0], [0.0, 0.0]),  # sideways to both: no part points away
        ([-0.6 * K, 0.8 * K, 0.0], [0.6 * K, 0.0]),
    ],
    ids=["toward-away", "sideways", "partly-away"],
)
def test_rebuttal_away_is_the_part_of_the_push_that_points_away(u, expected) -> None:
    off = model.goal_offsets(np.zeros(3), np.array([[0.3, 0.0, 0.0], [-0.3, 0.0, 0.0]]))
    np.testing.assert_allclose(model.rebuttal_away(off, np.array(u)), expected, atol=1e-15)


def _two_goals(angle_deg: float) -> model.GoalOffsets:
    a = math.radians(angle_deg)
    goals = np.array([[1.0, 0.0, 0.0], [math.cos(a), math.sin(a), 0.0]])
    return model.goal_offsets(np.zeros(3), goals)


@pytest.mark.parametrize("angle", [10.0, 30.0, 90.0, 150.0])
def test_a_push_straight_at_one_goal_rebuts_the_other_fully_at_any_separation(angle) -> None:
    # Far from both goals (1 m, one step of 1 mm): pushing straight at goal 1 rebuts goal 0
    # by nearly the whole push, whether the goals are 10 or 150 degrees apart; goal 1, which
    # explains the push best, is not rebutted at all.
    off = _two_goals(angle)
    u = 1e-3 * off.diff[1]
    r = model.rebuttal(off, u)
    assert r[1] == 0.0
    assert r[0] == pytest.approx(1e-3, rel=2e-3)


def test_a_push_between_two_goals_rebuts_the_one_it_explains_worse_in_proportion() -> None:
    # Goals 20 degrees apart; a push 15 degrees from goal 0 (5 from goal 1) rebuts goal 0 by
    # sin(15 - 10) / sin(10) of itself (module docstring, far from both), and a push on the
    # bisector rebuts neither.
    off = _two_goals(20.0)
    for angle, share in [(15.0, math.sin(math.radians(5)) / math.sin(math.radians(10))), (10, 0)]:
        a = math.radians(angle)
        u = 1e-4 * np.array([math.cos(a), math.sin(a), 0.0])
        np.testing.assert_allclose(model.rebuttal(off, u), [1e-4 * share, 0.0], atol=1e-7)


def test_goals_in_line_with_the_arm_are_not_told_apart_by_rounding() -> None:
    # Two goals 1 degree apart: a push straight at one rebuts the other only in proportion to
    # (1 - cos 1) / (1 - cos 5), not fully.
    off = _two_goals(1.0)
    u = 1e-4 * off.diff[1]
    expected = (1 - math.cos(math.radians(1))) / (1 - math.cos(math.radians(5)))
    assert model.rebuttal(off, u)[0] == pytest.approx(1e-4 * expected, rel=0.02)


def test_no_goal_is_rebutted_with_one_goal_or_at_the_goal_itself() -> None:
    one = model.goal_offsets(np.zeros(3), np.array([[0.3, 0.0, 0.0]]))
    assert model.rebuttal(one, np.array([-K, 0.0, 0.0]))[0] == 0.0
    at = model.goal_offsets(np.zeros(3), np.array([[0.0, 0.0, 0.0], [0.3, 0.0, 0.0]]))
    r = model.rebuttal(at, np.array([K, 0.0, 0.0]))
    assert r[0] == 0.0 and r[1] == 0.0
