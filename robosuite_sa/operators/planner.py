"""The simulated operator's plan: the oracle's waypoints, followed as a person would.

:class:`OperatorPlanner` is :class:`~robosuite_sa.envs.oracle.Oracle` run on what the
operator perceives (:class:`~robosuite_sa.operators.simulated.SimulatedOperator` hands it the
delayed snapshot as its env), adapted through the oracle's hooks and with its own
:class:`OperatorThresholds`:

* a higher hover (:data:`PLAN_HOVER`), and heading straight for a waypoint already within
  ``direct_xy`` sideways;
* brought next to the grasp point (by the robot, say), descending onto it directly rather
  than rising to the hover point first;
* coming down off-centre, stopping to centre before going lower;
* closing on a standing item once the fingers span its middle, or once the descent is
  blocked just short of the grasp point;
* pressing "close" only with the gripper centred over the grasp point (else backing up and
  coming down again) and "open" only with the item over its place.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from robosuite_sa.envs.oracle import Oracle, PlannerThresholds

__all__ = ["PLAN_HOVER", "OperatorPlanner", "OperatorThresholds"]

#: Height (m) above a grasp point from which the operator descends: higher than the oracle's
#: 0.08, since assistance pulling toward the grasp point makes the arm sag below the hover.
PLAN_HOVER = 0.12


@dataclass(frozen=True, kw_only=True)
class OperatorThresholds(PlannerThresholds):
    """The oracle's thresholds where a person moves on as the oracle does, and their own.

    Fields not redefined here keep :class:`PlannerThresholds`' defaults (the oracle's).
    Distances are in metres and durations in control steps, as there.
    """

    direct_xy: float = 0.05
    """m sideways from a waypoint within which a person heads straight for it (the oracle's
    0.02 would have them rise to the travel height first)."""
    grasp_xy: float = 0.012
    """m sideways from the grasp point within which a person presses "close"; further off,
    the plan backs up and comes down again."""
    place_xy: float = 0.015
    """m sideways between the item's grasp point and its place within which a person presses
    "open" to put it down (assistance pulling toward another goal can hold the arm off)."""
    descend_xy: float = 0.01
    """m sideways from the grasp point beyond which a person, descending, stops going lower
    and centres over the item first (coming down 2-3 cm off, the fingers hit its side)."""
    centre_above: float = 0.01
    """m above the grasp point below which an off-centre descent goes on down regardless."""
    tall_item: float = 0.03
    """m above the table beyond which a grasp point is a standing item's (shaker, can)."""
    close_above: float = 0.025
    """m above a standing item's grasp point within which the gripper closes: the fingers
    span its middle, and the Panda's hand meets a shaker's top about 1.5 cm above it."""
    direct_approach: float = 0.05
    """m from the grasp point within which a person descends onto it directly."""
    direct_below: float = 0.005
    """m below the grasp point the gripper may be and still descend onto it directly."""
    stuck_steps: int = 12
    """Steps of descent over which the gripper coming no nearer the grasp point than
    ``stuck_progress`` counts as blocked."""
    stuck_progress: float = 0.002
    """m the gripper must come nearer the grasp point over ``stuck_steps`` not to be blocked."""
    stuck_reach: float = 0.035
    """m from the grasp point within which a blocked descent closes (the fingers are on the
    item)."""


class OperatorPlanner(Oracle):
    """The oracle's waypoint logic as a person follows it (see the module docstring).

    Args:
        env: what the operator perceives, with the env API :class:`Oracle` reads.
        hover: height (m) above a grasp point from which to descend onto it.
        thresholds: when the plan moves on; :class:`OperatorThresholds` if None.
    """

    thresholds: OperatorThresholds

    def __init__(
        self,
        env: Any,
        *,
        hover: float = PLAN_HOVER,
        thresholds: OperatorThresholds | None = None,
    ) -> None:
        super().__init__(
            env,
            hover=hover,
            thresholds=thresholds if thresholds is not None else OperatorThresholds(),
        )

    def reset(self) -> None:
        """Forget the episode: call after ``env.reset()``."""
        super().reset()
        # The nearest the gripper came to the grasp point (m) since the descent began, and
        # that figure over the last stuck_steps steps of it.
        self._best = math.inf
        self._best_hist: deque[float] = deque(maxlen=self.thresholds.stuck_steps)

    def reach_waypoint(
        self, eef: NDArray[np.float64], goal: NDArray[np.float64], grasp: bool
    ) -> NDArray[np.float64]:
        """The oracle's reach, as a person does it (see the module docstring); arguments and
        result as :meth:`~robosuite_sa.envs.oracle.Oracle.reach_waypoint`'s."""
        t = self.thresholds
        dist = float(np.linalg.norm(eef - goal))
        xy = float(np.linalg.norm(eef[:2] - goal[:2]))
        # Brought next to the grasp point (by the robot, say), a person goes straight for it
        # instead of rising to the hover point first: rising would move away from the goal.
        if self.mode == "travel" and dist < t.direct_approach and eef[2] > goal[2] - t.direct_below:
            if xy < t.grasp_xy:
                self.switch_to("descend")
        # Both early closes below happen within grasp_xy sideways, which accept_mode lets by.
        tall = goal[2] - self.env.table_offset[2] > t.tall_item
        if self.mode == "descend" and grasp and tall and xy < t.grasp_xy:
            if eef[2] - goal[2] < t.close_above:
                # The fingers already span a standing item's middle: close before the hand
                # comes down on its top (pressing on a shaker's rim tips it).
                self.switch_to("close")
                return goal
        if self.mode == "descend" and grasp:
            # Blocked just short of the grasp point (fingers on the item): close there.
            self._best = min(self._best, dist)
            self._best_hist.append(self._best)
            stuck = (
                len(self._best_hist) == t.stuck_steps
                and self._best_hist[0] - self._best < t.stuck_progress
            )
            if stuck and dist < t.stuck_reach and xy < t.grasp_xy:
                self.switch_to("close")
                self._best_hist.clear()
                return goal
        else:
            self._best_hist.clear()
            self._best = dist
        target = super().reach_waypoint(eef, goal, grasp)
        if self.mode == "descend" and xy > t.descend_xy and eef[2] > goal[2] + t.centre_above:
            # Off-centre on the way down: a person stops going lower and centres first
            # (coming down 2-3 cm off, the fingers hit the item's side and tip it).
            return np.array([goal[0], goal[1], eef[2]])
        return target

    def accept_mode(self, mode: str) -> str | None:
        """A person closes or opens the gripper only once they see it in place.

        Args:
            mode: the mode the plan asks for.

        Returns:
            ``travel`` instead of ``close`` while the gripper is more than ``grasp_xy``
            sideways from the grasp point (back up and come down again); None instead of
            ``release`` while the item is more than ``place_xy`` sideways from its place
            (keep lowering); otherwise ``mode``.
        """
        env = self.env
        t = self.thresholds
        if mode == "close":
            goal = env.goals().position(env.intended_goal)
            if float(np.linalg.norm(env.eef_pos()[:2] - goal[:2])) > t.grasp_xy:
                return "travel"
        if mode == "release" and env.target is not None:
            off = env.grasp_point(env.target)[:2] - env.place_surface(env.intended_goal)[:2]
            if float(np.linalg.norm(off)) > t.place_xy:
                return None
        return mode
