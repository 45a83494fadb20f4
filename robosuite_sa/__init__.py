"""robosuite-sa: shared autonomy with communication for robosuite."""

from robosuite_sa.assist import GoalSet

__all__ = ["GoalSet"]
__version__ = "0.1.0"
