"""Issue 11's properties of the core: no lock-in, the arbitration yields, the robot's speed.

- **No lock-in**: from a belief of 0.99 on a wrong goal, a constant push of 0.3 toward the
  right one makes it the most likely within :data:`N_LOCK_IN` steps (the arm following the
  blended command) in every mode and preset, and within :data:`N_LOCK_IN_STILL` steps with
  the arm held still.
- **Yield**: pushing against the robot drives alpha to 0 within :data:`N_YIELD` steps, from
  any alpha, through any floor and the confidence gate; letting go gives it back.
- **Speed**: the robot's command never exceeds the full stick, by its norm.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from robosuite_sa.assist import AssistConfig, GoalSet, SharedAutonomy, model

# Goals 0.20 m apart, 0.41 m from the start: 28 degrees apart as seen from it.
WRONG = np.array([0.40, 0.10, 0.0])
RIGHT = np.array([0.40, -0.10, 0.0])
#: Steps (at 20 Hz) within which a steady 0.3 push toward the right goal wins, the arm moving.
N_LOCK_IN = 80
#: The same with the arm held still (the angle between the goals stays 28 degrees).
N_LOCK_IN_STILL = 180
#: Steps of pushing against the robot within which alpha reaches 0 (step_yield = 0.4).
N_YIELD = 3
ASSISTED = ("learning", "communication", "aligned")
PRESETS = ("paper", "reference")


def steps_to_win(cfg: AssistConfig, goals: np.ndarray, start: np.ndarray, move: bool) -> int:
    """Steps until goal 1 leads, from b = 0.99 on goal 0, pushing 0.3 toward goal 1."""
    sa = SharedAutonomy(cfg)
    sa.reset(GoalSet(["wrong", "right"], goals), [0.99, 0.01])
    s = start.copy()
    for n in range(1, 2001):
        to_right = goals[1] - s
        out = sa.step(s, 0.3 * to_right / np.linalg.norm(to_right))
        if out.belief[1] > out.belief[0]:
            return n
        if move:
            s = s + cfg.k * out.blended_action
    return 10_000


@pytest.mark.parametrize("preset", PRESETS)
@pytest.mark.parametrize("mode", ["teleop", *ASSISTED])
@pytest.mark.parametrize("move", [True, False], ids=["arm-moves", "arm-still"])
def test_a_steady_push_toward_another_goal_wins_within_n_steps(preset, mode, move) -> None:
    cfg = AssistConfig.preset(preset, mode)
    n = steps_to_win(cfg, np.stack([WRONG, RIGHT]), np.zeros(3), move)
    assert n <= (N_LOCK_IN if move else N_LOCK_IN_STILL), n


def test_the_paper_literal_aligned_model_locks_in_and_is_kept_selectable() -> None:
    # What the release model fixes: with the belief-weighted normaliser applied to pushes,
    # a weak push toward another goal counts for the 0.99 leader, and it never loses.
    cfg = AssistConfig.paper("aligned", aligned_model="paper")
    assert steps_to_win(cfg, np.stack([WRONG, RIGHT]), np.zeros(3), move=False) == 10_000


def steps_to_correct(cfg: AssistConfig, angle_deg: float, prior: float = 0.8) -> int:
    """Issue 33's geometry: two goals 0.3 m from the arm, ``angle_deg`` apart, ``prior`` on
    the wrong one, a steady full push straight at the right one, the arm held still."""
    a = math.radians(angle_deg)
    goals = np.array([[0.3, 0.0, 0.0], [0.3 * math.cos(a), 0.3 * math.sin(a), 0.0]])
    sa = SharedAutonomy(cfg)
    sa.reset(GoalSet(["wrong", "right"], goals), [prior, 1.0 - prior])
    push = goals[1] / np.linalg.norm(goals[1])
    for n in range(1, 2001):
        b = sa.step(np.zeros(3), push).belief
        if b[1] > b[0]:
            return n
    return 10_000


@pytest.mark.parametrize("preset", PRESETS)
@pytest.mark.parametrize("angle", [10.0, 20.0, 30.0])
def test_aligned_hears_a_correction_between_close_goals_in_half_learnings_steps(preset, angle):
    aligned = steps_to_correct(AssistConfig.preset(preset, "aligned"), angle)
    learning = steps_to_correct(AssistConfig.preset(preset, "learning"), angle)
    assert 2 * aligned <= learning, (angle, aligned, learning)


@settings(max_examples=40, deadline=None)
@given(
    st.floats(0.15, 0.6),
    st.floats(0.15, 0.6),
    st.floats(math.radians(30.0), math.radians(150.0)),
    st.floats(0.0, 2 * math.pi),
    st.sampled_from(PRESETS),
)
def test_aligned_is_never_slower_than_learning_to_follow_a_push(d0, d1, angle, spin, preset):
    # Any geometry: the goals d0 and d1 m away, `angle` apart as seen from the arm.
    c, s_ = math.cos(spin), math.sin(spin)
    goals = np.array(
        [
            [d0 * c, d0 * s_, 0.0],
            [d1 * math.cos(spin + angle), d1 * math.sin(spin + angle), 0.0],
        ]
    )
    learning = steps_to_win(AssistConfig.preset(preset, "learning"), goals, np.zeros(3), False)
    aligned = steps_to_win(AssistConfig.preset(preset, "aligned"), goals, np.zeros(3), False)
    assert aligned <= learning <= 400, (aligned, learning)


def test_letting_go_still_confirms_the_leading_goal_in_aligned_mode() -> None:
    sa = SharedAutonomy(AssistConfig.paper("aligned"))
    sa.reset(GoalSet(["wrong", "right"], [WRONG, RIGHT]), [0.6, 0.4])
    beliefs = [sa.step(np.zeros(3), np.zeros(3)).belief[0] for _ in range(30)]
    assert np.all(np.diff(beliefs) >= -1e-12) and beliefs[-1] > 0.9


@pytest.mark.parametrize("preset", PRESETS)
@pytest.mark.parametrize("mode", ASSISTED)
def test_pushing_against_the_robot_drives_alpha_to_zero(preset, mode) -> None:
    sa = SharedAutonomy(AssistConfig.preset(preset, mode))
    sa.reset(GoalSet(["wrong", "right"], [WRONG, RIGHT]), [0.9, 0.1])
    s = np.zeros(3)
    sa.step(s, np.array([0.0, 0.0, 0.5]))  # a first input (up, favouring neither goal)
    for _ in range(40):  # let go: the robot takes over
        out = sa.step(s, np.zeros(3))
    assert out.alpha == pytest.approx(1.0)
    alphas = []
    for _ in range(N_YIELD):  # push straight away from where the robot pulls
        pull = out.robot_action
        out = sa.step(s, -0.5 * pull / np.linalg.norm(pull))
        alphas.append(out.alpha)
    assert alphas[-1] == 0.0, alphas
    assert np.all(np.diff(alphas) < 0)
    # It stays 0 while the push goes on, and returns only as the operator lets go.
    pull = out.robot_action
    assert sa.step(s, -0.5 * pull / np.linalg.norm(pull)).alpha == 0.0
    assert sa.step(s, np.zeros(3)).alpha > 0.0


def test_a_push_along_with_the_robot_keeps_the_floor() -> None:
    cfg = AssistConfig.reference("aligned")
    out = model.update_alpha(
        cfg.alpha_min,
        0.5,
        input_threshold=cfg.input_threshold,
        step_up=cfg.step_up,
        step_down=cfg.step_down,
        alpha_min=cfg.alpha_min,
        alpha_max=cfg.alpha_max,
        opposed=False,
        step_yield=cfg.step_yield,
    )
    assert out == pytest.approx(cfg.alpha_min)


@pytest.mark.parametrize(
    ("human", "robot", "expected"),
    [
        ([0.5, 0, 0], [-1, 0, 0], True),
        ([0.5, 0, 0], [1, 0, 0], False),
        ([0.5, 0.0, 0], [-0.1, 1.0, 0], True),  # a little against: cos < 0
        ([0.01, 0, 0], [-1, 0, 0], False),  # not a push: below the input threshold
        ([0.5, 0, 0], [0, 0, 0], False),  # nothing to oppose
    ],
    ids=["against", "along", "slightly-against", "no-push", "robot-idle"],
)
def test_opposes(human, robot, expected) -> None:
    assert model.opposes(np.array(human, float), np.array(robot, float), 0.0, 0.05) is expected


@settings(max_examples=200, deadline=None)
@given(
    st.lists(st.floats(-3.0, 3.0), min_size=3, max_size=3),
    st.lists(st.floats(-3.0, 3.0), min_size=6, max_size=6),
    st.floats(0.01, 10.0),
    st.sampled_from(["expected", "argmax"]),
)
def test_robot_command_never_exceeds_the_full_stick_by_its_norm(s, goals, gain, target) -> None:
    g = np.array(goals).reshape(2, 3)
    a = model.robot_action(
        model.goal_offsets(np.array(s), g), np.array([0.5, 0.5]), 0.0128, gain, target
    )
    assert np.linalg.norm(a) <= 1.0 + 1e-12
