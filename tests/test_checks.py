"""The array checks of checks.py: what they accept, and what each refusal says."""

from __future__ import annotations

import re

import numpy as np
import pytest

from robosuite_sa.checks import BELIEF_TOLERANCE, check_array, check_belief, check_int
from robosuite_sa.errors import InvalidConfig, InvalidInput

NAN, INF = float("nan"), float("inf")


def refusal(call, *args, **kwargs) -> str:
    """The message of the InvalidInput that ``call(*args, **kwargs)`` raises."""
    with pytest.raises(InvalidInput) as err:
        call(*args, **kwargs)
    assert not isinstance(err.value, InvalidConfig)  # a bad array is an input, not a setting
    return str(err.value)


# --------------------------------------------------------------------------- check_array
@pytest.mark.parametrize(
    ("value", "shape"),
    [
        ([1, 2, 3], (3,)),
        ((0.5, -1.0), (2,)),
        (np.zeros((4, 3), np.float32), (4, 3)),
        (np.zeros((4, 3)), ("G", 3)),
        (np.zeros((0, 7)), ("T", "A")),
        (np.zeros((2, 5, 1)), None),
        (2.5, None),
        (2.5, ()),
    ],
    ids=["int-list", "tuple", "float32", "named-axis", "empty-2d", "any-shape", "scalar", "0-d"],
)
def test_numeric_arrays_of_the_shape_asked_for_pass_as_float64(value, shape) -> None:
    arr = check_array(value, "x", shape=shape)
    assert arr.dtype == np.float64
    np.testing.assert_array_equal(arr, np.asarray(value, dtype=np.float64))


def test_a_float64_array_is_returned_itself_unless_a_copy_is_asked_for() -> None:
    value = np.array([1.0, 2.0, 3.0])
    assert check_array(value, "x", shape=(3,)) is value
    copied = check_array(value, "x", shape=(3,), copy=True)
    assert copied is not value
    value[0] = 9.0
    assert copied[0] == 1.0


@pytest.mark.parametrize(
    ("value", "words"),
    [
        ("fast", ["`x` must be a numeric array of shape (3,)", "got 'fast'", "must be numeric"]),
        ([[1.0, 2.0], [3.0]], ["`x` must be a numeric array of shape (3,)", "must be numeric"]),
        ([1.0, {"a": 1}, 3.0], ["`x` must be a numeric array", "{'a': 1}", "dict"]),
    ],
    ids=["text", "ragged", "dict-entry"],
)
def test_what_is_no_number_is_refused_showing_what_was_given(value, words) -> None:
    message = refusal(check_array, value, "x", shape=(3,))
    for word in words:
        assert word in message


def test_a_long_non_numeric_value_is_shown_shortened() -> None:
    message = refusal(check_array, ["a"] * 10_000, "x")
    assert "`x` must be a numeric array, got" in message
    assert len(message) < 300


@pytest.mark.parametrize(
    ("value", "shape", "note", "words"),
    [
        ([0.0, 0.0], (3,), "", "`x` must have shape (3,), got shape (2,)"),
        ([[0.0, 0.0, 0.0]], (3,), "", "`x` must have shape (3,), got shape (1, 3)"),
        (np.zeros((2, 2)), (2, 3), "for 2 names", "`x` must have shape (2, 3) for 2 names, got "),
        (np.zeros((4, 2)), ("G", 3), "", "`x` must have shape (G, 3), got shape (4, 2)"),
        (np.zeros(7), ("T", "A"), "", "`x` must have shape (T, A), got shape (7,)"),
        (1.0, ("n",), "", "`x` must have shape (n,), got shape ()"),
    ],
    ids=["short", "2d-for-1d", "note", "named-and-fixed", "1d-for-2d", "scalar"],
)
def test_a_wrong_shape_is_refused_naming_both_shapes(value, shape, note, words) -> None:
    assert words in refusal(check_array, value, "x", shape=shape, shape_note=note)


def test_nonempty_needs_an_entry_along_the_first_axis() -> None:
    message = refusal(check_array, np.zeros((0, 7)), "actions", shape=("T", "A"), nonempty=True)
    assert "`actions` must be a non-empty (T, A) array, got shape (0, 7)" in message
    assert "non-empty array, got shape ()" in refusal(check_array, 1.0, "x", nonempty=True)
    one_row = check_array(np.zeros((1, 7)), "actions", shape=("T", "A"), nonempty=True)
    assert one_row.shape == (1, 7)


@pytest.mark.parametrize("bad", [NAN, INF, -INF], ids=["nan", "inf", "-inf"])
@pytest.mark.parametrize(
    ("size", "where"),
    [(3, " of [0.0, {bad}, {bad}]"), (40, " (shape (40,))")],
    ids=["few", "many"],  # the two ways the check goes: Python floats, and numpy
)
def test_nan_and_inf_are_refused_at_the_first_entry(bad: float, size: int, where: str) -> None:
    value = np.zeros(size)
    value[1] = value[-1] = bad
    message = refusal(check_array, value, "x")
    assert f"`x` must be finite (no NaN or inf), got {bad!r} at index 1" in message
    assert message.endswith(where.format(bad=repr(bad)))


def test_a_non_finite_entry_of_a_matrix_is_named_by_its_row_and_column() -> None:
    value = np.zeros((5, 3))
    value[3, 2] = NAN
    assert "got nan at index (3, 2)" in refusal(check_array, value, "positions", shape=(5, 3))


def test_none_reads_as_nan_so_finite_refuses_it() -> None:
    assert "got nan at index 1" in refusal(check_array, [1.0, None, 3.0], "x")


def test_finite_false_lets_nan_and_inf_through() -> None:
    arr = check_array([NAN, INF, 1.0], "x", finite=False)
    assert np.isnan(arr[0]) and np.isinf(arr[1])


def test_entries_within_the_bounds_pass_and_the_bounds_are_inclusive() -> None:
    check_array([0.0, 0.5, 1.0], "b", low=0.0, high=1.0)
    check_array([-5.0], "b", high=1.0)
    check_array([5.0], "b", low=0.0)


@pytest.mark.parametrize(
    ("value", "low", "high", "words"),
    [
        ([0.6, 0.6, -0.2], 0.0, 1.0, "`b` entries must be in [0, 1], got -0.2 at index 2 of "),
        ([0.0, 1.5], 0.0, 1.0, "`b` entries must be in [0, 1], got 1.5 at index 1 of [0.0, 1.5]"),
        ([0.0, -1.0], 0.0, None, "`b` entries must be >= 0, got -1.0 at index 1"),
        ([2.0], None, 1.0, "`b` entries must be <= 1, got 2.0 at index 0"),
        ([1.0 + 2e-6], 0.0, 1.0 + 1e-6, "`b` entries must be in [0, 1], got 1.000002"),
    ],
    ids=["below", "above", "low-only", "high-only", "round-off-bound-shown-rounded"],
)
def test_an_entry_beyond_the_bounds_is_refused_naming_it(value, low, high, words) -> None:
    assert words in refusal(check_array, value, "b", low=low, high=high)


def test_nan_is_not_compared_with_the_bounds_but_the_other_entries_are() -> None:
    check_array([NAN, 0.5], "b", finite=False, low=0.0, high=1.0)
    message = refusal(check_array, [NAN, -1.0], "b", finite=False, low=0.0)
    assert "got -1.0 at index 1" in message


def test_the_first_failing_check_is_the_one_reported() -> None:
    # Wrong shape and NaN: the shape is checked first.
    assert "must have shape (3,)" in refusal(check_array, [NAN, 0.0], "x", shape=(3,))
    # NaN and out of bounds: finiteness first.
    assert "must be finite" in refusal(check_array, [NAN, -1.0], "x", low=0.0)


# -------------------------------------------------------------------------- check_belief
@pytest.mark.parametrize(
    "value",
    [[1.0], [0.25, 0.75], [0.0, 1.0, 0.0], [0.5, 0.5 + BELIEF_TOLERANCE / 2]],
    ids=["one-goal", "two", "a-zero", "within-tolerance"],
)
def test_probability_vectors_pass_unchanged(value) -> None:
    b = check_belief(value, "belief")
    assert b.tolist() == value  # not normalised


def test_a_belief_of_the_goals_size_passes_and_copies_when_asked() -> None:
    value = np.array([0.5, 0.5])
    assert check_belief(value, "belief", size=2) is value
    assert check_belief(value, "belief", size=2, copy=True) is not value


@pytest.mark.parametrize(
    ("value", "words"),
    [
        ([0.5, 0.4], "`belief` must be a probability vector (non-negative, summing to 1 within"),
        ([0.5, 0.4], "got a sum of 0.9 for [0.5, 0.4]"),
        ([0.5, 0.6], "got a sum of 1.1 for [0.5, 0.6]"),
        ([1.5, -0.5], "`belief` must be a probability vector"),
        ([1.5, -0.5], "got -0.5 at index 1 of [1.5, -0.5]"),
        ([], "`belief` must be a non-empty (G,) array, got shape (0,)"),
        ([[0.5, 0.5]], "`belief` must have shape (G,), got shape (1, 2)"),
        ([0.5, NAN], "`belief` must be finite (no NaN or inf), got nan at index 1"),
        (["a"], "`belief` must be a numeric array of shape (G,)"),
    ],
    ids=[
        "sum-low",
        "sum-shown",
        "sum-high",
        "negative",
        "negative-named",
        "empty",
        "2d",
        "nan",
        "text",
    ],
)
def test_what_is_no_probability_vector_is_refused_saying_why(value, words) -> None:
    assert words in refusal(check_belief, value, "belief")


def test_the_tolerance_is_how_far_from_one_the_sum_may_be() -> None:
    check_belief([0.5, 0.4], "belief", tolerance=0.2)
    assert "within 0.05" in refusal(check_belief, [0.5, 0.4], "belief", tolerance=0.05)


def test_a_size_fixes_the_number_of_entries() -> None:
    message = refusal(check_belief, [0.5, 0.5], "prior", size=3, shape_note="for 3 goals")
    assert "`prior` must have shape (3,) for 3 goals, got shape (2,)" in message


def test_unnormalised_weights_need_only_a_positive_sum() -> None:
    assert check_belief([2.0, 3.0], "prior", normalised=False).tolist() == [2.0, 3.0]
    assert check_belief([0.0, 1e-300], "prior", normalised=False)[1] == 1e-300
    message = refusal(check_belief, [0.0, 0.0], "prior", normalised=False)
    assert "`prior` must be non-negative with a positive sum, got a sum of 0.0" in message
    message = refusal(check_belief, [1.0, -0.5], "prior", normalised=False)
    assert re.search(r"non-negative with a positive sum, got -0\.5 at index 1", message)


@pytest.mark.parametrize(
    ("value", "kwargs", "words"),
    [
        (0, {}, "`n` must be an integer of at least 1, got 0"),
        (True, {}, "`n` must be an integer of at least 1, got True"),
        (2.0, {}, "`n` must be an integer of at least 1, got 2.0"),
        (11, {"hi": 10}, "`n` must be an integer in [1, 10], got 11"),
        (None, {}, "`n` must be an integer of at least 1, got None"),
        (-3, {"none_ok": True}, "`n` must be an integer of at least 1 or None, got -3"),
    ],
)
def test_check_int_names_the_field_the_range_and_the_value(value, kwargs, words) -> None:

    with pytest.raises(InvalidConfig) as err:
        check_int("n", value, 1, **kwargs)
    assert str(err.value) == words


def test_check_int_gives_a_plain_int_or_none() -> None:

    assert check_int("n", np.int64(7), 1, 10) == 7 and type(check_int("n", np.int64(7), 1)) is int
    assert check_int("n", None, 1, none_ok=True) is None
