"""The shared-autonomy core: goal inference, assistance and blending. Pure numpy.

Nothing here imports robosuite or mujoco, so every function is unit-testable in microseconds.
"""

from robosuite_sa.assist.config import MODES, AssistConfig
from robosuite_sa.assist.goals import GoalSet
from robosuite_sa.assist.shared_autonomy import AssistStep, SharedAutonomy

__all__ = ["MODES", "AssistConfig", "AssistStep", "GoalSet", "SharedAutonomy"]
