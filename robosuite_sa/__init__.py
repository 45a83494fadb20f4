"""robosuite-sa: shared autonomy with communication for robosuite."""

from robosuite_sa.assist import MODES, AssistConfig, AssistStep, GoalSet, SharedAutonomy

__all__ = ["MODES", "AssistConfig", "AssistStep", "GoalSet", "SharedAutonomy"]
__version__ = "0.1.0"
