"""The shared-autonomy core: goal inference, assistance and blending. Pure numpy.

Nothing here imports robosuite or mujoco, so every function is unit-testable in microseconds.
"""

from .config import MODES, AssistConfig
from .core import AssistStep, SharedAutonomy
from .goals import GoalSet

__all__ = ["MODES", "AssistConfig", "AssistStep", "GoalSet", "SharedAutonomy"]
