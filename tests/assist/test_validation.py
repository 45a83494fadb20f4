"""Bad input fails at the boundary with a message that names what is wrong."""

from __future__ import annotations

import json

import numpy as np
import pytest

from robosuite_sa.assist import AssistConfig, GoalSet, SharedAutonomy
from robosuite_sa.errors import InvalidConfig, InvalidInput, UnknownName

GOALS = GoalSet(["a", "b"], [[0.4, 0.1, 0.0], [0.4, -0.1, 0.0]])


@pytest.mark.parametrize(
    ("field", "value", "words"),
    [
        ("beta", 0.0, "`beta` must be in the range (0.0"),
        ("beta", float("nan"), "`beta` must be a finite number"),
        ("k", -0.01, "`k` must be in the range"),
        ("max_belief", 0.4, "`max_belief` must be in the range (0.5, 1.0]"),
        ("gain", 0.0, "`gain`"),
        ("alpha_min", 1.5, "`alpha_min` must be in the range [0.0, 1.0]"),
        ("alpha_start", 0.1, "`alpha_start` must be in the range [0.25, 1.0]"),
        ("step_up", -0.1, "`step_up`"),
        ("input_threshold", 1.0, "`input_threshold` must be in the range [0, 1)"),
        ("rebuttal_gain", -0.5, "`rebuttal_gain` must be in the range [0.0, 100.0]"),
    ],
    ids=lambda v: str(v),
)
def test_config_values_out_of_range_are_named(field, value, words) -> None:
    with pytest.raises(InvalidConfig) as err:
        AssistConfig.paper("aligned", **{field: value})
    assert words in str(err.value)


@pytest.mark.parametrize(
    ("field", "value", "allowed"),
    [
        ("mode", "assisted", "teleop, learning, communication, aligned"),
        ("normalizer", "approx", "exact, none"),
        ("target", "nearest", "expected, argmax"),
        ("aligned_model", "literal", "release, away, paper"),
    ],
)
def test_unknown_names_list_the_allowed_values(field, value, allowed) -> None:
    with pytest.raises(UnknownName) as err:
        AssistConfig(**{field: value})
    assert allowed in str(err.value)
    assert repr(value) in str(err.value)


def test_unknown_preset_lists_presets() -> None:
    with pytest.raises(UnknownName, match="paper, reference"):
        AssistConfig.preset("javdani")


def test_confidence_gate_needs_both_fields() -> None:
    with pytest.raises(InvalidConfig, match="set both or neither"):
        AssistConfig(confidence_margin=0.15)


def test_config_round_trips_through_json() -> None:
    cfg = AssistConfig.reference("aligned", beta=42.0)
    assert AssistConfig.from_dict(json.loads(json.dumps(cfg.to_dict()))) == cfg
    with pytest.raises(InvalidConfig, match="unknown AssistConfig field"):
        AssistConfig.from_dict({"mode": "aligned", "betta": 1.0})


@pytest.mark.parametrize(
    ("names", "positions", "words"),
    [
        ([], np.zeros((0, 3)), "at least one"),
        (["a", ""], np.zeros((2, 3)), "non-empty"),
        (["a", "a"], np.zeros((2, 3)), "repeated: a"),
        (["a", "b"], np.zeros((2, 2)), "shape (2, 3)"),
        (["a"], [[0.0, np.nan, 0.0]], "finite"),
    ],
    ids=["empty", "blank-name", "duplicate", "wrong-shape", "nan"],
)
def test_goalset_validation(names, positions, words) -> None:
    with pytest.raises(InvalidInput) as err:
        GoalSet(names, positions)
    assert words in str(err.value)


def test_goalset_lookup_names_the_goals() -> None:
    assert GOALS.index("b") == 1
    with pytest.raises(KeyError, match="goals: a, b"):
        GOALS.index("c")


@pytest.mark.parametrize(
    ("eef", "a_h", "words"),
    [
        ([0.0, 0.0], [0.0, 0.0, 0.0], "`eef_pos` must have shape (3,)"),
        ([0.0, np.nan, 0.0], [0.0, 0.0, 0.0], "`eef_pos` must be finite"),
        ([0.0, 0.0, 0.0], [np.inf, 0.0, 0.0], "`human_translation` must be finite"),
        ([0.0, 0.0, 0.0], "fast", "`human_translation` must be a numeric array"),
    ],
    ids=["short-eef", "nan-eef", "inf-action", "text-action"],
)
def test_step_rejects_bad_arrays(eef, a_h, words) -> None:
    sa = SharedAutonomy(AssistConfig.paper())
    sa.reset(GOALS)
    with pytest.raises(InvalidInput) as err:
        sa.step(eef, a_h)
    assert words in str(err.value)
    np.testing.assert_array_equal(sa.belief, [0.5, 0.5])  # nothing half-applied


def test_step_before_reset_says_so() -> None:
    with pytest.raises(RuntimeError, match="before reset"):
        SharedAutonomy().step([0, 0, 0], [0, 0, 0])


@pytest.mark.parametrize("prior", [[1.0, -0.5], [0.0, 0.0], [1.0, 2.0, 3.0]])
def test_bad_priors(prior) -> None:
    with pytest.raises(InvalidInput):
        SharedAutonomy().reset(GOALS, prior)


@pytest.mark.parametrize("config", [{"mode": "aligned"}, "aligned"], ids=["dict", "str"])
def test_the_core_refuses_a_config_that_is_not_one(config) -> None:
    # Issue 35: SharedAutonomy({...}) raised AttributeError ('normalizer').
    with pytest.raises(InvalidConfig, match=r"must be an AssistConfig .*from_dict"):
        SharedAutonomy(config)
