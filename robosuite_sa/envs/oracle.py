"""A scripted policy that completes every task from the simulation state.

It reads the task API (``task_phase``, ``intended_goal``, ``goals()``, ``eef_pos()``,
``eef_quat()``) and, to put an item down, the kitchen's ``grasp_point``, ``place_surface``
and ``clearance_above``; it emits robosuite's default single-arm OSC_POSE action:
3 position deltas, 3 axis-angle deltas (both in ``[-1, 1]``, scaled by the controller to at
most 0.05 m and 0.5 rad per step) and the gripper (``-1`` open, ``+1`` close).

Per phase:

* ``reach_item`` / ``reach``: rise to a travel height, move above the intended goal, descend
  onto it with the gripper open, then (kitchen tasks) close until the env reports the grasp;
* ``carry_to_target`` / ``return``: rise, move above the intended release point, descend to
  it; when the phase does not move on by itself there (the item must be put down), lower the
  item to just above the place (read from the sim) and open the gripper;
* ``done``: open the gripper and rise.

The orientation is held at the one the end effector had at :meth:`Oracle.reset`.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray
from robosuite.utils.transform_utils import quat2axisangle, quat_inverse, quat_multiply

__all__ = ["Oracle", "run_oracle"]

_POS_SCALE = 0.05  # m per unit action (controller output_max)
_ROT_SCALE = 0.5  # rad per unit action


class Oracle:
    """Scripted OSC_POSE policy for the tasks of :mod:`robosuite_sa.envs`.

    Args:
        env: a :class:`~robosuite_sa.envs.base.SharedAutonomyEnv` with a single arm and the
            default OSC_POSE controller.
        hover: height (m) above a grasp point from which to descend onto it.
        travel_height: height (m) above the table at which to carry items between places.
    """

    def __init__(self, env: Any, *, hover: float = 0.08, travel_height: float = 0.22) -> None:
        self.env = env
        self.hover = hover
        self.travel_height = travel_height
        self.reset()

    def reset(self) -> None:
        """Forget the episode: call after ``env.reset()``."""
        self._quat_hold = self.env.eef_quat()
        self._phase: str | None = None
        self._mode = "travel"
        self._steps = 0
        self._last_eef = self.env.eef_pos()

    def _switch(self, mode: str) -> None:
        self._mode, self._steps = mode, 0

    def _stalled(self, min_steps: int = 8) -> bool:
        return self._steps > min_steps and self._speed < 0.0003

    def act(self) -> NDArray[np.float64]:
        """The action for the current simulation state."""
        env = self.env
        eef = env.eef_pos()
        self._speed = float(np.linalg.norm(eef - self._last_eef))
        self._last_eef = eef
        phase = env.task_phase
        if phase != self._phase:
            self._phase = phase
            self._switch("travel")
        self._steps += 1
        goal = np.array(env.goals().position(env.intended_goal))
        z_travel = env.table_offset[2] + self.travel_height
        grip = 1.0
        if phase in ("reach_item", "reach"):
            grip = -1.0
            target = self._reach(eef, goal, grasp=phase == "reach_item")
            if self._mode == "close":
                grip = 1.0
        elif phase == "done":
            grip = -1.0
            target = eef.copy()
            target[2] = max(eef[2], goal[2] + 0.05)
        else:
            target, grip = self._carry(eef, goal, z_travel)
        return self._action(eef, target, grip)

    def _reach(self, eef: NDArray[np.float64], goal: NDArray[np.float64], grasp: bool) -> NDArray:
        xy_err = float(np.linalg.norm(eef[:2] - goal[:2]))
        above = goal + np.array([0.0, 0.0, self.hover])
        if self._mode == "travel":
            if xy_err < 0.01 and abs(eef[2] - above[2]) < 0.02:
                self._switch("descend")
            return self._via_height(eef, above, above[2])
        if self._mode == "descend":
            if xy_err > 0.03:
                self._switch("travel")
            elif grasp and (np.linalg.norm(eef - goal) < 0.006 or self._stalled()):
                self._switch("close")
            return goal
        # close: hold still while the fingers close; retry from above if no grasp comes
        if self._steps > 25:
            self._switch("travel")
        return goal

    def _carry(
        self, eef: NDArray[np.float64], goal: NDArray[np.float64], z_travel: float
    ) -> tuple[NDArray[np.float64], float]:
        xy_err = float(np.linalg.norm(eef[:2] - goal[:2]))
        # Lower by the item's actual height above the place (the grasp is never exactly at
        # the nominal height), to 3 mm above it.
        gap = self.env.clearance_above(self.env.intended_goal)
        lowered = np.array([goal[0], goal[1], eef[2] - (gap - 0.003)])
        if self._mode == "travel":
            if xy_err < 0.01 and abs(eef[2] - goal[2]) < 0.01:
                self._switch("settle")
            return self._via_height(eef, goal, max(z_travel, goal[2])), 1.0
        # Near the place, steer the item rather than the gripper: the grasp is rarely centred.
        item_xy = self.env.grasp_point(self.env.target)[:2]
        place_xy = self.env.place_surface(self.env.intended_goal)[:2]
        centred = np.array([*(eef[:2] + place_xy - item_xy), 0.0])
        if self._mode == "settle":
            if self._steps > 10:  # still here: the item must be put down
                self._switch("lower")
            return np.array([centred[0], centred[1], goal[2]]), 1.0
        if self._mode == "lower":
            if gap < 0.006 or self._stalled(min_steps=4):
                self._switch("release")
            return np.array([centred[0], centred[1], lowered[2]]), 1.0
        # release: open where the descent stopped, then back off upwards
        if self._steps == 1:
            self._release_at = eef.copy()
        hold = self._release_at
        return (hold if self._steps < 15 else hold + np.array([0.0, 0.0, 0.05])), -1.0

    @staticmethod
    def _via_height(
        eef: NDArray[np.float64], target: NDArray[np.float64], z: float
    ) -> NDArray[np.float64]:
        """Rise to ``z`` before moving sideways, then move to ``target`` at that height."""
        if np.linalg.norm(eef[:2] - target[:2]) < 0.02:
            return target
        if eef[2] < z - 0.03:
            return np.array([eef[0], eef[1], z])
        return np.array([target[0], target[1], z])

    def _action(
        self, eef: NDArray[np.float64], target: NDArray[np.float64], grip: float
    ) -> NDArray[np.float64]:
        action = np.zeros(self.env.action_dim)
        action[:3] = np.clip((target - eef) / _POS_SCALE, -1.0, 1.0)
        q_err = quat_multiply(self._quat_hold, quat_inverse(self.env.eef_quat()))
        if q_err[3] < 0.0:  # same rotation, shorter way round
            q_err = -q_err
        rot_err = quat2axisangle(q_err)
        action[3:6] = np.clip(rot_err / _ROT_SCALE, -1.0, 1.0)
        action[-1] = grip
        return action


def run_oracle(env: Any, max_steps: int | None = None) -> list[str]:
    """Reset ``env`` and run the oracle until success, the horizon or ``max_steps``.

    Returns:
        The phase after every step (the last is the final phase).
    """
    env.reset()
    oracle = Oracle(env)
    phases: list[str] = []
    limit = env.horizon if max_steps is None else max_steps
    for _ in range(limit):
        _, _, done, info = env.step(oracle.act())
        phases.append(env.task_phase)
        if info["success"] or done:
            break
    return phases
