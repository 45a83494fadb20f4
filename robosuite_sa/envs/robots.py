"""Which robots the tasks take, and the gripper each gets when the user leaves it default."""

from __future__ import annotations

import logging
from collections.abc import Sequence
from typing import Any

from robosuite_sa.errors import InvalidConfig

__all__ = [
    "CONTACT_EXCLUDES",
    "RECOMMENDED_GRIPPERS",
    "arm_action_indexes",
    "check_single_arm",
    "default_gripper",
    "robot_options",
]

logger = logging.getLogger(__name__)

RECOMMENDED_GRIPPERS: dict[str, str] = {
    "UR5e": "Robotiq140Gripper",
    "Kinova3": "PandaGripper",
    "Jaco": "PandaGripper",
    "XArm7": "PandaGripper",
}
"""Grippers that can hold the kitchen items where robosuite's default cannot (measured with
the oracle, ``benchmarks/bench_robots.py``): robosuite 1.5.2's Robotiq85 (the default of UR5e
and Kinova3) stalls about 6 cm open on its own knuckles. On Kinova3 the Robotiq140 drops the
soda can (Drink fails); the Panda gripper does every task. Jaco's three-finger gripper grasps
neither the can nor the utensils and does not let the shaker go upright; with the Panda
gripper Jaco does every task. XArm7's own gripper names finger-pad geoms its model lacks (the
kitchen tasks cannot detect a grasp: construction fails); with the Panda gripper XArm7 does
Seasoning, Utensil and ReachCube but not Drink (it stalls returning the can; the Robotiq140
does Drink but not Utensil). Sawyer's RethinkGripper holds the items once its arm can reach
(:data:`CONTACT_EXCLUDES`)."""


CONTACT_EXCLUDES: dict[str, tuple[tuple[str, str], ...]] = {
    "Sawyer": (("right_arm_base_link", "right_l0"),),
}
"""Body pairs (without the robot's naming prefix) whose contacts the tasks exclude: in
robosuite 1.5.2's Sawyer the first link's collision geom rests on the arm base's at every
``j0`` angle (they are parent and child, which MuJoCo would filter, but robosuite's model
collides them), so friction holds ``j0`` and the arm stalls reaching sideways (measured: 21 cm
short of the can, 10 cm short of the cube)."""


def robot_options(robot: str) -> dict[str, str]:
    """Extra ``robosuite.make`` arguments for ``robot`` on these tasks (its gripper, if any)."""
    gripper = RECOMMENDED_GRIPPERS.get(robot)
    return {} if gripper is None else {"gripper_types": gripper}


def _single_arm_robots() -> list[str]:
    from robosuite.models.robots.robot_model import REGISTERED_ROBOTS
    from robosuite.robots import ROBOT_CLASS_MAPPING

    names = []
    for name, cls in REGISTERED_ROBOTS.items():
        if name not in ROBOT_CLASS_MAPPING:
            continue
        try:
            if len(cls().arms) == 1:
                names.append(name)
        except Exception:  # a model that cannot be built is not offered
            logger.debug("robot model %s cannot be built", name, exc_info=True)
    return sorted(names)


def check_single_arm(robots: str | Sequence[str]) -> str:
    """The one robot name in ``robots``, or an error saying why it is not one single arm.

    Raises:
        InvalidConfig: for several robots, or a robot with more than one arm (Baxter, GR1,
            Tiago, ...); the message lists the single-arm robots robosuite has.
    """
    from robosuite.models.robots.robot_model import REGISTERED_ROBOTS

    names = [robots] if isinstance(robots, str) else list(robots)
    if len(names) != 1:
        raise InvalidConfig(
            f"the robosuite_sa tasks take one single-arm robot; got robots={names!r} "
            f"({len(names)} robots). Single-arm robots: {', '.join(_single_arm_robots())}"
        )
    name = names[0]
    cls = REGISTERED_ROBOTS.get(name)
    if cls is not None:  # an unknown name: robosuite's own check says which exist
        arms = list(cls().arms)
        if len(arms) != 1:
            raise InvalidConfig(
                f"the robosuite_sa tasks take one single-arm robot; {name} has {len(arms)} "
                f"arms ({', '.join(arms)}). Single-arm robots: "
                f"{', '.join(_single_arm_robots())}"
            )
    return name


def default_gripper(robot: str, kwargs: dict[str, Any]) -> None:
    """Put the recommended gripper of ``robot`` into ``kwargs`` unless the user chose one.

    ``gripper_types`` missing or ``"default"`` (robosuite's default) counts as not chosen;
    anything else, ``None`` included, wins.
    """
    given = kwargs.get("gripper_types", "default")
    if isinstance(given, (list, tuple)) and len(given) == 1:
        given = given[0]
    recommended = RECOMMENDED_GRIPPERS.get(robot)
    if given != "default" or recommended is None:
        return
    kwargs["gripper_types"] = recommended
    logger.info(
        "%s gets the %s: robosuite's default gripper cannot hold the kitchen items "
        "(pass gripper_types to choose another)",
        robot,
        recommended,
    )


def arm_action_indexes(robot: Any, arm: str) -> tuple[int, int]:
    """``(start, end)`` of ``arm``'s part of ``robot``'s flat env action.

    robosuite's composite controller keeps this in a private table
    (``_action_split_indexes``); this is the one place that reads it.
    """
    start, end = robot.composite_controller._action_split_indexes[arm]
    return int(start), int(end)
