"""Every single arm that can do the tasks does: default grippers, the Sawyer fix, refusals.

The oracle on all 6 robots x 4 tasks costs about a minute of CPU, beyond this suite's
budget; the runs here are the cases that failed before (each robot's weak spot, plus IIWA's
hardest task) and ``benchmarks/bench_robots.py`` runs all of them (Panda's are in
test_env_oracle.py).
"""

from __future__ import annotations

import logging

import numpy as np
import pytest

from robosuite_sa.envs import RECOMMENDED_GRIPPERS
from robosuite_sa.errors import InvalidConfig

from ._helpers import distinct, make_env, run_oracle_trace

pytestmark = pytest.mark.sim

ORACLE_CASES = [
    # robosuite's Robotiq85 (1.5.2's default) stalls about 6 cm open (its finger links collide
    # with its knuckles), too wide for 4-5 cm items: the Robotiq140 by default
    pytest.param("UR5e", "Seasoning", {"target": "pepper"}, id="ur5e-seasoning"),
    pytest.param("Kinova3", "Drink", {}, id="kinova3-drink"),  # the Robotiq140 dropped the can
    # the Sawyer's first link rubbed on its base: it stalled reaching to its right
    pytest.param("Sawyer", "Drink", {}, id="sawyer-drink"),
    pytest.param("Sawyer", "ReachCube", {"layout": 2}, id="sawyer-reachcube"),
    pytest.param("IIWA", "Utensil", {"target": "fork"}, id="iiwa-utensil"),
    # Jaco's three-finger gripper never grasped the can: the Panda gripper by default
    pytest.param("Jaco", "Drink", {}, id="jaco-drink"),
]


@pytest.mark.parametrize(("robot", "task", "options"), ORACLE_CASES)
def test_the_oracle_completes_the_task(robot: str, task: str, options: dict) -> None:
    env = make_env(task, robots=robot, seed=7, **options)
    # The gripper each robot gets by default (UR5e: the Robotiq140, whose Seasoning run here
    # is also test_env_tasks' old "oracle completes Seasoning on UR5e with the Robotiq140").
    gripper = type(env.robots[0].gripper["right"]).__name__
    assert gripper == RECOMMENDED_GRIPPERS.get(robot, gripper), (robot, gripper)
    trace = run_oracle_trace(env)
    env.close()
    assert trace.success[-1], f"{robot} {task}: phases {distinct(trace.phases)}"
    assert distinct(trace.phases) == list(env.PHASES)


def test_a_default_gripper_is_replaced_with_one_log_line_and_an_explicit_one_wins(
    caplog: pytest.LogCaptureFixture,
) -> None:
    with caplog.at_level(logging.INFO, logger="robosuite_sa.envs.robots"):
        env = make_env("ReachCube", robots="UR5e")
    lines = [r.getMessage() for r in caplog.records if r.name == "robosuite_sa.envs.robots"]
    assert len(lines) == 1 and "UR5e gets the Robotiq140Gripper" in lines[0]
    assert type(env.robots[0].gripper["right"]).__name__ == "Robotiq140Gripper"
    env.close()
    caplog.clear()
    with caplog.at_level(logging.INFO, logger="robosuite_sa.envs.robots"):
        env = make_env("ReachCube", robots="UR5e", gripper_types="Robotiq85Gripper")
    assert type(env.robots[0].gripper["right"]).__name__ == "Robotiq85Gripper"
    assert not [r for r in caplog.records if r.name == "robosuite_sa.envs.robots"]
    env.close()


@pytest.mark.parametrize(
    ("robots", "message"),
    [
        pytest.param(
            ["Panda", "Panda"], r"one single-arm robot; got robots=\['Panda', 'Panda'\]", id="two"
        ),
        pytest.param("Baxter", "Baxter has 2 arms", id="bimanual"),
        pytest.param("GR1", "GR1 has 2 arms", id="humanoid"),
    ],
)
def test_multi_robot_and_bimanual_setups_fail_at_construction(robots, message) -> None:
    with pytest.raises(InvalidConfig, match=message) as caught:
        make_env("Seasoning", robots=robots)
    assert "Panda" in str(caught.value) and "Sawyer" in str(caught.value)  # what is allowed


def test_xarm7_gets_a_gripper_whose_grasps_the_kitchen_tasks_can_tell() -> None:
    # XArm7's own gripper names finger-pad geoms its model lacks: a kitchen task cannot tell
    # a grasp from it, and could not be built (its oracle runs are in bench_robots.py).
    env = make_env("Seasoning", robots="XArm7")
    try:
        env.step(np.zeros(env.action_dim))  # the step checks for a grasp
        assert env.task_phase == "reach_item"
    finally:
        env.close()
