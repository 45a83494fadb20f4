"""What one step tells the robot (docs/design.md, "What a step tells the robot").

Issue 18: no push along with a goal ever lowers that goal's belief, in any mode; issue 33: no
push lowers the goal that explains it best, whatever the geometry. Issue 25:
letting go changes nothing where the belief is not shown and read (`teleop`, `learning`,
`communication`) and raises the displayed leader in `aligned`; and the robot waits for the
operator's first input before it assists.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from robosuite_sa.assist import MODES, AssistConfig, GoalSet, SharedAutonomy, model

PRESETS = ("paper", "reference")
MIN_ANGLE = math.radians(5.0)


def unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v)


unit_vectors = arrays(np.float64, (3,), elements=st.floats(-1.0, 1.0)).filter(
    lambda v: np.linalg.norm(v) > 0.1
)


@st.composite
def beliefs(draw, g: int) -> np.ndarray:
    raw = draw(arrays(np.float64, (g,), elements=st.floats(1e-3, 1.0)))
    return raw / raw.sum()


@st.composite
def pushes_along_one_goal(draw):
    """A push with a positive component toward goal 0 and none toward any other goal, 2-9
    goals at least 5 degrees apart as seen from the end effector, 3 cm to 1 m away."""
    g = draw(st.integers(2, 9))
    s = draw(arrays(np.float64, (3,), elements=st.floats(-0.5, 0.5)))
    push = unit(draw(unit_vectors))
    dirs = [unit(draw(unit_vectors)) for _ in range(g)]
    along = float(dirs[0] @ push)
    assume(along > 1e-3)
    for j in range(1, g):  # mirror any other goal onto the far side of the push
        dot = float(dirs[j] @ push)
        if dot > 0.0:
            dirs[j] = dirs[j] - 2.0 * dot * push
    d = np.stack(dirs)
    cos = np.clip(d @ d.T, -1.0, 1.0)
    np.fill_diagonal(cos, -1.0)
    assume(float(cos.max()) < math.cos(MIN_ANGLE))
    distances = np.array([draw(st.floats(0.03, 1.0)) for _ in range(g)])
    goals = s + d * distances[:, None]
    size = draw(st.floats(0.05, 1.0))
    return s, goals, push * size, draw(beliefs(g))


@settings(max_examples=150, deadline=None)
@given(pushes_along_one_goal(), st.sampled_from(MODES), st.sampled_from(PRESETS))
def test_a_push_along_with_a_goal_never_lowers_it(case, mode, preset) -> None:
    s, goals, a_h, prior = case
    cfg = AssistConfig.preset(preset, mode)
    # The paper's cost is the change of distance: a push sideways past a goal within half a
    # step of it moves away from it, whatever its component; the property is about pushes
    # that bring the end effector closer (all of them, for a goal beyond k / (2 cos)).
    assume(np.linalg.norm(goals[0] - (s + cfg.k * a_h)) < np.linalg.norm(goals[0] - s))
    # A push: an input below the threshold is letting go, read otherwise (a size drawn at the
    # threshold itself can land a rounding error below it: 0.05 * a unit vector).
    assume(np.linalg.norm(a_h) >= cfg.input_threshold)
    sa = SharedAutonomy(cfg)
    sa.reset(GoalSet([f"g{i}" for i in range(len(goals))], goals), prior)
    before = sa.belief[0]
    after = sa.step(s, a_h).belief[0]
    assert after >= before - 1e-12, (before, after)


@st.composite
def pushes_any_way(draw):
    """2-9 goals anywhere 3 cm to 1 m from the end effector, any push, any belief."""
    g = draw(st.integers(2, 9))
    s = draw(arrays(np.float64, (3,), elements=st.floats(-0.5, 0.5)))
    dirs = np.stack([unit(draw(unit_vectors)) for _ in range(g)])
    distances = np.array([draw(st.floats(0.03, 1.0)) for _ in range(g)])
    goals = s + dirs * distances[:, None]
    push = unit(draw(unit_vectors)) * draw(st.floats(0.05, 1.0))
    return s, goals, push, draw(beliefs(g))


@settings(max_examples=200, deadline=None)
@given(pushes_any_way(), st.sampled_from(MODES), st.sampled_from(PRESETS))
def test_no_push_lowers_the_goal_that_explains_it_best(case, mode, preset) -> None:
    # Issue 33's property: whatever the geometry, the goal whose distance a push shortens the
    # most (the paper's cost is lowest under it) never loses belief by that push, in any mode;
    # in aligned that holds with the rebuttal of goals near it too.
    s, goals, a_h, prior = case
    cfg = AssistConfig.preset(preset, mode)
    assume(np.linalg.norm(a_h) >= cfg.input_threshold)
    u = cfg.k * a_h
    progress = np.linalg.norm(goals - s, axis=1) - np.linalg.norm(goals - (s + u), axis=1)
    best = int(np.argmax(progress))
    sa = SharedAutonomy(cfg)
    sa.reset(GoalSet([f"g{i}" for i in range(len(goals))], goals), prior)
    before = sa.belief[best]
    after = sa.step(s, a_h).belief[best]
    assert after >= before - 1e-12, (before, after)


def test_the_away_reading_can_lower_the_goal_that_explains_a_push_best() -> None:
    # Why the property above is the new reading's: under issue 18's reading a push pointing
    # away from every goal rebuts each by its belief, so the best-explaining goal, shown at
    # 0.5, falls (the case Hypothesis found: two goals straight below, one below and aside).
    goals = np.array([[0.0, 0.0, -1.0], [0.0, -0.7071, -0.7071], [0.0, 0.0, -1.0]])
    push = np.full(3, 1.0 / math.sqrt(3.0))
    for reading, falls in (("away", True), ("release", False)):
        sa = SharedAutonomy(AssistConfig.paper("aligned", aligned_model=reading))
        sa.reset(GoalSet(["a", "b", "c"], goals), [0.5, 0.25, 0.25])
        after = sa.step(np.zeros(3), push).belief[0]
        assert (after < 0.5) == falls, (reading, after)


def test_the_old_reading_of_a_push_fails_the_property() -> None:
    # Issue 18's defect, rebuilt from the public functions: the belief-weighted effort b_i |u|
    # with learning's normaliser lowers a 0.8 leader under a push straight at it (a second
    # goal 40 degrees away); the model's reading raises it.
    cfg = AssistConfig.paper("aligned")
    second = np.array([math.cos(math.radians(40)), math.sin(math.radians(40)), 0.0])
    goals = np.array([[0.4, 0.0, 0.0], 0.4 * second])
    off = model.goal_offsets(np.zeros(3), goals)
    u, prior = np.array([0.8 * cfg.k, 0.0, 0.0]), np.array([0.8, 0.2])
    old = model.log_likelihood(off, u, prior, cfg.beta, cfg.k, normalizer_weight=np.ones(2))
    assert model.update_belief(prior, old, cfg.max_belief)[0] < 0.8
    sa = SharedAutonomy(cfg)
    sa.reset(GoalSet(["a", "b"], goals), prior)
    assert sa.step(np.zeros(3), np.array([0.8, 0.0, 0.0])).belief[0] > 0.8


@st.composite
def idle_walks(draw):
    """Goal sets, a belief, and a walk of the arm with the stick below the input threshold."""
    g = draw(st.integers(2, 9))
    goals = draw(arrays(np.float64, (g, 3), elements=st.floats(-0.8, 0.8)))
    prior = draw(beliefs(g))
    positions = draw(
        st.lists(arrays(np.float64, (3,), elements=st.floats(-0.8, 0.8)), min_size=1, max_size=6)
    )
    if draw(st.booleans()):
        positions[0] = goals[draw(st.integers(0, g - 1))].copy()  # on a goal
    stick = [
        unit(draw(unit_vectors)) * draw(st.floats(0.0, 0.0499)) for _ in range(len(positions))
    ]
    return goals, prior, positions, stick


@settings(max_examples=100, deadline=None)
@given(
    idle_walks(),
    st.sampled_from(["teleop", "learning", "communication"]),
    st.sampled_from(PRESETS),
)
def test_letting_go_never_changes_the_belief_where_it_is_not_shown(case, mode, preset) -> None:
    goals, prior, positions, stick = case
    sa = SharedAutonomy(AssistConfig.preset(preset, mode))
    sa.reset(GoalSet([f"g{i}" for i in range(len(goals))], goals), prior)
    before = sa.belief
    for s, a_h in zip(positions, stick, strict=True):
        np.testing.assert_array_equal(sa.step(s, a_h).belief, before)


@settings(max_examples=100, deadline=None)
@given(idle_walks(), st.sampled_from(PRESETS))
def test_letting_go_raises_the_displayed_leader_in_aligned(case, preset) -> None:
    goals, prior, positions, stick = case
    cfg = AssistConfig.preset(preset, "aligned")
    sa = SharedAutonomy(cfg)
    sa.reset(GoalSet([f"g{i}" for i in range(len(goals))], goals), prior)
    for s, a_h in zip(positions, stick, strict=True):
        before = sa.belief
        top = int(np.argmax(before))
        assume(before[top] - np.partition(before, -2)[-2] > 1e-9)  # a leader to show
        after = sa.step(s, a_h).belief
        assert int(np.argmax(after)) == top
        if before[top] < cfg.max_belief - 1e-12:
            assert after[top] > before[top], (before, after)
        else:
            assert after[top] == pytest.approx(cfg.max_belief)


# --------------------------------------------------------------------- no assistance before intent

GOALS = GoalSet(["a", "b", "c"], [[0.4, 0.1, 0.0], [0.4, -0.1, 0.0], [0.2, 0.3, 0.1]])


@pytest.mark.parametrize("preset", PRESETS)
@pytest.mark.parametrize("mode", ["learning", "communication", "aligned"])
def test_the_robot_adds_nothing_before_the_first_input(mode, preset) -> None:
    cfg = AssistConfig.preset(preset, mode)
    sa = SharedAutonomy(cfg)
    sa.reset(GOALS)
    prior = sa.belief
    s = np.array([0.0, 0.0, 0.1])
    for _ in range(400):  # 20 s with nobody touching the stick
        out = sa.step(s, np.zeros(3))
        assert out.waiting and out.alpha == 0.0
        np.testing.assert_array_equal(out.blended_action, np.zeros(3))
        s = s + cfg.k * out.blended_action
    np.testing.assert_array_equal(sa.belief, prior)
    # The first push ends the wait; from then on the arbitration runs as it does for a
    # robot that never waited and is pushed at its first step.
    literal = SharedAutonomy(cfg.replace(wait_for_input=False))
    literal.reset(GOALS)
    for a_h in [np.array([0.5, 0.0, 0.0])] + [np.zeros(3)] * 5:
        out, ref = sa.step(s, a_h), literal.step(s, a_h)
        assert not out.waiting and out.alpha == ref.alpha > 0.0
        np.testing.assert_array_equal(out.belief, ref.belief)
        np.testing.assert_array_equal(out.blended_action, ref.blended_action)
    # A new phase: it waits again.
    sa.set_goals(GoalSet(["plate", "mug"], [[0.5, 0.0, 0.0], [0.5, 0.2, 0.0]]))
    assert sa.waiting and sa.step(s, np.zeros(3)).alpha == 0.0


def test_below_the_input_threshold_is_not_a_first_input() -> None:
    sa = SharedAutonomy(AssistConfig.paper("aligned"))
    sa.reset(GOALS)
    for _ in range(10):
        assert sa.step(np.zeros(3), np.array([0.03, 0.02, 0.0])).waiting
    assert not sa.step(np.zeros(3), np.array([0.05, 0.0, 0.0])).waiting


def test_the_literal_rule_sets_off_without_an_input() -> None:
    # What the switch keeps selectable: the paper's rule raises alpha from the first step.
    sa = SharedAutonomy(AssistConfig.paper("learning", wait_for_input=False))
    sa.reset(GOALS)
    outs = [sa.step(np.zeros(3), np.zeros(3)) for _ in range(20)]
    assert not outs[0].waiting and outs[-1].alpha == pytest.approx(1.0)
    assert np.linalg.norm(outs[-1].blended_action) > 0.1  # the robot drives off by itself


def test_teleop_never_waits() -> None:
    sa = SharedAutonomy(AssistConfig.paper("teleop"))
    sa.reset(GOALS)
    assert not sa.waiting and not sa.step(np.zeros(3), np.zeros(3)).waiting


@pytest.mark.parametrize("value", [1, "yes", None])
def test_wait_for_input_must_be_a_bool(value) -> None:
    from robosuite_sa.errors import InvalidConfig

    with pytest.raises(InvalidConfig, match="wait_for_input"):
        AssistConfig.paper("aligned", wait_for_input=value)
