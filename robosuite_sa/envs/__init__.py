"""robosuite environments of the paper's tasks; importing this module registers them.

``import robosuite_sa`` imports it, after which ``robosuite.make("Seasoning", robots="Panda")``
works like any robosuite task. The registered names are exactly :data:`TASKS`.
"""

from robosuite_sa.envs._registry import EnvNameClash, registered_task_names
from robosuite_sa.envs.base import ARENA_MEMORY, SharedAutonomyEnv
from robosuite_sa.envs.drink import Drink
from robosuite_sa.envs.kitchen import KitchenEnv
from robosuite_sa.envs.markers import marker_style
from robosuite_sa.envs.reach_cube import ReachCube
from robosuite_sa.envs.robots import RECOMMENDED_GRIPPERS, check_single_arm, robot_options
from robosuite_sa.envs.seasoning import Seasoning
from robosuite_sa.envs.utensil import Utensil

TASKS: tuple[str, ...] = ("Seasoning", "Drink", "Utensil", "ReachCube")
"""The environment names this package adds to robosuite."""

__all__ = [
    "ARENA_MEMORY",
    "RECOMMENDED_GRIPPERS",
    "TASKS",
    "Drink",
    "EnvNameClash",
    "KitchenEnv",
    "ReachCube",
    "Seasoning",
    "SharedAutonomyEnv",
    "Utensil",
    "check_single_arm",
    "marker_style",
    "registered_task_names",
    "robot_options",
]
