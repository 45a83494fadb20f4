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
   (rise, travel, descend, close; carry, lower, open), as a person follows it
   (:mod:`robosuite_sa.operators.planner`), run on the delayed snapshot, gives the next
   waypoint ``p`` and the gripper button.
3. **Decide** (:mod:`robosuite_sa.operators.participant_model`): within ``take_over_distance`` of
   its goal the operator steers itself (``take_over``); with the interface shown it ``release``s
   when the displayed top goal is its own with belief >= ``release_threshold`` and ``intervene``s
   with ``intervene_gain`` times the push when a wrong goal leads; without the interface, in an
   assisted mode, it judges the robot's intent from the arm's motion
   (:func:`~robosuite_sa.operators.participant_model.motion_decision`); in ``teleop`` it always
   steers. Assisted, it may also pause where it would push (``pause_rate``, ``pause_s``): let
   go for a while to watch the robot, as the paper's participants did.
4. **Aim.** The intended push has magnitude ``m = min(effort, |p - s| / slow_radius)`` and a
   direction drawn from the Boltzmann distribution over directions about ``p - s`` with
   rationality ``kappa`` (:func:`~robosuite_sa.operators.participant_model.sample_direction`).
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
from robosuite_sa.operators.participant_model import (
    MIN_ROBOT_SPEED,
    Decision,
    OperatorParams,
    interface_decision,
    motion_decision,
    sample_direction,
    stalled,
    thumb_to_stick,
)
from robosuite_sa.operators.planner import OperatorPlanner
from robosuite_sa.render import HudState

__all__ = ["SimulatedOperator"]

logger = logging.getLogger(__name__)

#: Plan steps done carefully (descending onto an item, lowering it), at ``fine_effort`` x the
#: effort (OperatorParams; 0.5 by default).
FINE_MODES = ("descend", "close", "lower", "release")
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
    """The env as the operator saw it ``d`` steps ago: what the planner reads, delayed."""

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
        arm_speed: how fast the arm moves per unit of stick (m/s; robosuite's Panda at its
            own speed by default): what the operator has practised, which its motion reading
            subtracts for its own pushes and scales its "the arm is moving" speed by (a
            slower arm: the wrapper's ``arm_scale``).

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
        arm_speed: float = PANDA_SPEED,
    ) -> None:
        self.env = env
        self.arm_speed = float(arm_speed)
        # the speed below which the arm "does not move", scaled as the arm is (MIN_ROBOT_SPEED
        # is the simulated Panda's at its own speed)
        self._min_speed = MIN_ROBOT_SPEED * self.arm_speed / PANDA_SPEED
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
        self._planner: OperatorPlanner | None = None
        self._thumb = np.zeros(3)
        self._pause_left = 0  # control steps of a pause still to come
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
        self._planner = OperatorPlanner(self._percept)
        self._thumb = np.zeros(3)
        self._pause_left = 0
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
        waypoint, grip = self._planner.plan()
        # The plan's orientation correction: the operator's second stick.
        rotation = self._planner.action(waypoint, grip)[3:6]

        decision = self._paused(self._decide(seen))
        self.last_decision = decision
        self.decisions[decision] += 1

        action = np.zeros(self._percept.action_dim)
        if decision == "release":
            self._thumb[:] = 0.0  # the stick springs back to centre
        else:
            push = (waypoint - seen.eef) / self.params.slow_radius
            effort = self.params.effort
            if self._planner.mode in FINE_MODES:
                effort *= self.params.fine_effort  # the careful part: the noise moves less
            m = min(effort, float(np.linalg.norm(push)))
            if decision == "intervene":
                m *= self.params.intervene_gain
            intended = np.zeros(3)
            if m > 1e-6:
                intended = m * sample_direction(push, self.params.rationality, self.rng)
            raw = thumb_to_stick(intended, self.deadzone, self.params.deadzone_compensation)
            self._thumb += self._lag * (raw - self._thumb)
            action[:3] = scaled_deadzone(saturate(self._thumb), self.deadzone)
        action[3:6] = scaled_deadzone(saturate(rotation), self.deadzone)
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

    def _paused(self, decision: Decision) -> Decision:
        """``release`` during a pause (``pause_rate``, ``pause_s``): an assisted operator who
        would push lets go now and then, for an exponentially distributed while, to watch the
        robot. Nothing is drawn at ``pause_rate = 0``, so the aiming noise is as without."""
        if self._pause_left > 0:
            self._pause_left -= 1
            return "release"
        p = self.params
        if p.pause_rate <= 0.0 or not self.assisted or decision not in ("steer", "intervene"):
            return decision
        if self.rng.uniform() < p.pause_rate * self.dt:
            self._pause_left = max(1, round(self.rng.exponential(p.pause_s) / self.dt)) - 1
            return "release"
        return decision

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
        return stalled(velocity, seen.eef, own, min_speed=self._min_speed)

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
        # arm_speed per unit of stick): beyond that the arm moves by the robot's doing.
        pushed = list(self._pushed)[len(self._pushed) - d - w : len(self._pushed) - d]
        own = p.motion_attribution * self.arm_speed * np.mean(pushed, axis=0)
        robot_velocity = observed - own
        own_index = seen.goals.index(seen.intended)
        return motion_decision(
            robot_velocity,
            seen.eef,
            seen.goals.positions,
            own_index,
            p,
            min_speed=self._min_speed,
        )
