"""The operator model's pure parts: aiming, the pad, the decisions and the participants."""

from __future__ import annotations

import math

import numpy as np
import pytest

from robosuite_sa.devices.sticks import saturate, scaled_deadzone
from robosuite_sa.errors import InvalidConfig
from robosuite_sa.operators.participant_model import (
    OperatorParams,
    ParticipantDistribution,
    interface_decision,
    motion_decision,
    sample_direction,
    stalled,
    thumb_to_stick,
)


@pytest.mark.parametrize("kappa", [2.0, 10.0, 50.0])
def test_boltzmann_directions_have_the_von_mises_fisher_mean_cosine(kappa: float) -> None:
    rng = np.random.default_rng(3)
    mu = np.array([0.0, 3.0, 4.0])
    xs = np.array([sample_direction(mu, kappa, rng) for _ in range(4000)])
    np.testing.assert_allclose(np.linalg.norm(xs, axis=1), 1.0, atol=1e-12)
    expected = 1.0 / math.tanh(kappa) - 1.0 / kappa  # E[mu . x] for the 3-D vMF
    assert (xs @ (mu / 5.0)).mean() == pytest.approx(expected, abs=0.02)


def test_more_rational_operators_aim_better() -> None:
    rng = np.random.default_rng(0)
    mu = np.array([1.0, 0.0, 0.0])
    sloppy = np.mean([sample_direction(mu, 3.0, rng)[0] for _ in range(500)])
    careful = np.mean([sample_direction(mu, 60.0, rng)[0] for _ in range(500)])
    assert careful > sloppy


def test_the_gate_and_the_deadzone_of_the_pad() -> None:
    np.testing.assert_allclose(saturate([3.0, 4.0, 0.0]), [0.6, 0.8, 0.0])
    np.testing.assert_allclose(scaled_deadzone([0.05, 0.05, 0.0], 0.1), 0.0)
    np.testing.assert_allclose(scaled_deadzone([1.0, 0.0, 0.0], 0.1), [1.0, 0.0, 0.0])
    np.testing.assert_allclose(scaled_deadzone([0.55, 0.0, 0.0], 0.1), [0.5, 0.0, 0.0])


def test_the_thumb_pushes_past_the_deadzone_by_its_compensation() -> None:
    raw = thumb_to_stick([0.3, 0.0, 0.0], 0.1, 1.0)
    np.testing.assert_allclose(raw, [0.4, 0.0, 0.0])
    np.testing.assert_allclose(thumb_to_stick([0.0, 0.0, 0.0], 0.1, 1.0), 0.0)
    # half compensation: a tiny intended push stays inside the deadzone
    tiny = thumb_to_stick([0.02, 0.0, 0.0], 0.1, 0.5)
    np.testing.assert_allclose(scaled_deadzone(tiny, 0.1), 0.0)


NAMES = ("salt", "pepper", "can")


@pytest.mark.parametrize(
    ("belief", "expected"),
    [
        pytest.param([0.8, 0.1, 0.1], "release", id="own-goal-confident"),
        pytest.param([0.5, 0.3, 0.2], "steer", id="own-goal-below-threshold"),
        pytest.param([0.2, 0.7, 0.1], "intervene", id="wrong-goal-leads"),
        pytest.param([0.34, 0.36, 0.30], "steer", id="wrong-lead-within-margin"),
    ],
)
def test_interface_decision_follows_the_first_study(belief: list[float], expected: str) -> None:
    params = OperatorParams(release_threshold=0.6, intervene_margin=0.05)
    assert interface_decision(NAMES, belief, "salt", params) == expected


def test_motion_decision_needs_clear_unambiguous_motion_toward_the_own_goal() -> None:
    params = OperatorParams(motion_trust=0.9, motion_margin=0.1)
    eef = np.zeros(3)
    goals = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 0.05, 0.0]])
    toward_own = np.array([0.1, 0.0, 0.0])
    separate = goals[:2]
    assert motion_decision(toward_own, eef, separate, 0, params) == "release"
    # a second goal right beside the own one: the motion cannot tell them apart
    assert motion_decision(toward_own, eef, goals, 0, params) == "steer"
    assert motion_decision(np.array([0.0, 0.1, 0.0]), eef, separate, 0, params) == "steer"
    assert motion_decision(np.array([0.001, 0, 0]), eef, separate, 0, params) == "steer"


@pytest.mark.parametrize(
    ("velocity", "expected"),
    [
        pytest.param([0.05, 0.0, 0.0], False, id="heading-for-the-goal"),
        pytest.param([0.01, 0.0, 0.0], True, id="creeping"),
        pytest.param([0.0, 0.2, 0.0], True, id="fast-but-sideways"),
        pytest.param([-0.1, 0.0, 0.0], True, id="going-away"),
    ],
)
def test_stalled_means_no_headway_toward_the_goal(velocity: list[float], expected: bool) -> None:
    goal = np.array([0.3, 0.0, 0.0])
    assert stalled(np.array(velocity), np.zeros(3), goal) is expected
    assert stalled(np.array(velocity), goal, goal) is False  # already there: nothing to make


def test_participants_are_drawn_reproducibly_within_their_ranges() -> None:
    dist = ParticipantDistribution()
    a = [dist.sample(np.random.default_rng(s)) for s in range(50)]
    b = [dist.sample(np.random.default_rng(s)) for s in range(50)]
    assert a == b
    assert len({p.rationality for p in a}) == 50
    assert all(0.45 <= p.release_threshold <= 0.8 for p in a)
    assert all(0.15 <= p.reaction_delay_s <= 0.35 for p in a)


def test_fixed_fields_pin_every_participant() -> None:
    dist = ParticipantDistribution.with_fixed(release_threshold=0.9, rationality=7.0)
    p = dist.sample(np.random.default_rng(1))
    assert (p.release_threshold, p.rationality) == (0.9, 7.0)
    with pytest.raises(InvalidConfig, match="unknown OperatorParams field"):
        ParticipantDistribution.with_fixed(bravery=1.0)


@pytest.mark.parametrize(
    ("field", "value"),
    [("rationality", 0.0), ("effort", 1.5), ("release_threshold", -0.1), ("intervene_gain", 0.5)],
)
def test_params_out_of_range_name_the_range(field: str, value: float) -> None:
    with pytest.raises(InvalidConfig, match=f"`{field}` must be in the range"):
        OperatorParams(**{field: value})


def test_params_round_trip_through_a_dict() -> None:
    p = OperatorParams(effort=0.6)
    assert OperatorParams.from_dict(p.to_dict()) == p
    assert p.replace(effort=0.7).effort == 0.7


def test_stable_slow_radius_keeps_the_phase_margin_and_the_distribution_uses_it() -> None:
    import math

    from robosuite_sa.operators.participant_model import STABILITY_MARGIN, stable_slow_radius

    for delay, lag in ((0.35, 0.15), (0.25, 0.1), (0.15, 0.05)):
        r = stable_slow_radius(delay, lag)
        omega = 0.256 / r
        phase = omega * delay + math.atan(omega * lag)
        assert phase == pytest.approx(math.pi / 2 - STABILITY_MARGIN, abs=1e-6)
    assert stable_slow_radius(0.35, 0.15) > stable_slow_radius(0.15, 0.05)  # laggier: gentler
    rng = np.random.default_rng(0)
    for _ in range(50):
        p = ParticipantDistribution().sample(rng)
        assert p.slow_radius >= stable_slow_radius(p.reaction_delay_s, p.smoothing_s) - 1e-12
    pinned = ParticipantDistribution.with_fixed(slow_radius=0.05).sample(rng)
    assert pinned.slow_radius == 0.05  # a pinned value is left alone (the sweep)
