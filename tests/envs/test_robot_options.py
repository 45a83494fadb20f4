"""The apps give UR5e a gripper that can hold the kitchen items."""

from __future__ import annotations

import pytest

from robosuite_sa.envs import robot_options


def test_ur5e_gets_the_robotiq140_and_panda_its_default() -> None:
    assert robot_options("UR5e") == {"gripper_types": "Robotiq140Gripper"}
    assert robot_options("Panda") == {}


@pytest.mark.sim
def test_collection_env_info_carries_the_gripper() -> None:
    import json

    from robosuite_sa.collection.collector import CollectionSettings, build_env

    settings = CollectionSettings(task="ReachCube", robots=("UR5e",))
    env, env_info = build_env(settings)
    try:
        assert json.loads(env_info)["gripper_types"] == "Robotiq140Gripper"
        assert "Robotiq140" in type(env.robots[0].gripper["right"]).__name__
    finally:
        env.close()
