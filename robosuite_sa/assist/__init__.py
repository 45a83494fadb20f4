"""The shared-autonomy core: goal inference, assistance and blending. Pure numpy.

Nothing here imports robosuite or mujoco, so every function is unit-testable in microseconds.
"""

from .config import MODES, AssistConfig
from .goals import GoalSet
from .shared_autonomy import AssistStep, SharedAutonomy

__all__ = ["MODES", "AssistConfig", "AssistStep", "GoalSet", "SharedAutonomy"]
