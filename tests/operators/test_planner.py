"""The operator's plan through the oracle's hooks, on a hand-set stand-in for the env."""

from __future__ import annotations

import numpy as np
import pytest

from robosuite_sa.assist.goals import GoalSet
from robosuite_sa.envs.oracle import Oracle
from robosuite_sa.operators.planner import OperatorPlanner, OperatorThresholds

TABLE_Z = 0.8


class StandIn:
    """The env API the planner reads, each value set by the test."""

    def __init__(self, phase: str, goal: list[float], eef: list[float]) -> None:
        self.task_phase = phase
        self.intended_goal = "item"
        self.goal = np.array(goal)
        self.eef = np.array(eef)
        self.table_offset = np.array([0.0, 0.0, TABLE_Z])
        self.action_dim = 7
        self.target: str | None = None
        self.item = np.zeros(3)
        self.place = np.zeros(3)

    def eef_pos(self) -> np.ndarray:
        return self.eef.copy()

    def eef_quat(self) -> np.ndarray:
        return np.array([0.0, 0.0, 0.0, 1.0])

    def goals(self) -> GoalSet:
        return GoalSet(("item",), [self.goal])

    def grasp_point(self, name: str) -> np.ndarray:
        return self.item.copy()

    def place_surface(self, place: str) -> np.ndarray:
        return self.place.copy()


@pytest.mark.parametrize(("off", "expected"), [(0.005, "close"), (0.02, "travel")])
def test_a_person_presses_close_only_centred_over_the_grasp_point(off, expected) -> None:
    env = StandIn("reach_item", [0.0, 0.0, TABLE_Z + 0.02], [off, 0.0, TABLE_Z + 0.02])
    assert OperatorPlanner(env).accept_mode("close") == expected


@pytest.mark.parametrize(("off", "expected"), [(0.005, "release"), (0.03, None)])
def test_a_person_presses_open_only_with_the_item_over_its_place(off, expected) -> None:
    env = StandIn("carry_to_target", [0.0, 0.0, TABLE_Z], [off, 0.0, TABLE_Z + 0.1])
    env.target, env.item = "item", np.array([off, 0.0, TABLE_Z + 0.05])
    assert OperatorPlanner(env).accept_mode("release") == expected


def test_a_switch_the_hook_holds_back_leaves_the_plan_where_it_was() -> None:
    # The gripper hovers right above the goal: the oracle goes on to descend at once.
    env = StandIn("reach", [0.0, 0.0, TABLE_Z], [0.0, 0.0, TABLE_Z + 0.08])

    class NoDescent(Oracle):
        def accept_mode(self, mode: str) -> str | None:
            return None if mode == "descend" else mode

    oracle, held = Oracle(env), NoDescent(env)
    for _ in range(3):
        oracle.plan()
        waypoint, _ = held.plan()
    assert oracle.mode == "descend"
    assert held.mode == "travel"
    np.testing.assert_allclose(waypoint, [0.0, 0.0, TABLE_Z + 0.08])  # still the hover point


@pytest.mark.parametrize("stuck_steps", [12, 20])
def test_a_descent_that_makes_no_headway_closes_after_stuck_steps(stuck_steps: int) -> None:
    # 2 cm above a flat item's grasp point, the gripper jitters (too fast to count as
    # stalled) without coming nearer: a person closes there; the oracle, descending from the
    # same height, keeps pressing down.
    env = StandIn("reach_item", [0.0, 0.0, TABLE_Z + 0.01], [0.0, 0.0, TABLE_Z + 0.03])
    planner = OperatorPlanner(env, thresholds=OperatorThresholds(stuck_steps=stuck_steps))
    oracle = Oracle(env, hover=0.02)
    closed_at = None
    for step in range(1, 40):
        env.eef[0] = 0.001 * (step % 2)
        oracle.plan()
        planner.plan()
        if planner.mode == "close":
            closed_at = step
            break
    assert closed_at == stuck_steps
    assert oracle.mode == "descend"
