"""The pure functions of robosuite_sa.assist.model, against definitions and brute force."""

from __future__ import annotations

import numpy as np
import pytest

from robosuite_sa.assist import model

U = 0.0128


def monte_carlo_z(beta: float, distance: float, weight: float, n: int, seed: int) -> float:
    """Brute force: Z = volume(ball) * mean over uniform u in the ball of exp(-beta Q)."""
    rng = np.random.default_rng(seed)
    v = rng.normal(size=(n, 3))
    v /= np.linalg.norm(v, axis=1, keepdims=True)
    r = U * rng.random(n) ** (1 / 3)
    u = v * r[:, None]
    goal = np.array([distance, 0.0, 0.0])
    q = np.linalg.norm(goal - u, axis=1) - distance + weight * r
    return float(np.mean(np.exp(-beta * q)) * 4 / 3 * np.pi * U**3)


@pytest.mark.parametrize(
    ("beta", "distance", "weight"),
    [
        (60.0, 0.40, 1.0),
        (60.0, 0.40, 0.2),
        (60.0, 0.005, 0.9),  # the goal inside the ball: the kink at r = D
        (300.0, 0.10, 0.5),
        (5.0, 0.0, 1.0),  # on the goal
    ],
    ids=["far-w1", "far-w0.2", "inside-ball", "sharp", "on-goal"],
)
def test_exact_normalizer_agrees_with_monte_carlo(beta, distance, weight) -> None:
    exact = np.exp(model.log_normalizer(np.array([distance]), np.array([weight]), beta, U))[0]
    brute = monte_carlo_z(beta, distance, weight, n=400_000, seed=7)
    assert exact == pytest.approx(brute, rel=0.01)


def test_normalizer_is_vectorised_over_goals() -> None:
    d = np.array([0.4, 0.005, 0.1])
    w = np.array([1.0, 0.5, 0.2])
    together = model.log_normalizer(d, w, 60.0, U)
    apart = [model.log_normalizer(d[i : i + 1], w[i : i + 1], 60.0, U)[0] for i in range(3)]
    np.testing.assert_allclose(together, apart, rtol=1e-12)


def test_normalizer_shrinks_with_the_effort_weight() -> None:
    logz = model.log_normalizer(np.full(3, 0.3), np.array([0.0, 0.5, 1.0]), 60.0, U)
    assert logz[0] > logz[1] > logz[2]


def test_cost_matches_its_definition() -> None:
    s = np.array([0.1, 0.2, 0.3])
    u = np.array([0.01, 0.0, -0.005])
    goals = np.array([[0.5, 0.2, 0.3], [0.1, -0.3, 0.3]])
    w = np.array([1.0, 0.25])
    expected = [
        np.linalg.norm(s + u - g) - np.linalg.norm(s - g) + wi * np.linalg.norm(u)
        for g, wi in zip(goals, w, strict=True)
    ]
    np.testing.assert_allclose(model.cost(model.goal_offsets(s, goals), u, w), expected)


def test_moving_toward_a_goal_costs_less_for_it() -> None:
    goals = np.array([[0.4, 0.0, 0.0], [-0.4, 0.0, 0.0]])
    q = model.cost(model.goal_offsets(np.zeros(3), goals), np.array([U, 0, 0]), 1.0)
    assert q[0] < q[1]
    assert q[0] == pytest.approx(0.0, abs=1e-12)  # progress U, effort U


def test_clip_belief_caps_the_top_goal_and_keeps_the_sum() -> None:
    b = model.clip_belief(np.array([0.999, 0.0008, 0.0002]), 0.95)
    assert b[0] == pytest.approx(0.95)
    assert b.sum() == pytest.approx(1.0, abs=1e-12)
    assert b[1] / b[2] == pytest.approx(4.0)  # shared in proportion


def test_clip_belief_floors_zeros_so_goals_can_recover() -> None:
    b = model.clip_belief(np.array([0.5, 0.5, 0.0]), 0.99)
    assert b[2] == pytest.approx(model.BELIEF_FLOOR, rel=1e-6)
    assert b.sum() == pytest.approx(1.0, abs=1e-12)


def test_update_belief_is_bayes_rule() -> None:
    prior = np.array([0.5, 0.3, 0.2])
    log_lik = np.log(np.array([0.1, 0.4, 0.2]))
    post = model.update_belief(prior, log_lik, 1.0)
    expected = prior * np.exp(log_lik)
    np.testing.assert_allclose(post, expected / expected.sum())


def test_update_belief_survives_huge_log_likelihoods() -> None:
    post = model.update_belief(np.array([0.5, 0.5]), np.array([-1e6, -2e6]), 0.99)
    np.testing.assert_allclose(post, [0.99, 0.01])


@pytest.mark.parametrize(
    ("alpha", "norm", "expected"),
    [(0.5, 0.0, 0.55), (0.98, 0.0, 1.0), (0.5, 0.9, 0.4), (0.3, 0.9, 0.25), (0.5, 0.049, 0.55)],
    ids=["up", "up-capped", "down", "down-floored", "below-threshold"],
)
def test_update_alpha_schedule(alpha, norm, expected) -> None:
    out = model.update_alpha(
        alpha,
        norm,
        input_threshold=0.05,
        step_up=0.05,
        step_down=0.1,
        alpha_min=0.25,
        alpha_max=1.0,
    )
    assert out == pytest.approx(expected)


def test_robot_action_keeps_direction_when_clipped() -> None:
    goals = np.array([[0.4, 0.2, 0.0]])
    a = model.robot_action(model.goal_offsets(np.zeros(3), goals), np.ones(1), U, 0.5, "expected")
    assert np.linalg.norm(a) == pytest.approx(1.0)  # the full stick, in any direction
    np.testing.assert_allclose(a / np.linalg.norm(a), goals[0] / np.linalg.norm(goals[0]))


def test_robot_action_is_proportional_near_the_goal() -> None:
    goals = np.array([[0.004, 0.0, 0.0]])
    a = model.robot_action(model.goal_offsets(np.zeros(3), goals), np.ones(1), U, 0.5, "expected")
    np.testing.assert_allclose(a, [0.5 * 0.004 / U, 0.0, 0.0])
