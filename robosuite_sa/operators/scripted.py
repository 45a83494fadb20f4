"""A simple scripted operator: it steers like the oracle and lets go when the HUD agrees.

It is the operator of the demo until the full simulated-operator model exists: no noise, no
reaction delay. It aims at the task's intended goal exactly as :class:`~robosuite_sa.envs.
oracle.Oracle` does, through a pad-like deadzone, and, in the modes whose interface shows the
belief, releases the stick (keeping the gripper buttons) while the displayed most likely goal
is its own with at least ``let_go_belief`` and the robot still has some way to go (more than
``take_over_distance``): the last centimetres and the grasp it does itself.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from robosuite_sa.envs.oracle import Oracle
from robosuite_sa.render import HudState

__all__ = ["ScriptedOperator"]


class ScriptedOperator:
    """Oracle-driven operator that lets go when the shown belief is right.

    Args:
        env: the (unwrapped) robosuite-sa env it operates.
        let_go_belief: shown belief in its own goal above which it releases the stick.
        take_over_distance: metres from the goal within which it steers again itself.
        deadzone: stick deflections below this norm read as zero, as on a gamepad.
    """

    def __init__(
        self,
        env: Any,
        *,
        let_go_belief: float = 0.6,
        take_over_distance: float = 0.05,
        deadzone: float = 0.1,
    ) -> None:
        self.env = env
        self.let_go_belief = let_go_belief
        self.take_over_distance = take_over_distance
        self.deadzone = deadzone
        self._oracle = Oracle(env)

    def reset(self) -> None:
        """Call after ``env.reset()``."""
        self._oracle.reset()

    def act(self, hud: HudState | None) -> NDArray[np.float64]:
        """The env action a gamepad would produce now; ``hud`` is what the interface shows."""
        action = self._oracle.act().copy()
        for axes in (slice(0, 3), slice(3, 6)):
            if np.linalg.norm(action[axes]) < self.deadzone:
                action[axes] = 0.0  # inside the pad's deadzone: the stick reads zero
        if hud is not None and self._agrees(hud) and self._far_from_goal():
            action[:6] = 0.0  # let go of the stick; the buttons stay as they are
        return action

    def _far_from_goal(self) -> bool:
        goal = self.env.goals().position(self.env.intended_goal)
        return float(np.linalg.norm(goal - self.env.eef_pos())) > self.take_over_distance

    def _agrees(self, hud: HudState) -> bool:
        top = int(np.argmax(hud.belief))
        return (
            hud.goal_names[top] == self.env.intended_goal
            and float(hud.belief[top]) >= self.let_go_belief
        )
