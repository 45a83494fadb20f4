"""The robosuite wrapper that joins the operator, the assistance core and the env."""

from __future__ import annotations

import logging
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from robosuite.utils import transform_utils as T
from robosuite.wrappers import Wrapper

from robosuite_sa.assist import AssistConfig, AssistStep, SharedAutonomy
from robosuite_sa.checks import check_array, check_number
from robosuite_sa.envs.robots import arm_action_indexes
from robosuite_sa.errors import InvalidConfig
from robosuite_sa.render import BeliefOverlay, EnvCamera, HudState

__all__ = ["BeliefListener", "SharedAutonomyWrapper", "base_env"]

logger = logging.getLogger(__name__)

BeliefListener = Callable[[NDArray[np.float64]], Any]
"""Called with the belief after every step (e.g. ``Gamepad.notify_belief`` for rumble)."""

#: Rotation commands with every component below this count as "no rotation".
ROTATION_DEADBAND = 1e-6
#: The hold asks OSC for this multiple of the orientation error. With 1 the goal is exactly the
#: held orientation, but OSC lags it while the arm accelerates (UR5e: 2.7 degrees within 200
#: steps of assisted motion); 2 keeps Panda and UR5e within 1.8 degrees, 3 within 1.4.
HOLD_GAIN = 2.0
_SA_API = ("goals", "task_phase", "intended_goal", "eef_pos", "set_goal_markers")


def _gymnasium_layer(env: Any) -> Any:
    """The first layer of ``env`` (through robosuite wrappers) with the Gymnasium API, if any."""
    layer = env
    while True:
        if any(c.__module__.split(".")[0] in ("gymnasium", "gym") for c in type(layer).__mro__):
            return layer
        if not isinstance(layer, Wrapper):
            return None
        layer = layer.env


def base_env(env: Any) -> Any:
    """The innermost env under any number of robosuite wrappers."""
    while isinstance(env, Wrapper):
        env = env.env
    return env


class SharedAutonomyWrapper(Wrapper):
    """Shared autonomy around a robosuite-sa task env (a robosuite :class:`Wrapper`).

    :meth:`step` takes the operator's env action, in robosuite's flat action layout (what a
    device produces: OSC_POSE delta position and axis-angle, then the gripper), and

    - infers the goal from the operator's translation and blends the robot's assistance into
      it (:class:`~robosuite_sa.assist.SharedAutonomy`);
    - passes the operator's rotation through, or, when they give none, commands the
      orientation held since they last rotated (OSC drifts a few degrees per 10 s under a
      zero rotation command);
    - keeps the operator's gripper command, and steps the env with the result.

    In ``teleop`` mode the action goes to the env untouched (no blend, no orientation hold), so
    the wrapped env reproduces the raw one exactly. The belief restarts whenever the env's goal
    set changes names (a new task phase). ``info["assist"]`` says what happened; in the modes
    that show the belief, the env's in-scene goal markers follow it.

    ``info["assist"]`` holds ``belief`` (per goal name), ``goal_names``, ``alpha``, ``waiting``
    (the robot waits for the operator's first input of the phase), ``mode``,
    ``phase``, ``intended_goal``, ``goals_changed`` and the actions, all in one frame: the
    frame of the env's action, the controller's base frame (``input_ref_frame="base"``):
    ``human_action`` (the operator's translation, as given), ``robot_action`` (the robot's
    translation), ``blended_action`` (the translation executed) and ``executed_action`` (the
    whole action the env received). The core works in the world frame: with ``R`` the
    world-from-base rotation, ``R @ blended_action == last_step.blended_action`` and
    ``R @ robot_action == last_step.robot_action``; the two frames differ once the robot's
    base is rotated.

    Args:
        env: a robosuite-sa env (``Seasoning``, ``Drink``, ``Utensil``, ``ReachCube``), or
            any env offering ``goals()``, ``task_phase``, ``intended_goal``, ``eef_pos()`` and
            ``set_goal_markers()`` (and optionally ``assist_targets()``, the approach to each
            goal the assistance steers toward and infers over; ``goals()`` if absent),
            possibly under other robosuite wrappers (for example ``DataCollectionWrapper``,
            which then records the executed, blended actions).
        config: the assistance configuration; ``AssistConfig.paper("aligned")`` if None.
        hold_orientation: hold the orientation while the operator gives no rotation; None:
            on in every mode but ``teleop``.
        belief_listeners: called with the belief after every step.
        arm_scale: the env's translation action per unit of the operator's (and the robot's)
            command, in (0, 1]: 1 (the default) drives the arm at its own speed; below 1 the
            arm is that much slower under a full push, as the paper's real Panda was
            (0.031 m/s per unit of stick, ``arm_scale = 0.122`` on robosuite's Panda), which
            leaves room for a robot faster than the person (``AssistConfig.robot_speed`` up to
            ``1 / arm_scale``). ``config.k`` must then be the slower arm's (``arm_scale`` times
            the measured one); docs/people.md.

    Raises:
        InvalidConfig: for a robot other than one single arm under an OSC_POSE delta
            controller, an env without the shared-autonomy API, or an env with the Gymnasium
            API (robosuite's ``GymWrapper`` goes outside: ``GymWrapper(SharedAutonomyWrapper(
            env))``).
    """

    def __init__(
        self,
        env: Any,
        config: AssistConfig | None = None,
        *,
        hold_orientation: bool | None = None,
        belief_listeners: Sequence[BeliefListener] = (),
        arm_scale: float = 1.0,
    ) -> None:
        gym_layer = _gymnasium_layer(env)
        if gym_layer is not None:
            raise InvalidConfig(
                f"SharedAutonomyWrapper takes a robosuite env, not a Gymnasium one "
                f"({type(gym_layer).__name__}: reset(seed=...) and 5-tuple steps); put it "
                "inside: GymWrapper(SharedAutonomyWrapper(env)), or use "
                "gymnasium.make('robosuite_sa/<Task>-v0') after `import robosuite_sa.gym`"
            )
        if config is not None and not isinstance(config, AssistConfig):
            raise InvalidConfig(
                f"`config` must be an AssistConfig (for example AssistConfig.paper('aligned')) "
                f"or None, got {type(config).__name__} {config!r:.60}"
            )
        inner = env
        while isinstance(inner, Wrapper):
            if isinstance(inner, SharedAutonomyWrapper):
                raise InvalidConfig(
                    "the env is already inside a SharedAutonomyWrapper: a second one would "
                    "blend the assistance twice; wrap the task env once"
                )
            inner = inner.env
        listeners = list(belief_listeners)
        bad = [repr(x) for x in listeners if not callable(x)]
        if bad:
            raise InvalidConfig(
                f"`belief_listeners` must be callables taking the belief, got {', '.join(bad)}"
            )
        super().__init__(env)
        self.config = config if config is not None else AssistConfig.paper("aligned")
        check_number("arm_scale", arm_scale, 0.0, 1.0, lo_open=True)
        self.arm_scale = float(arm_scale)
        self.assist = SharedAutonomy(self.config)
        self.hold_orientation = (
            self.config.mode != "teleop" if hold_orientation is None else hold_orientation
        )
        self.belief_listeners = listeners
        self._base = base_env(env)
        missing = [name for name in _SA_API if not hasattr(self._base, name)]
        if missing:
            raise InvalidConfig(
                f"{type(self._base).__name__} lacks the shared-autonomy API ({', '.join(missing)});"
                " use a robosuite-sa task: Seasoning, Drink, Utensil or ReachCube"
            )
        self._check_robot()
        self._held_ori: NDArray[np.float64] | None = None
        self._last: AssistStep | None = None
        self._camera = EnvCamera(self._base)

    # ----------------------------------------------------------------------------- set-up
    def _check_robot(self) -> None:
        robots = self._base.robots
        if len(robots) != 1 or len(robots[0].arms) != 1:
            arms = [len(r.arms) for r in robots]
            raise InvalidConfig(
                f"SharedAutonomyWrapper drives one single-arm robot (Panda, UR5e, IIWA, ...); "
                f"got {len(robots)} robot(s) with {arms} arm(s)"
            )
        robot = robots[0]
        self._arm = robot.arms[0]
        composite = robot.composite_controller
        ctrl = composite.part_controllers.get(self._arm)
        if ctrl is None or getattr(ctrl, "name", None) != "OSC_POSE" or ctrl.input_type != "delta":
            name = getattr(ctrl, "name", type(ctrl).__name__)
            if name == "OSC_POSE":  # the right controller with another input type
                name = f'OSC_POSE with {ctrl.input_type!r} input (set "input_type": "delta")'
            raise InvalidConfig(
                f"the arm's controller must be OSC_POSE with delta input; got {name}"
            )
        start, end = arm_action_indexes(robot, self._arm)
        if end - start != 6:
            raise InvalidConfig(f"expected a 6-D OSC_POSE arm action, got {end - start}-D")
        self._pos = slice(start, start + 3)
        self._rot = slice(start + 3, end)
        self._ctrl = ctrl
        # With goal_update_mode "desired" a zero rotation already keeps the goal orientation;
        # with "achieved" (robosuite's default) it is relative to the drifting current one.
        self._needs_hold = getattr(ctrl, "_goal_update_mode", "achieved") == "achieved"
        # Radians of orientation change per unit of rotation action.
        scale = np.abs(ctrl.output_max - ctrl.output_min) / np.abs(ctrl.input_max - ctrl.input_min)
        self._rot_scale = np.broadcast_to(np.asarray(scale, dtype=float), (6,))[3:].copy()
        self._eef_site = robot.eef_site_id[self._arm]
        self._action_dim = int(self._base.action_dim)

    def base_rotation(self) -> NDArray[np.float64]:
        """World-from-base rotation of the arm controller's reference frame: an operator's
        translation ``t`` in the world is the action ``base_rotation().T @ t``."""
        ori = getattr(self._ctrl, "origin_ori", None)
        if ori is None or self._ctrl.input_ref_frame != "base":
            return np.eye(3)
        return np.asarray(ori, dtype=float).reshape(3, 3)

    def _eef_mat(self) -> NDArray[np.float64]:
        return self._base.sim.data.site_xmat[self._eef_site].reshape(3, 3).copy()

    def _targets(self) -> Any:
        """Where the assistance steers: the env's ``assist_targets()``, else its ``goals()``."""
        targets = getattr(self._base, "assist_targets", None)
        return targets() if targets is not None else self._base.goals()

    # ----------------------------------------------------------------------------- API
    @property
    def last_step(self) -> AssistStep | None:
        """What the assistance decided at the last :meth:`step` (None after a reset)."""
        return self._last

    def reset(self) -> Any:
        """Reset the env, the belief (from the uniform prior), alpha and the held orientation."""
        obs = self.env.reset()
        self._check_robot()  # robosuite builds new robot and controller objects on reset
        self.assist.reset(self._targets())
        self._held_ori = self._eef_mat()  # hold from the very first step
        self._last = None
        self._base.set_goal_markers(self.assist.belief if self.config.shows_belief else None)
        return obs

    def step(self, action: ArrayLike) -> tuple[Any, float, bool, dict[str, Any]]:
        """One control step with assistance; see the class docstring.

        Raises:
            InvalidInput: for an action of the wrong length or with NaN or inf.
        """
        a = self._checked_action(action)
        base = self._base
        # The core infers and steers over the approach targets (where a robot can safely go
        # for each goal), not the goals themselves (the item, the place: what the markers show).
        goals_changed = self.assist.set_goals(self._targets())
        # The controller reads translations in its base frame; the goals are in the world's.
        r_base = self.base_rotation()
        human = a[self._pos].copy()
        out = self.assist.step(base.eef_pos(), r_base @ np.clip(human, -1.0, 1.0))
        # `a` is our own copy of the action: from here on it becomes the executed one
        # (in teleop, without the hold, it stays the operator's, untouched).
        if self.config.assists:
            a[self._pos] = r_base.T @ out.blended_action
        if self.arm_scale != 1.0:  # a slower arm: the command in the env's units, clipped
            a[self._pos] = np.clip(self.arm_scale * a[self._pos], -1.0, 1.0)
        if self.hold_orientation and self._needs_hold:
            self._apply_orientation_hold(a, r_base)
        executed = a
        self._last = out
        obs, reward, done, info = self.env.step(executed)
        if self.config.shows_belief:
            base.set_goal_markers(out.belief)
        for listener in self.belief_listeners:
            listener(out.belief)
        info = dict(info)
        info["assist"] = self._assist_info(out, human, executed, r_base, goals_changed)
        return obs, reward, done, info

    def _checked_action(self, action: ArrayLike) -> NDArray[np.float64]:
        """``action`` as our own float64 copy of the env's action shape, finite."""
        return check_array(action, "action", shape=(self._action_dim,), copy=True)

    def _assist_info(
        self,
        out: AssistStep,
        human: NDArray[np.float64],
        executed: NDArray[np.float64],
        r_base: NDArray[np.float64],
        goals_changed: bool,
    ) -> dict[str, Any]:
        """``info["assist"]`` of a step (see the class docstring)."""
        base = self._base
        return {
            "belief": out.belief_by_name(),
            "goal_names": out.goal_names,
            "alpha": out.alpha,
            "waiting": out.waiting,
            # Every action in the env's action frame (the controller's base frame); the
            # core's own world-frame values are in `last_step`.
            "human_action": human,
            "robot_action": r_base.T @ out.robot_action,
            "blended_action": executed[self._pos].copy(),
            "executed_action": executed,
            "mode": self.config.mode,
            "phase": base.task_phase,
            "intended_goal": base.intended_goal,
            "goals_changed": goals_changed,
        }

    def _apply_orientation_hold(
        self, executed: NDArray[np.float64], r_base: NDArray[np.float64]
    ) -> None:
        """Command the held orientation while the operator's rotation is zero (in place)."""
        if np.abs(executed[self._rot]).max() > ROTATION_DEADBAND:
            self._held_ori = None  # the operator turns: hold wherever they stop
            return
        current = self._eef_mat()
        if self._held_ori is None:
            self._held_ori = current
        error_world = T.quat2axisangle(T.mat2quat(self._held_ori @ current.T))
        error_base = r_base.T @ error_world
        executed[self._rot] = np.clip(HOLD_GAIN * error_base / self._rot_scale, -1.0, 1.0)

    # ----------------------------------------------------------------------------- render
    def hud_state(self) -> HudState:
        """What the interface shows now: belief per goal, alpha, mode and phase."""
        goals = self.assist.goals
        if goals is None:
            raise RuntimeError("hud_state() before reset()")
        return HudState(
            goal_names=goals.names,
            belief=self.assist.belief,
            alpha=float(self.assist.alpha),
            mode=self.config.mode,
            phase=str(self._base.task_phase),
            waiting=self.assist.waiting,
        )

    def render_frame(
        self,
        camera: str = "frontview",
        width: int = 256,
        height: int = 256,
        *,
        overlay: bool = True,
    ) -> NDArray[np.uint8]:
        """The offscreen camera image, upright, with the belief HUD in the modes that show it.

        Drawn by :class:`~robosuite_sa.render.EnvCamera` (no multisampling, no reflections).

        Raises:
            InvalidConfig: if the env was made without ``has_offscreen_renderer=True``, or for
                a size out of [16, 4096].
            UnknownName: for a camera the model does not have, listing those it has.
        """
        hud = self.hud_state if overlay and self.config.shows_belief else None
        return self._camera.frame(camera, width, height, hud=hud)

    @property
    def overlay(self) -> BeliefOverlay | None:
        """The overlay :meth:`render_frame` draws the HUD with: None until the first frame that
        shows the HUD makes a default :class:`~robosuite_sa.render.BeliefOverlay`, unless one
        is set before (e.g. to lay it out or warm it up ahead of the first frame)."""
        return self._camera.overlay

    @overlay.setter
    def overlay(self, overlay: BeliefOverlay | None) -> None:
        self._camera.overlay = overlay
