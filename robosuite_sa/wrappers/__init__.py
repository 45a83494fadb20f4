"""robosuite wrappers: shared autonomy around a robosuite-sa task env."""

from robosuite_sa.wrappers.shared_autonomy import BeliefListener, SharedAutonomyWrapper, base_env

__all__ = ["BeliefListener", "SharedAutonomyWrapper", "base_env"]
