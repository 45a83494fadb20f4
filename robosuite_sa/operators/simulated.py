"""The simulated operator: a gamepad user who sees the scene, the arm's motion and the HUD.

One model serves every mode; only what it perceives changes. Each control step
(:meth:`SimulatedOperator.act`):

1. **Perceive.** A snapshot of what a person at the table could see is pushed into a delay
   line: the end effector's position and orientation, the positions of the candidate goals
   (the objects on the table), which task phase it is in (whether it holds the item) and its
   own intent, and, only when the mode shows it, the interface (:class:`~robosuite_sa.render.
   HudState`: the displayed belief per goal). It acts on the snapshot of ``d = round(
   reaction_delay_s * control_freq)`` steps ago.
2. **Plan.** The waypoint and gripper logic of :class:`~robosuite_sa.envs.oracle.Oracle`
   (rise, travel, descend, close; carry, lower, open), run on the delayed snapshot, gives the
   next waypoint ``p`` and the gripper button.
3. **Decide** (:mod:`robosuite_sa.operators.model`): within ``take_over_distance`` of its
   goal the operator steers itself (``take_over``); with the interface shown it ``release``s
   when the displayed top goal is its own with belief >= ``release_threshold`` and
   ``intervene``s with ``intervene_gain`` times the push when a wrong goal leads; without
   the interface, in an assisted mode, it judges the robot's intent from the arm's motion
   (:func:`~robosuite_sa.operators.model.motion_decision`); in ``teleop`` it always steers.
4. **Aim.** The intended push has magnitude ``m = min(effort, |p - s| / slow_radius)`` and a
   direction drawn from the Boltzmann distribution over directions about ``p - s`` with
   rationality ``kappa`` (:func:`~robosuite_sa.operators.model.sample_direction`).
5. **Thumb and pad.** The thumb adds deadzone compensation, lags with a first-order filter
   ``x <- x + (1 - e^{-dt / smoothing_s}) (x* - x)`` (letting go is instant: the stick springs
   back), the gate saturates the deflection at norm 1, and the pad's scaled radial deadzone
   gives the output. Orientation corrections go through the second stick's deadzone, so small
   drifts are left alone. The gripper is two buttons: ``+1`` close, ``-1`` open.

Nothing here reads the assistance's state: in modes that show the belief the caller passes
``wrapper.hud_state()``, and otherwise ``None``.
"""

from __future__ import annotations

import logging
import math
from collections import Counter, deque
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from robosuite_sa.assist.goals import GoalSet
from robosuite_sa.devices.sticks import DEFAULT_DEADZONE, PANDA_SPEED, saturate, scaled_deadzone
from robosuite_sa.envs.oracle import Oracle
from robosuite_sa.operators.model import (
    Decision,
    OperatorParams,
    interface_decision,
    motion_decision,
    sample_direction,
    stalled,
    thumb_to_stick,
)
from robosuite_sa.render import HudState

__all__ = ["SimulatedOperator"]

logger = logging.getLogger(__name__)

#: Height (m) above a grasp point from which the operator descends: higher than the oracle's
#: 0.08, since assistance pulling toward the grasp point makes the arm sag below the hover.
PLAN_HOVER = 0.12
#: m sideways from the grasp point beyond which the operator, descending, stops going lower
#: and centres over the item first.
DESCEND_XY = 0.01
#: A standing item (grasp point more than TALL_ITEM m above the table) is grasped once the
#: gripper is within CLOSE_ABOVE m above its grasp point: the Panda's hand meets a shaker's
#: top about 1.5 cm above its middle.
TALL_ITEM = 0.03
CLOSE_ABOVE = 0.025
#: m sideways from the grasp point within which the operator presses "close".
GRASP_TOLERANCE = 0.012
#: m sideways from the place within which the operator presses "open" to put an item down.
PLACE_TOLERANCE = 0.015
#: Plan steps done carefully (descending onto an item, lowering it) at FINE_EFFORT x effort.
FINE_MODES = ("descend", "close", "lower", "release")
FINE_EFFORT = 0.5
#: m from the grasp point within which the operator descends onto it directly.
DIRECT_APPROACH = 0.05
#: m sideways from a waypoint within which the operator heads straight for it.
DIRECT_RADIUS = 0.05
#: Grasping: between SAFE_XY_LOW and SAFE_XY_HIGH m sideways of the item and lower than
#: SAFE_HEIGHT above its grasp point, the gripper could knock the item over: a person steers.
SAFE_XY_LOW = 0.015
SAFE_XY_HIGH = 0.15
SAFE_HEIGHT = 0.11
_CARRY_FREE_PHASES = ("reach_item", "reach", "done")


@dataclass(frozen=True)
class _Snapshot:
    """What the operator saw at one control step."""

    eef: NDArray[np.float64]
    quat: NDArray[np.float64]
    phase: str
    intended: str
    goals: GoalSet
    hud: HudState | None
    clearance: float | None
    grasp_point: NDArray[np.float64] | None
    place_surface: NDArray[np.float64] | None


class _Percept:
    """The env as the operator saw it ``d`` steps ago: what :class:`Oracle` reads, delayed."""

    def __init__(self, env: Any, snap: _Snapshot) -> None:
        self._env = env
        self.snap = snap
        self.table_offset = np.asarray(env.table_offset, dtype=np.float64)
        self.action_dim = int(env.action_dim)
        self.target = getattr(env, "target", None)

    def eef_pos(self) -> NDArray[np.float64]:
        return self.snap.eef.copy()

    def eef_quat(self) -> NDArray[np.float64]:
        return self.snap.quat.copy()

    @property
    def task_phase(self) -> str:
        return self.snap.phase

    @property
    def intended_goal(self) -> str:
        return self.snap.intended

    def goals(self) -> GoalSet:
        return self.snap.goals

    def clearance_above(self, place: str) -> float:
        return float(self.snap.clearance) if self.snap.clearance is not None else 0.0

    def grasp_point(self, name: str) -> NDArray[np.float64]:
        gp = self.snap.grasp_point
        return gp.copy() if gp is not None else self.snap.eef.copy()

    def place_surface(self, place: str) -> NDArray[np.float64]:
        ps = self.snap.place_surface
        return ps.copy() if ps is not None else self.snap.eef.copy()


class _Planner(Oracle):
    """The oracle's waypoint logic, remembering the waypoint and button it chose.

    A person closes or opens the gripper only once they see it in place: the oracle's switch
    to ``close`` waits until the gripper is within :data:`GRASP_TOLERANCE` of the grasp point
    sideways, and to ``release`` until the item is within :data:`PLACE_TOLERANCE` of the place
    (assistance pulling toward another goal can hold the arm off while it descends).
    """

    last_target: NDArray[np.float64]
    last_grip: float

    def _reach(self, eef: NDArray[np.float64], goal: NDArray[np.float64], grasp: bool) -> NDArray:
        # Brought next to the grasp point (by the robot, say), a person goes straight for it
        # instead of rising to the hover point first: rising would move away from the goal.
        dist = float(np.linalg.norm(eef - goal))
        xy = float(np.linalg.norm(eef[:2] - goal[:2]))
        if self._mode == "travel" and dist < DIRECT_APPROACH and eef[2] > goal[2] - 0.005:
            if xy < GRASP_TOLERANCE:
                self._switch("descend")
        tall = goal[2] - self.env.table_offset[2] > TALL_ITEM
        if self._mode == "descend" and grasp and tall and xy < GRASP_TOLERANCE:
            if eef[2] - goal[2] < CLOSE_ABOVE:
                # The fingers already span a standing item's middle: close before the hand
                # comes down on its top (pressing on a shaker's rim tips it).
                Oracle._switch(self, "close")
                return goal
        if self._mode == "descend" and grasp:
            # Blocked just short of the grasp point (fingers on the item): close there.
            self._best = min(getattr(self, "_best", dist), dist)
            self._best_hist = [*getattr(self, "_best_hist", []), self._best][-12:]
            stuck = len(self._best_hist) == 12 and self._best_hist[0] - self._best < 0.002
            if stuck and dist < 0.035 and xy < GRASP_TOLERANCE:
                Oracle._switch(self, "close")
                self._best_hist = []
                return goal
        else:
            self._best_hist = []
            self._best = dist
        target = super()._reach(eef, goal, grasp)
        if self._mode == "descend" and xy > DESCEND_XY and eef[2] > goal[2] + 0.01:
            # Off-centre on the way down: a person stops going lower and centres first
            # (coming down 2-3 cm off, the fingers hit the item's side and tip it).
            return np.array([goal[0], goal[1], eef[2]])
        return target

    @staticmethod
    def _via_height(
        eef: NDArray[np.float64], target: NDArray[np.float64], z: float
    ) -> NDArray[np.float64]:
        """As the oracle's, but straight to a waypoint already within DIRECT_RADIUS sideways."""
        if float(np.linalg.norm(eef[:2] - target[:2])) < DIRECT_RADIUS:
            return target
        return Oracle._via_height(eef, target, z)

    def _switch(self, mode: str) -> None:
        env = self.env
        if mode == "close":
            goal = env.goals().position(env.intended_goal)
            if float(np.linalg.norm(env.eef_pos()[:2] - goal[:2])) > GRASP_TOLERANCE:
                super()._switch("travel")  # off to one side: back up and come down again
                return
        if mode == "release" and env.target is not None:
            off = env.grasp_point(env.target)[:2] - env.place_surface(env.intended_goal)[:2]
            if float(np.linalg.norm(off)) > PLACE_TOLERANCE:
                return
        super()._switch(mode)

    def _action(
        self, eef: NDArray[np.float64], target: NDArray[np.float64], grip: float
    ) -> NDArray[np.float64]:
        self.last_target = np.asarray(target, dtype=np.float64).copy()
        self.last_grip = float(grip)
        return super()._action(eef, target, grip)


class SimulatedOperator:
    """A noisy-rational gamepad operator with a reaction delay (see the module docstring).

    Args:
        env: the (unwrapped) robosuite-sa env it operates.
        params: the participant; :class:`OperatorParams` defaults if None.
        rng: the participant's generator for aiming noise; ``default_rng(0)`` if None.
        assisted: whether a robot shares control (every mode but ``teleop``). The operator
            knows the study condition, not the assistance's state: with ``False`` it never
            lets go.
        deadzone: the pad's radial deadzone (GamepadConfig's default, 0.1).

    Attributes:
        last_decision: what it did with the stick at the last :meth:`act`.
        decisions: how often it took each decision since :meth:`reset`.
    """

    def __init__(
        self,
        env: Any,
        params: OperatorParams | None = None,
        rng: np.random.Generator | None = None,
        *,
        assisted: bool = True,
        deadzone: float = DEFAULT_DEADZONE,
    ) -> None:
        self.env = env
        self.params = params if params is not None else OperatorParams()
        self.rng = rng if rng is not None else np.random.default_rng(0)
        self.assisted = assisted
        self.deadzone = float(deadzone)
        self.dt = 1.0 / float(env.control_freq)
        self.delay_steps = round(self.params.reaction_delay_s / self.dt)
        self.window_steps = max(1, round(self.params.motion_window_s / self.dt))
        tau = self.params.smoothing_s
        self._lag = 1.0 if tau <= 0.0 else 1.0 - math.exp(-self.dt / tau)
        self._buffer: deque[_Snapshot] = deque(maxlen=self.delay_steps + self.window_steps + 1)
        self._pushed: deque[NDArray[np.float64]] = deque(
            maxlen=self.delay_steps + self.window_steps + 1
        )
        self._percept: _Percept | None = None
        self._planner: _Planner | None = None
        self._thumb = np.zeros(3)
        self.last_decision: Decision = "steer"
        self.decisions: Counter[str] = Counter()

    # ------------------------------------------------------------------------- API
    def reset(self) -> None:
        """Forget the episode: call after ``env.reset()`` (and the wrapper's reset)."""
        self._buffer.clear()
        self._pushed.clear()
        snap = self._snapshot(None)
        self._buffer.append(snap)
        self._percept = _Percept(self.env, snap)
        self._planner = _Planner(self._percept, hover=PLAN_HOVER)
        self._thumb = np.zeros(3)
        self.last_decision = "steer"
        self.decisions = Counter()

    def act(self, hud: HudState | None) -> NDArray[np.float64]:
        """The env action the pad produces now; ``hud`` is what the interface shows (or None).

        Returns:
            robosuite's flat action: 3 translation and 3 rotation stick values in [-1, 1]
            (after the pad's deadzone), then the gripper button (-1 open, +1 close).
        """
        if self._planner is None or self._percept is None:
            self.reset()
        assert self._planner is not None and self._percept is not None
        self._buffer.append(self._snapshot(hud))
        seen = self._seen(self.delay_steps)
        self._percept.snap = seen
        self._percept.target = getattr(self.env, "target", None)
        plan = self._planner.act()
        waypoint, grip = self._planner.last_target, self._planner.last_grip

        decision = self._decide(seen)
        self.last_decision = decision
        self.decisions[decision] += 1

        action = np.zeros(self._percept.action_dim)
        if decision == "release":
            self._thumb[:] = 0.0  # the stick springs back to centre
        else:
            push = (waypoint - seen.eef) / self.params.slow_radius
            effort = self.params.effort
            if self._planner._mode in FINE_MODES:
                effort *= FINE_EFFORT  # the careful part: slower, so the noise moves less
            m = min(effort, float(np.linalg.norm(push)))
            if decision == "intervene":
                m *= self.params.intervene_gain
            intended = np.zeros(3)
            if m > 1e-6:
                intended = m * sample_direction(push, self.params.rationality, self.rng)
            raw = thumb_to_stick(intended, self.deadzone, self.params.deadzone_compensation)
            self._thumb += self._lag * (raw - self._thumb)
            action[:3] = scaled_deadzone(saturate(self._thumb), self.deadzone)
        action[3:6] = scaled_deadzone(saturate(plan[3:6]), self.deadzone)
        action[-1] = 1.0 if grip > 0 else -1.0
        self._pushed.append(action[:3].copy())
        return action

    # ------------------------------------------------------------------------- parts
    def _snapshot(self, hud: HudState | None) -> _Snapshot:
        env = self.env
        phase = str(env.task_phase)
        intended = str(env.intended_goal)
        clearance = grasp = place = None
        if phase not in _CARRY_FREE_PHASES and hasattr(env, "clearance_above"):
            clearance = float(env.clearance_above(intended))
            grasp = np.asarray(env.grasp_point(env.target), dtype=np.float64)
            place = np.asarray(env.place_surface(intended), dtype=np.float64)
        return _Snapshot(
            eef=np.asarray(env.eef_pos(), dtype=np.float64),
            quat=np.asarray(env.eef_quat(), dtype=np.float64),
            phase=phase,
            intended=intended,
            goals=env.goals(),
            hud=hud,
            clearance=clearance,
            grasp_point=grasp,
            place_surface=place,
        )

    @staticmethod
    def _low_near(eef: NDArray[np.float64], goal: NDArray[np.float64]) -> bool:
        """Whether the gripper is near an item sideways but below a safe approach height."""
        xy = float(np.linalg.norm(eef[:2] - goal[:2]))
        return SAFE_XY_LOW < xy < SAFE_XY_HIGH and eef[2] < goal[2] + SAFE_HEIGHT

    def _seen(self, ago: int) -> _Snapshot:
        """The snapshot of ``ago`` steps back (the oldest one while the buffer fills)."""
        idx = max(0, len(self._buffer) - 1 - ago)
        return self._buffer[idx]

    def _stalled(self, seen: _Snapshot, own: NDArray[np.float64]) -> bool:
        """Whether the arm, as seen, made no headway toward ``own`` over the motion window
        (False until the window holds steps of the current phase)."""
        if len(self._buffer) <= self.delay_steps + self.window_steps:
            return False  # not yet watched for a whole window
        past = self._seen(self.delay_steps + self.window_steps)
        if past.phase != seen.phase:
            return False
        velocity = (seen.eef - past.eef) / (self.window_steps * self.dt)
        return stalled(velocity, seen.eef, own)

    def _decide(self, seen: _Snapshot) -> Decision:
        p = self.params
        own = seen.goals.position(seen.intended)
        if float(np.linalg.norm(own - seen.eef)) <= p.take_over_distance:
            return "take_over"
        if seen.phase == "reach_item" and self._low_near(seen.eef, own):
            return "take_over"  # the arm comes in low beside the item: guide it in from above
        if not self.assisted:
            return "steer"
        if seen.hud is not None:
            if seen.hud.phase and seen.hud.phase != seen.phase:
                return "steer"  # the interface is still catching up with the phase
            decision = interface_decision(seen.hud.goal_names, seen.hud.belief, seen.intended, p)
            if decision == "release" and self._stalled(seen, own):
                return "steer"  # the display shows one's goal, but the arm stopped short of it
            return decision
        past = self._seen(self.delay_steps + self.window_steps)
        if past.phase != seen.phase or past is seen:
            return "steer"
        d, w = self.delay_steps, self.window_steps
        if len(self._pushed) < d + w:
            return "steer"
        observed = (seen.eef - past.eef) / (w * self.dt)
        # The operator knows what it pushed and how fast the arm answers a push (as practised,
        # PANDA_SPEED per unit of stick): beyond that the arm moves by the robot's doing.
        pushed = list(self._pushed)[len(self._pushed) - d - w : len(self._pushed) - d]
        own = p.motion_attribution * PANDA_SPEED * np.mean(pushed, axis=0)
        robot_velocity = observed - own
        own_index = seen.goals.index(seen.intended)
        return motion_decision(robot_velocity, seen.eef, seen.goals.positions, own_index, p)
