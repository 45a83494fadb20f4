"""The shared-autonomy core: pure numpy, no simulator imports."""

from robosuite_sa.assist.goals import GoalSet

__all__ = ["GoalSet"]
