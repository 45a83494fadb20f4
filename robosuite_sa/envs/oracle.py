"""A scripted policy that completes every task from the simulation state.

It reads the task API (``task_phase``, ``intended_goal``, ``goals()``, ``eef_pos()``,
``eef_quat()``) and, to put an item down, the kitchen's ``grasp_point``, ``place_surface``
and ``clearance_above``; it emits robosuite's default single-arm OSC_POSE action:
3 position deltas, 3 axis-angle deltas (both in ``[-1, 1]``, scaled by the controller to at
most 0.05 m and 0.5 rad per step) and the gripper (``-1`` open, ``+1`` close).

Per phase, each a short sequence of modes (:attr:`Oracle.mode`):

* ``reach_item`` / ``reach``: rise to a travel height, move above the intended goal
  (``travel``), descend onto it with the gripper open (``descend``), then (kitchen tasks)
  close until the env reports the grasp (``close``);
* ``carry_to_target`` / ``return``: rise, move above the intended release point, descend to
  it (``travel``); when the phase does not move on by itself there (``settle``: the item must
  be put down), lower the item to just above the place, read from the sim (``lower``), and
  open the gripper (``release``);
* ``done``: open the gripper and rise.

The orientation is held at the one the end effector had at :meth:`Oracle.reset`. Every
threshold of the plan is a field of :class:`PlannerThresholds`. The simulated operator's plan
(:class:`~robosuite_sa.operators.planner.OperatorPlanner`) is this one, adapted through the
hooks :meth:`Oracle.reach_waypoint` and :meth:`Oracle.accept_mode` and its own thresholds.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray
from robosuite.utils.transform_utils import quat2axisangle, quat_inverse, quat_multiply

__all__ = ["Oracle", "PlannerThresholds", "run_oracle"]

_POS_SCALE = 0.05  # m per unit action (controller output_max)
_ROT_SCALE = 0.5  # rad per unit action


@dataclass(frozen=True, kw_only=True)
class PlannerThresholds:
    """When the waypoint plan of :class:`Oracle` moves from one mode to the next.

    The defaults are the oracle's. The simulated operator's
    :class:`~robosuite_sa.operators.planner.OperatorThresholds` keeps those it does not
    redefine, so a change here changes every simulated participant too. Distances are in
    metres, speeds in metres per control step and durations in control steps (of the mode
    they are in).
    """

    hover_xy: float = 0.01
    """Reach: m sideways from the point above the goal within which travel ends and the
    descent begins."""
    hover_z: float = 0.02
    """Reach: m up or down from the point above the goal within which travel ends (with
    ``hover_xy``)."""
    descend_abort_xy: float = 0.03
    """Reach: m sideways from the goal beyond which a descent is given up for travel."""
    grasp_reach: float = 0.006
    """Reach: m from the grasp point within which the descent ends and the gripper closes."""
    stall_speed: float = 0.0003
    """m per control step below which the end effector counts as stalled (blocked)."""
    descend_stall_steps: int = 8
    """Reach: steps of descent after which a stall closes the gripper (the fingers are on
    the item)."""
    close_steps: int = 25
    """Reach: steps the gripper closes without the env reporting the grasp before the plan
    retries from above."""
    arrive_xy: float = 0.01
    """Carry: m sideways from the release point within which travel ends."""
    arrive_z: float = 0.01
    """Carry: m up or down from the release point within which travel ends (with
    ``arrive_xy``)."""
    settle_steps: int = 10
    """Carry: steps at the release point after which, the phase not having moved on by
    itself, the item is put down."""
    place_gap: float = 0.003
    """Carry: m above the place to which the item's bottom is lowered."""
    placed_gap: float = 0.006
    """Carry: m between the item's bottom and the place below which the gripper opens."""
    lower_stall_steps: int = 4
    """Carry: steps of lowering after which a stall opens the gripper (the item is down)."""
    release_steps: int = 15
    """Carry: steps the open gripper stays where it opened before backing off."""
    back_off: float = 0.05
    """Carry: m the gripper rises above where it opened once ``release_steps`` are over."""
    done_rise: float = 0.05
    """Done: m above the last goal to which the open gripper rises."""
    direct_xy: float = 0.02
    """m sideways from a waypoint within which the gripper heads straight for it instead of
    moving at a height."""
    rise_margin: float = 0.03
    """m below the height to move at beyond which the gripper rises before moving sideways."""


class Oracle:
    """Scripted OSC_POSE policy for the tasks of :mod:`robosuite_sa.envs`.

    Subclasses adapt the plan through two hooks meant to be overridden,
    :meth:`reach_waypoint` and :meth:`accept_mode`, and through their own ``thresholds``.

    Args:
        env: a :class:`~robosuite_sa.envs.base.SharedAutonomyEnv` with a single arm and the
            default OSC_POSE controller.
        hover: height (m) above a grasp point from which to descend onto it.
        travel_height: height (m) above the table at which to carry items between places.
        thresholds: when the plan moves on; the oracle's :class:`PlannerThresholds` if None.
    """

    def __init__(
        self,
        env: Any,
        *,
        hover: float = 0.08,
        travel_height: float = 0.22,
        thresholds: PlannerThresholds | None = None,
    ) -> None:
        self.env = env
        self.hover = hover
        self.travel_height = travel_height
        self.thresholds = thresholds if thresholds is not None else PlannerThresholds()
        self.reset()

    def reset(self) -> None:
        """Forget the episode: call after ``env.reset()``."""
        self._quat_hold = self.env.eef_quat()
        self._phase: str | None = None
        self._mode = "travel"
        self._steps = 0
        self._last_eef = self.env.eef_pos()
        self._speed = 0.0  # m the end effector moved over the last control step
        self._release_at = self._last_eef  # where the gripper opened (set as it opens)

    @property
    def mode(self) -> str:
        """Where the plan is within the task phase (the module docstring lists the modes)."""
        return self._mode

    def switch_to(self, mode: str) -> None:
        """Go on to ``mode`` if :meth:`accept_mode` lets it (its step count starts again).

        Args:
            mode: the mode the plan asks for.
        """
        accepted = self.accept_mode(mode)
        if accepted is not None:
            self._enter(accepted)

    def accept_mode(self, mode: str) -> str | None:
        """Hook: the mode to go on to when the plan asks for ``mode``.

        Called for every switch within a phase (a new phase always starts in ``travel``).
        The oracle accepts every switch; override to hold a switch back or to redirect it.

        Args:
            mode: the mode the plan asks for.

        Returns:
            The mode to enter, or None to stay in the current one (its step count goes on).
        """
        return mode

    def _enter(self, mode: str) -> None:
        self._mode, self._steps = mode, 0

    def _stalled(self, min_steps: int) -> bool:
        return self._steps > min_steps and self._speed < self.thresholds.stall_speed

    def act(self) -> NDArray[np.float64]:
        """The action for the current simulation state."""
        return self.action(*self.plan())

    def plan(self) -> tuple[NDArray[np.float64], float]:
        """Advance the plan by one control step from the current simulation state.

        Returns:
            The waypoint to head for (world, m) and the gripper command (``-1`` open,
            ``+1`` close).
        """
        env = self.env
        eef = env.eef_pos()
        self._speed = float(np.linalg.norm(eef - self._last_eef))
        self._last_eef = eef
        phase = env.task_phase
        if phase != self._phase:
            self._phase = phase
            self._enter("travel")
        self._steps += 1
        goal = np.array(env.goals().position(env.intended_goal))
        z_travel = env.table_offset[2] + self.travel_height
        grip = 1.0
        if phase in ("reach_item", "reach"):
            grip = -1.0
            target = self.reach_waypoint(eef, goal, grasp=phase == "reach_item")
            if self._mode == "close":
                grip = 1.0
        elif phase == "done":
            grip = -1.0
            target = eef.copy()
            target[2] = max(eef[2], goal[2] + self.thresholds.done_rise)
        else:
            target, grip = self._carry(eef, goal, z_travel)
        return target, grip

    def action(self, waypoint: NDArray[np.float64], grip: float) -> NDArray[np.float64]:
        """robosuite's action toward ``waypoint``, holding the orientation of :meth:`reset`.

        Args:
            waypoint: where to head (world, m), from the end-effector position the last
                :meth:`plan` read.
            grip: the gripper command (``-1`` open, ``+1`` close).

        Returns:
            The flat OSC_POSE action: position and axis-angle deltas in ``[-1, 1]``, then the
            gripper.
        """
        action = np.zeros(self.env.action_dim)
        action[:3] = np.clip((waypoint - self._last_eef) / _POS_SCALE, -1.0, 1.0)
        q_err = quat_multiply(self._quat_hold, quat_inverse(self.env.eef_quat()))
        if q_err[3] < 0.0:  # same rotation, shorter way round
            q_err = -q_err
        rot_err = quat2axisangle(q_err)
        action[3:6] = np.clip(rot_err / _ROT_SCALE, -1.0, 1.0)
        action[-1] = grip
        return action

    def reach_waypoint(
        self, eef: NDArray[np.float64], goal: NDArray[np.float64], grasp: bool
    ) -> NDArray[np.float64]:
        """Hook: the waypoint of a reach phase, switching modes (:meth:`switch_to`) on the way.

        Travel to above ``goal``, descend onto it and, when ``grasp``, close. Override to
        change the approach; ``super().reach_waypoint`` gives the oracle's step.

        Args:
            eef: the end-effector position (world, m).
            goal: the intended goal's position (world, m).
            grasp: whether the phase ends in a grasp (``reach_item``) rather than at the goal.

        Returns:
            The waypoint (world, m); the gripper closes while the mode is ``close``.
        """
        t = self.thresholds
        xy_err = float(np.linalg.norm(eef[:2] - goal[:2]))
        above = goal + np.array([0.0, 0.0, self.hover])
        if self._mode == "travel":
            if xy_err < t.hover_xy and abs(eef[2] - above[2]) < t.hover_z:
                self.switch_to("descend")
            return self._via_height(eef, above, above[2])
        if self._mode == "descend":
            if xy_err > t.descend_abort_xy:
                self.switch_to("travel")
            elif grasp and (
                np.linalg.norm(eef - goal) < t.grasp_reach or self._stalled(t.descend_stall_steps)
            ):
                self.switch_to("close")
            return goal
        # close: hold still while the fingers close; retry from above if no grasp comes
        if self._steps > t.close_steps:
            self.switch_to("travel")
        return goal

    def _carry(
        self, eef: NDArray[np.float64], goal: NDArray[np.float64], z_travel: float
    ) -> tuple[NDArray[np.float64], float]:
        t = self.thresholds
        xy_err = float(np.linalg.norm(eef[:2] - goal[:2]))
        # Lower by the item's actual height above the place (the grasp is never exactly at
        # the nominal height), to place_gap above it.
        gap = self.env.clearance_above(self.env.intended_goal)
        lowered = np.array([goal[0], goal[1], eef[2] - (gap - t.place_gap)])
        if self._mode == "travel":
            if xy_err < t.arrive_xy and abs(eef[2] - goal[2]) < t.arrive_z:
                self.switch_to("settle")
            return self._via_height(eef, goal, max(z_travel, goal[2])), 1.0
        # Near the place, steer the item rather than the gripper: the grasp is rarely centred.
        item_xy = self.env.grasp_point(self.env.target)[:2]
        place_xy = self.env.place_surface(self.env.intended_goal)[:2]
        centred = np.array([*(eef[:2] + place_xy - item_xy), 0.0])
        if self._mode == "settle":
            if self._steps > t.settle_steps:  # still here: the item must be put down
                self.switch_to("lower")
            return np.array([centred[0], centred[1], goal[2]]), 1.0
        if self._mode == "lower":
            if gap < t.placed_gap or self._stalled(t.lower_stall_steps):
                self.switch_to("release")
            return np.array([centred[0], centred[1], lowered[2]]), 1.0
        # release: open where the descent stopped, then back off upwards
        if self._steps == 1:
            self._release_at = eef.copy()
        hold = self._release_at
        if self._steps < t.release_steps:
            return hold, -1.0
        return hold + np.array([0.0, 0.0, t.back_off]), -1.0

    def _via_height(
        self, eef: NDArray[np.float64], target: NDArray[np.float64], z: float
    ) -> NDArray[np.float64]:
        """Rise to ``z`` before moving sideways, then move to ``target`` at that height."""
        if np.linalg.norm(eef[:2] - target[:2]) < self.thresholds.direct_xy:
            return target
        if eef[2] < z - self.thresholds.rise_margin:
            return np.array([eef[0], eef[1], z])
        return np.array([target[0], target[1], z])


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
