"""The arm a study runs on: robosuite's Panda at its own speed, or slowed to the paper's real
arm with a robot faster than the person (``--arm paper``, docs/people.md)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from robosuite_sa.assist import AssistConfig, model
from robosuite_sa.devices.sticks import PANDA_SPEED
from robosuite_sa.errors import InvalidConfig
from robosuite_sa.fit.logs import read_log_directory
from robosuite_sa.fit.people_sim import log_arm
from robosuite_sa.operators import OperatorParams, SimulatedOperator
from robosuite_sa.operators.participant_model import stable_slow_radius
from robosuite_sa.scripts import study
from robosuite_sa.study.participant_episode import make_env
from robosuite_sa.study.runner import ARMS, Arm, build_episodes, study_preset
from robosuite_sa.wrappers import SharedAutonomyWrapper

from ..fit.test_logs import write_logs


def test_the_robot_is_limited_to_its_top_speed_and_at_one_as_ever() -> None:
    offsets = model.goal_offsets(np.zeros(3), np.array([[0.5, 0.2, 0.0], [0.4, -0.3, 0.1]]))
    belief = np.array([0.7, 0.3])
    raw = np.dot(belief, offsets.diff) * (0.5 / 0.0128)
    one = model.robot_action(offsets, belief, 0.0128, 0.5, "expected")
    np.testing.assert_array_equal(one, raw / np.linalg.norm(raw))  # bit for bit as before
    fast = model.robot_action(offsets, belief, 0.0128, 0.5, "expected", 3.3)
    assert np.linalg.norm(fast) == pytest.approx(3.3) and np.allclose(fast / 3.3, one)
    near = model.goal_offsets(np.zeros(3), np.array([[0.01, 0.0, 0.0], [0.0, 0.01, 0.0]]))
    small = model.robot_action(near, belief, 0.0128, 0.5, "expected", 3.3)
    assert np.linalg.norm(small) < 1.0  # short of the limit: the gain's action, unscaled
    with pytest.raises(InvalidConfig, match="robot_speed"):
        AssistConfig.paper("learning", robot_speed=0.0)


def test_the_paper_arm_scales_k_and_beta_together() -> None:
    """``beta k`` is what the preset calibrates: the evidence of one full push per step."""
    spec = build_episodes(study_preset("study1", participants=1, arm=Arm(0.1221)))[1]
    assert spec.arm == Arm(0.1221)  # every episode runs on the study's arm
    config = Arm(0.1221, robot_speed=3.3).config(spec.preset, spec.mode)
    base = AssistConfig.paper(spec.mode)
    assert config.k == pytest.approx(base.k * 0.1221) and config.robot_speed == 3.3
    assert config.beta * config.k == pytest.approx(base.beta * base.k)  # one push's evidence
    slow = Arm(0.1221, inference_scale=0.075).config(spec.preset, spec.mode)
    assert slow.beta * slow.k == pytest.approx(0.075 * base.beta * base.k)
    assert Arm().config(spec.preset, spec.mode) == base
    with pytest.raises(InvalidConfig, match=r"`Arm\.scale`"):
        study_preset("study1", arm=Arm(1.5))


def test_a_slower_arm_lets_a_person_keep_a_higher_gain() -> None:
    fast = stable_slow_radius(0.5, 0.04)
    slow = stable_slow_radius(0.5, 0.04, speed=PANDA_SPEED * 0.1221)
    assert slow == pytest.approx(fast * 0.1221)


@pytest.mark.sim
def test_a_full_push_moves_the_slowed_arm_at_the_paper_arms_speed() -> None:
    """Under a full push along y in teleop the end effector settles at 0.1221 of the Panda's
    0.256 m/s: the paper's real arm, 0.031 m/s per unit of stick."""
    env = make_env("ReachCube", (("layout", 0),), 200)
    speeds = {}
    for scale in (1.0, 0.1221):
        config = AssistConfig.paper("teleop", k=AssistConfig.paper().k * scale)
        wrapped = SharedAutonomyWrapper(env, config, arm_scale=scale)
        wrapped.reset()
        action = np.zeros(env.action_dim)
        action[1] = 1.0
        eef = []
        for _ in range(30):
            wrapped.step(action)
            eef.append(env.eef_pos())
        speeds[scale] = float(np.linalg.norm(eef[-1] - eef[-11])) / (10 / env.control_freq)
    assert speeds[1.0] == pytest.approx(PANDA_SPEED, rel=0.1)
    assert speeds[0.1221] == pytest.approx(0.1221 * PANDA_SPEED, rel=0.1)
    operator = SimulatedOperator(env, OperatorParams(), arm_speed=0.031)
    assert operator._min_speed == pytest.approx(0.02 * 0.031 / PANDA_SPEED)
    with pytest.raises(InvalidConfig, match="arm_scale"):
        SharedAutonomyWrapper(env, AssistConfig.paper("teleop"), arm_scale=0.0)


def test_the_arm_of_a_log_is_its_speed_and_its_robots_top_speed(tmp_path: Path) -> None:
    logs, _ = read_log_directory(write_logs(tmp_path / "logs"))
    arm = log_arm(logs)  # 0.03125 m/s per unit of stick, the robot at 0.08 m/s
    assert arm.scale == pytest.approx(0.03125 / PANDA_SPEED, abs=1e-4)
    assert arm.robot_speed == pytest.approx(0.08 / 0.03125, rel=0.01)
    assert 0.01 <= arm.inference_scale <= 3.0


def test_the_study_command_takes_the_arm_and_records_it(tmp_path: Path, capsys) -> None:
    args = study.parse_args(["study1", "--arm", "paper", "--out", str(tmp_path / "o")])
    spec = args.specs[0]
    assert spec.arm == ARMS["paper"] == Arm(0.1221, 3.321, 0.075)
    assert args.run["arm"] == "paper"
    assert study.parse_args(["study2", "--out", str(tmp_path / "p")]).specs[0].arm == Arm()
    with pytest.raises(SystemExit):
        study.parse_args(["study1", "--arm", "turbo", "--out", str(tmp_path / "q")])
    assert "unknown arm 'turbo'" in capsys.readouterr().err.lower()
    with pytest.raises(SystemExit):
        study.parse_args(["sweep", "--arm", "paper", "--out", str(tmp_path / "r")])
    assert "is for study1 and study2" in capsys.readouterr().err
