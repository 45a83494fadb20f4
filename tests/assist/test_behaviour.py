"""The behaviour issue #2 asks of the core, each as a test that could fail."""

from __future__ import annotations

import numpy as np
import pytest

from robosuite_sa.assist import AssistConfig, AssistStep, GoalSet, SharedAutonomy

K = AssistConfig.paper().k
# Goals A and B 0.20 m apart, both about 0.41 m from the start.
A = np.array([0.40, 0.10, 0.0])
B = np.array([0.40, -0.10, 0.0])
GOALS = GoalSet(["A", "B"], [A, B])
START = np.zeros(3)


def unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v)


def make(mode: str, prior=None, preset: str = "paper", **kw) -> SharedAutonomy:
    sa = SharedAutonomy(AssistConfig.preset(preset, mode, **kw))
    sa.reset(GOALS, prior)
    return sa


def test_consistent_input_toward_a_is_inferred_within_40_steps() -> None:
    sa = make("learning")
    s = START.copy()
    trace = []
    for _ in range(40):
        out = sa.step(s, unit(A - s))
        s = s + K * out.blended_action  # the controller moves by k per unit action
        trace.append(out.belief[0])
    assert max(trace) >= 0.9, f"b(A) only reached {max(trace):.3f} in 40 steps"
    assert trace[-1] >= 0.9  # and it stays there


@pytest.mark.parametrize("prior", [None, [0.7, 0.3]], ids=["uniform", "favours-A"])
@pytest.mark.parametrize("mode", ["learning", "communication"])
def test_zero_input_changes_nothing_without_belief_weighted_effort(mode, prior) -> None:
    sa = make(mode, prior)
    before = sa.belief
    for _ in range(20):
        sa.step(START, np.zeros(3))
    np.testing.assert_allclose(sa.belief, before, atol=1e-9)


def test_letting_go_raises_the_shown_goal_monotonically_in_aligned_mode() -> None:
    cfg = AssistConfig.paper("aligned")
    sa = make("aligned", [0.6, 0.4])
    trace = [sa.belief[0]]
    for _ in range(20):
        trace.append(sa.step(START, np.zeros(3)).belief[0])
    trace = np.array(trace)
    rising = np.diff(trace)
    # Strictly rising until it reaches the clip, then held there.
    assert np.all((rising > 0) | np.isclose(trace[1:], cfg.max_belief)), trace
    assert trace[-1] > 0.9
    assert trace.max() <= cfg.max_belief + 1e-12


def test_letting_go_is_uninformative_without_the_normaliser() -> None:
    sa = make("aligned", [0.6, 0.4], normalizer="none")
    for _ in range(20):
        sa.step(START, np.zeros(3))
    np.testing.assert_allclose(sa.belief, [0.6, 0.4], atol=1e-9)


def steps_until_b_exceeds_half(
    mode: str, normalizer: str, right: np.ndarray, aligned_model: str = "release"
) -> int:
    """Steps of a full push toward ``right`` until it leads, from b = 0.8 on A."""
    sa = SharedAutonomy(
        AssistConfig.paper(mode, normalizer=normalizer, aligned_model=aligned_model)
    )
    sa.reset(GoalSet(["A", "right"], [A, right]), [0.8, 0.2])
    s = START.copy()
    for step in range(1, 500):
        a_h = unit(right - s)
        out = sa.step(s, a_h)
        s = s + K * a_h
        if out.belief[1] > 0.5:
            return step
    raise AssertionError(f"{mode}/{normalizer}: b(right) never exceeded 0.5")


#: Seen from START, 115 degrees from A: every push toward it points away from A.
BEHIND = np.array([-0.25, -0.35, 0.0])


@pytest.mark.parametrize("normalizer", ["exact", "none"])
def test_a_push_away_from_the_leader_is_heard_sooner_in_aligned_mode(normalizer) -> None:
    # Pushing against the goal the robot shows is a rebuttal: the more the robot believes in
    # it, the more a push away from it counts against it.
    aligned = steps_until_b_exceeds_half("aligned", normalizer, BEHIND)
    learning = steps_until_b_exceeds_half("learning", normalizer, BEHIND)
    assert aligned < learning, (aligned, learning)


@pytest.mark.parametrize("normalizer", ["exact", "none"])
def test_a_push_toward_a_goal_near_the_leader_is_a_rebuttal_in_aligned_mode(normalizer) -> None:
    # B is 28 degrees from A: a push toward B still has a component toward A, but B explains
    # it better, so with A shown at 0.8 it is a rebuttal of A (issue 33), heard in at most
    # half the steps learning needs; read as before issue 33 (only the part pointing away
    # from A), it rebutted nothing and was heard as in learning.
    aligned = steps_until_b_exceeds_half("aligned", normalizer, B)
    learning = steps_until_b_exceeds_half("learning", normalizer, B)
    away = steps_until_b_exceeds_half("aligned", normalizer, B, aligned_model="away")
    assert 2 * aligned <= learning, (aligned, learning)
    assert away == learning, (away, learning)


def test_the_rebuttal_gain_scales_how_fast_a_correction_is_heard() -> None:
    # gain 0: a push is read as learning reads it; a larger gain hears a correction sooner.
    def steps(gain: float, mode: str = "aligned") -> int:
        sa = SharedAutonomy(AssistConfig.paper(mode, rebuttal_gain=gain))
        sa.reset(GoalSet(["A", "B"], [A, B]), [0.8, 0.2])
        for n in range(1, 500):
            if sa.step(START, unit(B - START)).belief[1] > 0.5:
                return n
        raise AssertionError(f"gain {gain}: B never led")

    assert steps(0.0) == steps(1.0, "learning")
    assert steps(4.0) < steps(1.0) < steps(0.25) < steps(0.0)


def engage(sa: SharedAutonomy) -> None:
    """The operator's first input: a push up, off the goals' plane, which favours neither
    (the robot waits for a first input before it assists, AssistConfig.wait_for_input)."""
    before = sa.belief
    sa.step(START, np.array([0.0, 0.0, 0.5]))
    np.testing.assert_allclose(sa.belief, before, atol=1e-12)
    assert not sa.waiting


def test_alpha_rises_to_max_and_falls_to_min_within_bounds() -> None:
    cfg = AssistConfig.paper("aligned")
    sa = make("aligned")
    engage(sa)
    alphas = [sa.step(START, np.zeros(3)).alpha for _ in range(40)]
    assert alphas[-1] == pytest.approx(cfg.alpha_max)
    assert np.all(np.diff(alphas) >= 0)
    alphas += [sa.step(START, unit(A)).alpha for _ in range(40)]
    assert alphas[-1] == pytest.approx(cfg.alpha_min)
    assert min(alphas) >= cfg.alpha_min - 1e-12
    assert max(alphas) <= cfg.alpha_max + 1e-12


def test_reference_gate_holds_alpha_while_the_top_two_are_close() -> None:
    # The gate alone: without the wait for a first input (AssistConfig.wait_for_input).
    sa = make("learning", [0.55, 0.45], preset="reference", wait_for_input=False)
    # Zero input in learning mode leaves the belief at 0.55/0.45: margin 0.10 < 0.15.
    alphas = [sa.step(START, np.zeros(3)).alpha for _ in range(20)]
    assert alphas == [0.25] * 20
    # Once the margin exceeds 0.15 the schedule moves from its start value, 0.4.
    sa = make("learning", [0.7, 0.3], preset="reference", wait_for_input=False)
    alphas = [sa.step(START, np.zeros(3)).alpha for _ in range(30)]
    assert alphas[0] == pytest.approx(0.43)
    assert alphas[-1] == pytest.approx(1.0)


def push_toward_a(preset: str, steps: int = 25) -> list[tuple[np.ndarray, AssistStep]]:
    """``(s, step)`` of a steady full push toward A in `communication`, the arm following the
    blend (25 steps of at most k stop short of A)."""
    sa = make("communication", preset=preset)
    s, trace = START.copy(), []
    for _ in range(steps):
        out = sa.step(s, unit(A - s))
        trace.append((s, out))
        s = s + K * out.blended_action
    return trace


def test_the_reference_preset_caps_the_belief_floors_alpha_and_heads_for_the_leader() -> None:
    # The reference code's constants, each deciding what a steady push toward A does (the
    # gate's 0.15 and 0.25, the 0.4 start and the +0.03 step: the test above).
    trace = push_toward_a("reference")
    beliefs = [out.belief[0] for _, out in trace]
    # The belief in A is clipped at 0.95 and stays there; the paper's goes on to 0.99.
    assert max(beliefs) == pytest.approx(0.95) and beliefs[-1] == pytest.approx(0.95)
    assert max(out.belief[0] for _, out in push_toward_a("paper")) > 0.98
    # The robot heads for the most likely goal, however unsure: straight at A from the start.
    for s, out in trace:
        np.testing.assert_allclose(unit(out.robot_action), unit(A - s), atol=1e-9)
    # While the top two are within 0.15 the gate holds alpha at 0.25; once it opens, pushing
    # along with the robot takes alpha from 0.4 down by 0.04 a step to its floor, 0.3.
    gated = [abs(out.belief[0] - out.belief[1]) < 0.15 for _, out in trace]
    alphas = [out.alpha for _, out in trace]
    opened = gated.index(False)
    assert opened > 0 and not any(gated[opened:])
    assert alphas[:opened] == pytest.approx([0.25] * opened)
    assert alphas[opened:] == pytest.approx([0.36, 0.32] + [0.30] * (len(trace) - opened - 2))
    # In teleop the preset does not assist: a push up (where no goal is) stays the push.
    up = np.array([0.0, 0.0, 0.5])
    np.testing.assert_array_equal(
        make("teleop", preset="reference").step(START, up).blended_action, up
    )


def test_teleop_mode_passes_the_operator_through() -> None:
    sa = make("teleop")
    a_h = np.array([0.3, -0.2, 0.9])
    out = sa.step(START, a_h)
    np.testing.assert_array_equal(out.blended_action, a_h)
    assert out.alpha == 0.0


def test_blend_uses_the_updated_belief_and_alpha() -> None:
    cfg = AssistConfig.paper("aligned")
    sa = make("aligned")
    a_h = np.array([0.5, 0.5, 0.0])
    out = sa.step(START, a_h)
    expected_r = cfg.gain * (out.belief @ (GOALS.positions - START)) / cfg.k
    expected_r = expected_r / max(1.0, np.linalg.norm(expected_r))  # limited by its norm
    np.testing.assert_allclose(out.robot_action, expected_r)
    np.testing.assert_allclose(
        out.blended_action, (1 - out.alpha) * a_h + out.alpha * out.robot_action
    )


def test_argmax_target_heads_for_the_most_likely_goal() -> None:
    sa = make("aligned", [0.3, 0.7], target="argmax")
    out = sa.step(START, np.zeros(3))
    direction = unit(out.robot_action)
    np.testing.assert_allclose(direction, unit(B - START), atol=1e-9)


def test_new_goal_names_restart_the_belief_same_names_keep_it() -> None:
    sa = make("learning")
    for _ in range(10):
        sa.step(START, unit(A))
    favoured = sa.belief
    assert favoured[0] > 0.6
    moved = GoalSet(["A", "B"], [A + 0.01, B])
    assert sa.set_goals(moved) is False
    np.testing.assert_array_equal(sa.belief, favoured)
    new = GoalSet(["plate", "mug", "base"], [[0.5, 0, 0], [0.5, 0.2, 0], [0.3, 0, 0]])
    assert sa.set_goals(new) is True
    np.testing.assert_allclose(sa.belief, np.full(3, 1 / 3))
    # A new phase: the robot waits for the operator's first input again.
    assert sa.alpha == 0.0 and sa.waiting


def test_with_the_literal_rule_a_new_phase_restarts_alpha_from_its_start() -> None:
    sa = make("learning", wait_for_input=False)
    for _ in range(10):
        sa.step(START, np.zeros(3))
    assert sa.alpha > AssistConfig.paper().alpha_start
    assert sa.set_goals(GoalSet(["plate", "mug"], [[0.5, 0, 0], [0.5, 0.2, 0]])) is True
    assert sa.alpha == AssistConfig.paper().alpha_start and not sa.waiting


def test_single_goal_is_certain() -> None:
    sa = SharedAutonomy(AssistConfig.paper("aligned"))
    sa.reset(GoalSet(["only"], [A]))
    out = sa.step(START, unit(B))
    np.testing.assert_array_equal(out.belief, [1.0])
    assert out.most_likely_goal == "only"
