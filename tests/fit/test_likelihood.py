"""The human models' likelihood: a proper distribution, sampled exactly, fitted back."""

from __future__ import annotations

import math

import numpy as np
import pytest

from robosuite_sa.assist import AssistConfig, model
from robosuite_sa.fit.beta import fit_beta
from robosuite_sa.fit.likelihood import (
    ball_volume,
    concat,
    direction_nodes,
    far_shares,
    log_likelihood_steps,
    log_normalizer_layout,
    log_normalizer_rebuttal,
    sample_input,
    step_table,
)
from robosuite_sa.fit.simulate import BoltzmannParticipant, simulate_boltzmann

K = AssistConfig.paper("teleop").k
EEF = np.array([0.0, 0.0, 0.9])
GOAL = np.array([0.02, -0.01, 0.88])  # within two steps: the normaliser's hard case
BETA = 200.0
LOG_V = math.log(ball_volume(K)) - 1.0


def _uniform_ball(rng: np.random.Generator, n: int) -> np.ndarray:
    v = rng.normal(size=(n, 3))
    v /= np.linalg.norm(v, axis=1, keepdims=True)
    return v * (K * rng.uniform(size=n) ** (1 / 3))[:, None]


@pytest.mark.parametrize(
    ("model_name", "belief"), [("effort", 0.3), ("belief", 0.8), ("aligned", 0.6)]
)
def test_letting_go_and_the_pushes_sum_to_one(model_name, belief) -> None:
    """P(let go) plus the pushes' density integrated over the ball (Monte Carlo, independent
    of assist.model's quadrature) is 1."""
    rng = np.random.default_rng(1)
    u = _uniform_ball(rng, 6000)
    n = len(u) + 1
    a = np.vstack([np.zeros(3), u / K])  # the first step lets go
    table = step_table(
        np.repeat(EEF[None], n, 0),
        np.repeat(GOAL[None], n, 0),
        a,
        np.full(n, belief),
        k=K,
        input_threshold=1e-9,
    )
    ll = log_likelihood_steps(table, model_name, BETA, LOG_V)
    total = math.exp(ll[0]) + ball_volume(K) * np.exp(ll[1:]).mean()
    assert total == pytest.approx(1.0, abs=0.03)


def test_the_rebuttal_normaliser_is_the_plain_one_without_rebuttal_and_falls_with_it() -> None:
    """At ``g = 0`` the aligned model's normaliser is the effort model's (weight 1); a rebuttal
    weight only removes mass (pushes away cost more), most where the goal is within a step
    (where pushes past it point away too)."""
    d = np.array([0.005, 0.02, 0.1, 0.4])
    plain = model.log_normalizer(d, np.ones(4), BETA, K)
    np.testing.assert_allclose(log_normalizer_rebuttal(d, np.zeros(4), BETA, K), plain, atol=1e-9)
    heavy = log_normalizer_rebuttal(d, np.full(4, 0.9), BETA, K)
    assert (heavy < plain).all() and (np.diff(plain - heavy) <= 1e-5).all()


def test_the_sampler_draws_the_models_distribution() -> None:
    """Release frequency and the mean cosine toward the goal of sample_input's draws against
    the same expectations computed from the density by importance weighting."""
    rng = np.random.default_rng(2)
    w = 0.4
    draws = np.array([sample_input(rng, EEF, GOAL, w, BETA, LOG_V, K) for _ in range(1500)])
    released = np.linalg.norm(draws, axis=1) == 0
    offsets = model.goal_offsets(EEF, GOAL[None])
    log_z = float(model.log_normalizer(offsets.distance, np.array([w]), BETA, K)[0])
    p_release = 1.0 / (1.0 + math.exp(log_z - LOG_V))
    assert released.mean() == pytest.approx(p_release, abs=0.04)
    to_goal = (GOAL - EEF) / np.linalg.norm(GOAL - EEF)
    pushes = draws[~released]
    cos = pushes @ to_goal / np.linalg.norm(pushes, axis=1)
    u = _uniform_ball(np.random.default_rng(3), 8000)
    weight = np.exp([-BETA * model.cost(offsets, x, w)[0] for x in u])
    expected = float((weight * (u @ to_goal) / np.linalg.norm(u, axis=1)).sum() / weight.sum())
    assert 0.2 < expected < 0.9  # the draws lean toward the goal, not all the way
    assert cos.mean() == pytest.approx(expected, abs=0.04)


@pytest.mark.parametrize("human_model", ["effort", "belief", "aligned"])
def test_beta_is_recovered_from_data_the_model_generated(human_model) -> None:
    """Within 20 % (the issue's target), and inside its profile interval."""
    rng = np.random.default_rng(4)
    truth = BoltzmannParticipant(beta=120.0, log_volume=LOG_V, human_model=human_model)
    table = simulate_boltzmann(rng, truth, "aligned", episodes=8, horizon=150)
    fit = fit_beta(table, human_model)
    assert abs(fit.beta / truth.beta - 1) < 0.2
    assert fit.beta_low < truth.beta < fit.beta_high
    assert abs(fit.log_volume - truth.log_volume) < 0.5


@pytest.mark.parametrize("truth_model", ["effort", "belief"])
def test_the_generating_model_explains_new_episodes_better(truth_model) -> None:
    """Fitted on some episodes, each model scores episodes it was not fitted on: the model
    that generated them scores higher."""
    rng = np.random.default_rng(5)
    truth = BoltzmannParticipant(beta=250.0, log_volume=LOG_V, human_model=truth_model)
    train = concat(
        [simulate_boltzmann(rng, truth, m, episodes=3, horizon=150) for m in ("teleop", "aligned")]
    )
    test = simulate_boltzmann(rng, truth, "aligned", episodes=4, horizon=150)
    scores = {}
    for name in ("effort", "belief"):
        fit = fit_beta(train, name, interval=False)
        scores[name] = float(log_likelihood_steps(test, name, fit.beta, fit.log_volume).sum())
    other = "belief" if truth_model == "effort" else "effort"
    assert scores[truth_model] > scores[other]


def _layout_offsets(eef: np.ndarray, goal: np.ndarray, others: list) -> model.GoalOffsets:
    return model.goal_offsets(eef, np.vstack([goal[None], np.asarray(others, float)]))


def test_the_layout_normaliser_is_the_plain_one_without_rebuttal() -> None:
    # Far from the goal (the closed form) and near it (the radial rule), a share of 0
    # everywhere gives the effort model's normaliser.
    _, _, w = direction_nodes()
    for goal in (np.array([0.3, 0.1, 0.85]), GOAL):
        d = np.array([np.linalg.norm(goal - EEF)])
        zero = np.zeros((1, len(w)))
        got = log_normalizer_layout(d, zero, np.array([0.7]), BETA, K)
        plain = model.log_normalizer(d, np.ones(1), BETA, K)
        np.testing.assert_allclose(got, plain, atol=1e-3)


def test_the_layout_normaliser_with_the_away_share_is_the_away_models() -> None:
    # The share of rebuttal_away (max(0, -c) for every direction) through the layout rule
    # reproduces log_normalizer_rebuttal, which integrates it in closed form.
    c, _, _ = direction_nodes()
    away = np.maximum(0.0, -c)[None, :]
    for d in (np.array([0.35]), np.array([0.05])):  # the far rule and the near one
        for g in (0.3, 1.0):
            for beta in (BETA, 2000.0):
                got = log_normalizer_layout(d, away, np.array([g]), beta, K)
                exact = log_normalizer_rebuttal(d, np.array([g]), beta, K)
                np.testing.assert_allclose(got, exact, atol=2e-3)


def test_the_far_shares_are_the_cores_rebuttal_far_from_the_goals() -> None:
    # Goals 1 m away: the share at each node direction is what assist.model.rebuttal says of
    # a 1 mm push that way (goal 0 among a goal 15 degrees away and one 100 degrees away).
    rng = np.random.default_rng(3)
    a, b = math.radians(15), math.radians(100)
    goals = np.array([[1.0, 0, 0], [math.cos(a), math.sin(a), 0], [math.cos(b), 0, math.sin(b)]])
    off = model.goal_offsets(np.zeros(3), goals)
    shares = far_shares(off)
    c, phi, _ = direction_nodes()
    z = np.array([1.0, 0.0, 0.0])
    for m in rng.choice(len(c), 40, replace=False):
        # every direction at cosine c[m] from goal 0: the share depends on the azimuth only
        # through the cosines with the other goals, so rebuild the node's direction in the
        # same frame as far_shares (x = z cross e_y, y = z cross x)
        x = np.cross(z, np.array([0.0, 1.0, 0.0]))
        x /= np.linalg.norm(x)
        y = np.cross(z, x)
        sin = math.sqrt(max(1 - c[m] ** 2, 0.0))
        u = 1e-4 * (c[m] * z + sin * math.cos(phi[m]) * x + sin * math.sin(phi[m]) * y)
        assert shares[m] == pytest.approx(model.rebuttal(off, u)[0] / 1e-4, abs=1e-3)
    assert shares.max() == pytest.approx(1.0)
    assert shares[np.argmax(c)] == 0.0  # straight at goal 0: goal 0 explains it best


@pytest.mark.parametrize("human_model", ["aligned", "away"])
def test_the_rebuttal_models_sum_to_one_among_other_goals(human_model) -> None:
    """The aligned models' pushes with two other goals near the own one (the new rebuttal
    depends on them) and the atom sum to 1 (Monte Carlo of the density over the ball)."""
    rng = np.random.default_rng(2)
    eef = np.array([0.0, 0.0, 0.9])
    goal = np.array([0.3, 0.0, 0.85])
    others = np.array([[0.3, 0.08, 0.85], [0.25, -0.15, 0.9]])
    u = _uniform_ball(rng, 8000)
    n = len(u) + 1
    table = step_table(
        np.repeat(eef[None], n, 0),
        np.repeat(goal[None], n, 0),
        np.vstack([np.zeros(3), u / K]),
        np.full(n, 0.8),
        k=K,
        input_threshold=1e-9,
        others=np.repeat(others[None], n, 0),
    )
    ll = log_likelihood_steps(table, human_model, BETA, LOG_V)
    total = math.exp(ll[0]) + ball_volume(K) * np.exp(ll[1:]).mean()
    assert total == pytest.approx(1.0, abs=0.03)
