"""robosuite-sa: shared autonomy with communication for robosuite.

Importing the package registers its tasks with robosuite (``Seasoning``, ``Drink``,
``Utensil``, ``ReachCube``), so that ``robosuite.make("Seasoning", robots="Panda")`` works.
"""

from robosuite_sa import envs as envs  # registers the tasks with robosuite
from robosuite_sa.assist import MODES, AssistConfig, AssistStep, GoalSet, SharedAutonomy
from robosuite_sa.wrappers import SharedAutonomyWrapper

__all__ = [
    "MODES",
    "AssistConfig",
    "AssistStep",
    "GoalSet",
    "SharedAutonomy",
    "SharedAutonomyWrapper",
]
__version__ = "0.1.0"
