"""Inputs at the core's boundaries: physical ranges, numpy scalars, wrong kinds (issue 13)."""

from __future__ import annotations

import json

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from robosuite_sa.assist import AssistConfig, GoalSet, SharedAutonomy
from robosuite_sa.assist.goals import MAX_POSITION_M
from robosuite_sa.errors import InvalidConfig, InvalidInput, UnknownName

GOALS = GoalSet(["a", "b"], [[0.4, 0.1, 0.0], [0.4, -0.1, 0.0]])


@pytest.mark.parametrize(
    "far", [1e155, -2e3, MAX_POSITION_M * 1.0001], ids=["1e155", "-2km", "edge"]
)
def test_goal_positions_beyond_the_physical_range_are_refused(far: float) -> None:
    with pytest.raises(InvalidInput, match=r"within \+-1000 m"):
        GoalSet(["a", "b"], [[0.4, 0.1, far], [0.4, -0.1, 0.0]])


def test_an_absurd_eef_position_raises_and_leaves_the_state_as_it_was() -> None:
    sa = SharedAutonomy(AssistConfig.paper("aligned"))
    sa.reset(GOALS)
    sa.step([0.0, 0.0, 0.0], [1.0, 1.0, 0.0])
    before = sa.step([0.01, 0.01, 0.0], [1.0, 1.0, 0.0])
    twin = SharedAutonomy(AssistConfig.paper("aligned"))
    twin.reset(GOALS)
    twin.step([0.0, 0.0, 0.0], [1.0, 1.0, 0.0])
    twin.step([0.01, 0.01, 0.0], [1.0, 1.0, 0.0])
    for bad in ([1e155, 0.0, 0.0], [0.0, -5e3, 0.0]):
        with pytest.raises(InvalidInput, match="`eef_pos` must be positions in metres"):
            sa.step(bad, [1.0, 0.0, 0.0])
    with pytest.raises(InvalidInput):
        sa.step([0.0, 0.0, 0.0], [np.nan, 0.0, 0.0])
    after, expected = (
        sa.step([0.02, 0.02, 0.0], [1.0, 1.0, 0.0]),
        twin.step([0.02, 0.02, 0.0], [1.0, 1.0, 0.0]),
    )
    assert np.all(np.isfinite(after.belief)) and np.isfinite(after.alpha)
    np.testing.assert_array_equal(after.belief, expected.belief)  # as if the bad steps never were
    assert after.alpha == expected.alpha and not np.array_equal(after.belief, before.belief)


@pytest.mark.parametrize("corner", [MAX_POSITION_M, -MAX_POSITION_M])
def test_the_edge_of_the_range_gives_finite_beliefs_and_actions(corner: float) -> None:
    goals = GoalSet(["a", "b"], [[corner, corner, corner], [-corner, -corner, -corner]])
    for mode in ("learning", "aligned"):
        sa = SharedAutonomy(AssistConfig.paper(mode))
        sa.reset(goals)
        for a_h in ([1.0, 0.0, 0.0], [0.0, 0.0, 0.0], [-1.0, 1.0, -1.0]):
            step = sa.step([-corner, corner, 0.0], a_h)
            assert np.all(np.isfinite(step.belief)) and np.isclose(step.belief.sum(), 1.0)
            assert np.all(np.isfinite(step.blended_action)) and 0.0 <= step.alpha <= 1.0


def test_numpy_scalars_count_as_numbers_and_are_stored_as_floats() -> None:
    cfg = AssistConfig.paper("aligned", beta=np.int64(60), gain=np.float32(0.5), k=np.float64(0.01))
    assert cfg.beta == 60.0 and type(cfg.beta) is float and type(cfg.gain) is float
    json.dumps(cfg.to_dict())  # still JSON-able
    assert AssistConfig.paper(np.str_("learning")).mode == "learning"


@pytest.mark.parametrize(
    ("changes", "words"),
    [
        (
            {"beta": "60"},
            "`beta` must be a finite number in the range (0.0, 1000000.0], got '60' (str)",
        ),
        ({"gain": None}, "`gain` must be a finite number in the range (0.0, 10.0], got None"),
        ({"alpha_min": True}, "`alpha_min` must be a finite number"),
        ({"mode": ["aligned"]}, "unknown mode ['aligned']; allowed: teleop, learning"),
        ({"target": None}, "unknown target None; allowed: expected, argmax"),
    ],
    ids=["string", "none", "bool", "list-mode", "none-target"],
)
def test_wrong_kinds_name_the_field_and_the_allowed_values(changes, words) -> None:
    with pytest.raises((InvalidConfig, UnknownName)) as err:
        AssistConfig.paper("aligned").replace(**changes)
    assert words in str(err.value)


def test_from_dict_of_a_non_mapping_is_a_clear_error() -> None:
    with pytest.raises(InvalidConfig, match="must be a mapping of fields"):
        AssistConfig.from_dict([("beta", 1.0)])  # type: ignore[arg-type]


coordinate = st.floats(-MAX_POSITION_M, MAX_POSITION_M, allow_nan=False)
point = st.tuples(coordinate, coordinate, coordinate)


@settings(max_examples=150, deadline=None)
@given(
    goals=st.lists(point, min_size=2, max_size=4, unique=True),
    eef=st.lists(point, min_size=3, max_size=3),
    push=st.tuples(*[st.floats(-1, 1)] * 3),
    mode=st.sampled_from(["learning", "aligned"]),
)
def test_any_position_in_the_range_keeps_the_belief_a_distribution(goals, eef, push, mode) -> None:
    sa = SharedAutonomy(AssistConfig.paper(mode))
    sa.reset(GoalSet([f"g{i}" for i in range(len(goals))], goals))
    for s in eef:
        step = sa.step(s, push)
        assert np.all(np.isfinite(step.belief)) and abs(step.belief.sum() - 1.0) < 1e-9
        assert np.all(np.isfinite(step.blended_action)) and 0.0 <= step.alpha <= 1.0
