"""Gymnasium registration of the tasks under shared autonomy.

``import robosuite_sa.gym`` registers ``robosuite_sa/Seasoning-v0``, ``robosuite_sa/Drink-v0``,
``robosuite_sa/Utensil-v0`` and ``robosuite_sa/ReachCube-v0``::

    import gymnasium
    import robosuite_sa.gym  # noqa: F401

    env = gymnasium.make("robosuite_sa/Seasoning-v0", mode="aligned", preset="paper")
    obs, info = env.reset(seed=0)
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())

Each is robosuite's :class:`~robosuite.wrappers.GymWrapper` around
:class:`~robosuite_sa.wrappers.SharedAutonomyWrapper` around the task, through
:class:`SharedAutonomyGymEnv`, a thin subclass that fixes what robosuite's GymWrapper gets
wrong for Gymnasium 1.x: it declares ``metadata`` and ``render_mode`` (``rgb_array``: the
offscreen camera with the belief HUD), returns float32 observations that lie in its float32
space, makes ``reset(seed=s)`` reproducible (it reseeds the env's own generator, which places
the objects and draws the intent; robosuite's wrapper seeds only NumPy's global one), reports
the horizon as ``truncated`` rather than ``terminated`` (``terminated`` is the task's
success), is its own ``unwrapped`` (robosuite's returns the robosuite env, which is no
``gymnasium.Env``) and may be closed twice; ``reset``, ``step`` or ``render`` after ``close``
raise Gymnasium's ``ClosedEnvironmentError`` saying so (robosuite's failed on a freed sim).
The action is the operator's: robosuite's flat OSC_POSE action, blended with the robot's
assistance inside.
"""

from __future__ import annotations

import warnings
from typing import Any

import gymnasium
import numpy as np
from gymnasium import spaces
from numpy.typing import NDArray
from robosuite.wrappers import GymWrapper

from robosuite_sa.envs import TASKS

__all__ = ["ENV_IDS", "SharedAutonomyGymEnv", "make_env", "register_envs"]

ENV_IDS: dict[str, str] = {f"robosuite_sa/{task}-v0": task for task in TASKS}
"""Gymnasium id -> robosuite task name."""


class SharedAutonomyGymEnv(GymWrapper):
    """robosuite's GymWrapper, corrected for Gymnasium (see the module docstring).

    Args:
        env: a :class:`~robosuite_sa.wrappers.SharedAutonomyWrapper` (made with
            ``has_offscreen_renderer=True`` for ``render_mode="rgb_array"``).
        render_mode: ``None`` or ``"rgb_array"``.
        camera: the camera :meth:`render` shows.
        size: width and height of :meth:`render`'s frames.
        terminate_on_success: end the episode (``terminated``) once the task succeeds.
        keys: robosuite GymWrapper's observation keys (default: object then proprio state).
    """

    metadata: dict[str, Any] = {"render_modes": ["rgb_array"], "render_fps": 20}  # noqa: RUF012

    def __init__(
        self,
        env: Any,
        *,
        render_mode: str | None = None,
        camera: str = "frontview",
        size: int = 256,
        terminate_on_success: bool = True,
        keys: list[str] | None = None,
    ) -> None:
        if render_mode not in (None, *self.metadata["render_modes"]):
            from robosuite_sa.errors import unknown_name

            raise unknown_name("render_mode", render_mode, [None, *self.metadata["render_modes"]])
        with warnings.catch_warnings():
            # robosuite builds float32 boxes from float64 bounds; they are replaced below.
            warnings.filterwarnings("ignore", message=".*precision lowered by casting")
            super().__init__(env, keys=keys, flatten_obs=True)
        self.render_mode = render_mode
        self.camera = camera
        self.size = int(size)
        self.terminate_on_success = terminate_on_success
        self.observation_space = spaces.Box(-np.inf, np.inf, (self.obs_dim,), dtype=np.float32)
        low, high = self.env.action_spec
        self.action_space = spaces.Box(
            np.asarray(low, np.float32), np.asarray(high, np.float32), dtype=np.float32
        )
        self._closed = False

    @property
    def unwrapped(self) -> SharedAutonomyGymEnv:
        """This env: the bottom of any Gymnasium wrappers put around it."""
        return self

    @property
    def robosuite_env(self) -> Any:
        """The robosuite task env inside (``Seasoning``, ...)."""
        from robosuite_sa.wrappers.shared_autonomy import base_env

        return base_env(self.env)

    def _flatten_obs(self, obs_dict: Any, verbose: bool = False) -> NDArray[np.float32]:
        return super()._flatten_obs(obs_dict, verbose).astype(np.float32)

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[NDArray[np.float32], dict[str, Any]]:
        """Reset; with ``seed``, the env's generator restarts from it (placements, intent)."""
        self._check_open("reset")
        if seed is not None:
            from robosuite_sa.checks import check_seed

            seed = check_seed(seed, "`seed` of reset()")
        gymnasium.Env.reset(self, seed=seed)
        if seed is not None:
            self.robosuite_env.reseed(seed)
        obs = self._flatten_obs(self.env.reset())
        return obs, {"task_phase": self.robosuite_env.task_phase}

    def step(self, action: Any) -> tuple[NDArray[np.float32], float, bool, bool, dict[str, Any]]:
        """One step of the operator's action; ``terminated`` on success, ``truncated`` at the
        horizon."""
        self._check_open("step")
        obs_dict, reward, done, info = self.env.step(np.asarray(action, dtype=np.float64))
        terminated = self.terminate_on_success and bool(info.get("success", False))
        return self._flatten_obs(obs_dict), float(reward), terminated, bool(done), info

    def render(self) -> NDArray[np.uint8] | None:
        """The camera frame with the belief HUD (``rgb_array``), or None without a mode."""
        if self.render_mode is None:
            return None
        self._check_open("render")
        return self.env.render_frame(self.camera, self.size, self.size)

    def _check_open(self, call: str) -> None:
        if self._closed:
            raise gymnasium.error.ClosedEnvironmentError(
                f"{call}() on a closed env: {type(self.robosuite_env).__name__} was closed; "
                "make a new one with gymnasium.make"
            )

    def close(self) -> None:
        """Close the env; closing again does nothing."""
        if not self._closed:
            self._closed = True
            self.env.close()


def make_env(
    task: str,
    *,
    mode: str = "aligned",
    preset: str = "paper",
    robots: str = "Panda",
    render_mode: str | None = None,
    camera: str = "frontview",
    size: int = 256,
    terminate_on_success: bool = True,
    **env_kwargs: Any,
) -> SharedAutonomyGymEnv:
    """The Gymnasium env of ``task`` under shared autonomy (the registered entry point).

    Args:
        task: one of :data:`~robosuite_sa.envs.TASKS`.
        mode: assistance mode (teleop, learning, communication, aligned).
        preset: :class:`~robosuite_sa.AssistConfig` preset (paper, reference).
        robots: one single-arm robosuite robot.
        render_mode: ``None`` or ``"rgb_array"``.
        camera: the camera :meth:`SharedAutonomyGymEnv.render` shows.
        size: its frame's width and height.
        terminate_on_success: ``terminated`` once the task succeeds.
        **env_kwargs: passed to ``robosuite.make`` (``seed``, ``horizon``, ``target``, ...).

    Raises:
        UnknownName: for an unknown task, mode or preset.
    """
    import robosuite

    from robosuite_sa import AssistConfig, SharedAutonomyWrapper
    from robosuite_sa.errors import unknown_name

    if task not in TASKS:
        raise unknown_name("task", task, TASKS)
    config = AssistConfig.preset(preset, mode)
    options: dict[str, Any] = {
        "has_renderer": False,
        "has_offscreen_renderer": render_mode is not None,
        "use_camera_obs": False,
    }
    options.update(env_kwargs)
    env = robosuite.make(task, robots=robots, **options)
    return SharedAutonomyGymEnv(
        SharedAutonomyWrapper(env, config),
        render_mode=render_mode,
        camera=camera,
        size=size,
        terminate_on_success=terminate_on_success,
    )


def register_envs() -> None:
    """Register :data:`ENV_IDS` with Gymnasium (again: no-op)."""
    for env_id, task in ENV_IDS.items():
        if env_id not in gymnasium.registry:
            gymnasium.register(
                id=env_id, entry_point="robosuite_sa.gym:make_env", kwargs={"task": task}
            )


register_envs()
