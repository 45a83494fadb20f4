"""The env of a collection session, and the arguments that rebuild it.

:func:`build_env` makes the robosuite env of a session's settings and its ``env_info`` (what
robosuite's own collection script stores); :func:`env_make_kwargs` is every argument it
passes to ``robosuite.make``, which robomimic's ``env_args`` records; for an env made by the
caller (tests, benchmarks), :func:`prebuilt_env_kwargs` reads the same from the env.
"""

from __future__ import annotations

import json
from typing import Any

import robosuite as suite
from robosuite.controllers import load_composite_controller_config

from robosuite_sa.collection.settings import CollectionSettings
from robosuite_sa.envs import robot_options

__all__ = ["build_env", "env_make_kwargs", "prebuilt_env_kwargs"]


def env_make_kwargs(settings: CollectionSettings, *, offscreen: bool = False) -> dict[str, Any]:
    """Every argument :func:`build_env` passes to ``robosuite.make`` (``env_name`` included).

    This is what robomimic's ``env_args`` records as ``env_kwargs``, so that
    ``EnvUtils.create_env_from_metadata`` rebuilds the same env.
    """
    controller = load_composite_controller_config(
        controller=settings.controller, robot=settings.robots[0]
    )
    return {
        "env_name": settings.task,
        "robots": list(settings.robots),
        "controller_configs": controller,
        **robot_options(settings.robots[0]),
        "has_renderer": False,
        "has_offscreen_renderer": offscreen,
        "use_camera_obs": False,
        "ignore_done": True,
        "reward_shaping": True,
        "control_freq": 20,
        "seed": settings.seed,
    }


_ENV_INFO_KEYS = ("env_name", "robots", "controller_configs", "gripper_types")


def build_env(settings: CollectionSettings, *, offscreen: bool = False) -> tuple[Any, str]:
    """The robosuite env of ``settings`` and its ``env_info`` JSON.

    ``env_info`` is what robosuite's own collection script stores: ``env_name``, ``robots``
    and ``controller_configs`` (and the gripper, where the tasks choose one);
    ``robosuite.make(**json.loads(env_info), ...)`` rebuilds the env once ``robosuite_sa`` is
    imported. All the arguments are in :func:`env_make_kwargs`.
    """
    kwargs = env_make_kwargs(settings, offscreen=offscreen)
    env = suite.make(**kwargs)
    return env, json.dumps({k: kwargs[k] for k in _ENV_INFO_KEYS if k in kwargs})


#: The env attributes that change what a restored state's reward or episode is.
_PREBUILT_KWARGS = ("reward_shaping", "reward_scale", "control_freq", "horizon", "ignore_done")


def prebuilt_env_kwargs(env: Any, env_info: str) -> dict[str, Any]:
    """robomimic's ``env_kwargs`` for an env made by the caller: ``env_info``'s arguments and
    what the env says of its reward and timing (a shaped reward is lost otherwise)."""
    base = env
    while hasattr(base, "env") and not hasattr(base, "reward_shaping"):
        base = base.env
    kwargs = dict(json.loads(env_info))
    for name in _PREBUILT_KWARGS:
        if hasattr(base, name):
            kwargs[name] = getattr(base, name)
    return kwargs
