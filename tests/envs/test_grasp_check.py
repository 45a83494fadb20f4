"""The kitchen's fast grasp check agrees with robosuite's own, contact for contact."""

from __future__ import annotations

import pytest

from robosuite_sa.envs.oracle import Oracle

from ._helpers import make_env

pytestmark = pytest.mark.sim


def test_grasped_is_robosuites_check_grasp_for_every_item_at_every_step() -> None:
    env = make_env("Seasoning", seed=3, target="pepper")
    try:
        env.reset()
        oracle = Oracle(env)
        gripper = env.robots[0].gripper[env.robots[0].arms[0]]
        seen = set()
        for _ in range(env.horizon):
            env.step(oracle.act())
            for name, item in env.items.items():
                expected = env._check_grasp(gripper=gripper, object_geoms=item.obj)
                assert env._grasped(name) == expected, (name, env.task_phase)
                seen.add((name, expected))
            if env.task_phase == "carry_to_target":
                break
        assert env.task_phase == "carry_to_target"
        # Both answers occurred: the pepper held, and the other items not.
        assert ("pepper", True) in seen and ("salt", False) in seen
    finally:
        env.close()
