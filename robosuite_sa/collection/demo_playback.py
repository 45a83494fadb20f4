"""Play demos of a ``demo.hdf5`` back, headless, as robosuite's playback script does.

For each demo: the env is reset from the demo's ``model_file`` (with its ``ep_meta``, so a
task's intent is restored too), then either

- **states** (default): every recorded state is restored in turn; the divergence reported is
  the largest one-step error, from ``states[t]`` and ``actions[t]`` to ``states[t + 1]``;
- **actions** (``use_actions``): ``states[0]`` is restored and the executed actions are
  replayed open loop; the divergence is the largest error against the recorded states.

Divergences are the largest absolute difference of any component of MuJoCo's flattened
state (time, qpos, qvel). Frames for a video can be taken along the way, with the HUD rebuilt
from the recorded belief, alpha, mode and phase.
"""

from __future__ import annotations

import json
import logging
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from robosuite_sa.collection.schema import DemoFileError, check_demo

__all__ = [
    "PlaybackResult",
    "hud_at",
    "make_playback_env",
    "playback_demo",
    "reset_to_model",
    "set_state",
    "waiting_flags",
]

logger = logging.getLogger(__name__)

FrameSink = Callable[[int, Any], None]
"""Called with ``(t, env)`` once the sim shows ``states[t]`` (restored or replayed)."""


@dataclass(frozen=True)
class PlaybackResult:
    """What playing one demo back found."""

    demo: str
    steps: int
    use_actions: bool
    max_divergence: float
    """Largest absolute state difference (see the module docstring)."""
    worst_step: int
    """The step at which it occurred."""
    recorded_success: bool
    replayed_success: bool
    """Whether the task reported success at any step of the played-back sim (as
    ``recorded_success`` is whether it did at any step of the recording)."""


def _file_of(attrs: Any) -> str:
    """The file an h5py attribute manager belongs to, for messages (``demo.hdf5: ``)."""
    try:
        import h5py

        return h5py.h5i.get_file_id(attrs._id).name.decode() + ": "
    except Exception:  # not an h5py object (a dict in tests): no file to name
        return ""


def make_playback_env(data_attrs: Any, *, offscreen: bool = False) -> Any:
    """``robosuite.make(**env_info, ...)`` with the headless flags of robosuite's playback.

    Raises:
        DemoFileError: if ``env_info`` is not JSON naming an env; the message names the file.
    """
    import robosuite

    import robosuite_sa  # noqa: F401  (registers the tasks)

    where = _file_of(data_attrs)
    try:
        env_info = json.loads(data_attrs["env_info"])
    except (json.JSONDecodeError, TypeError) as exc:
        raise DemoFileError(f"{where}`data` attribute `env_info` is not JSON: {exc}") from exc
    if not isinstance(env_info, dict) or "env_name" not in env_info:
        raise DemoFileError(f"{where}`data` attribute `env_info` does not name an env (`env_name`)")
    try:
        return robosuite.make(
            **env_info,
            has_renderer=False,
            has_offscreen_renderer=offscreen,
            ignore_done=True,
            use_camera_obs=False,
            reward_shaping=True,
            control_freq=20,
        )
    except Exception as exc:  # robosuite raises bare exceptions of many kinds for a bad config
        raise DemoFileError(
            f"{where}`data` attribute `env_info` does not make an env robosuite knows "
            f"({env_info.get('env_name')!r}): {type(exc).__name__}: {exc}"
        ) from exc


def reset_to_model(
    env: Any, model_file: str, ep_meta: str | None, *, reset_first: bool = True
) -> None:
    """Reset ``env`` to a recorded model and episode metadata, as robosuite's playback script
    and robomimic's ``EnvRobosuite.reset_to`` do: the intent and placements come back from
    ``ep_meta`` at the XML reload's deterministic reset.

    The first reset (to the env's own model, which the recorded one replaces at once) makes no
    offscreen render context: making one uploads every mesh and texture (a second or two on
    llvmpipe), and only the recorded model's, made by the reload, is ever drawn.

    Args:
        env: an env made from the file's ``env_info`` (or robomimic's ``env_args``).
        model_file: a demo's ``model_file`` attribute (MuJoCo XML).
        ep_meta: a demo's ``ep_meta`` attribute (JSON); None or empty: no metadata.
        reset_first: False skips that first reset, for a caller that only needs to know
            whether the recorded model loads (its placements are drawn and replaced).
    """
    renders = env.has_offscreen_renderer
    env.has_offscreen_renderer = False
    try:
        env.set_ep_meta(json.loads(ep_meta) if ep_meta else {})
        if reset_first:
            env.reset()
    finally:
        env.has_offscreen_renderer = renders
    env.reset_from_xml_string(env.edit_model_xml(str(model_file)))
    env.sim.reset()


def set_state(env: Any, state: NDArray[np.float64]) -> None:
    """Restore a flattened MuJoCo state (time, qpos, qvel) and forward the sim."""
    env.sim.set_state_from_flattened(state)
    env.sim.forward()


def _reset_to_demo(env: Any, group: Any) -> None:
    reset_to_model(env, group.attrs["model_file"], group.attrs.get("ep_meta"))


def hud_at(group: Any, t: int, waiting: NDArray[np.bool_] | None = None) -> Any:
    """The HUD the operator saw while the sim showed ``states[t]``: the belief after step
    ``t - 1`` (the uniform prior at ``t = 0``), and whether the robot still waited for the
    operator's first input of the phase.

    Args:
        group: a demo group (``f["data/demo_N"]``).
        t: the state index.
        waiting: :func:`waiting_flags` of the group, to pass when calling for every ``t``
            (computed here if None).
    """
    from robosuite_sa.render import HudState

    mode = str(group.attrs["mode"])
    phase = _text(group["phase"][t])
    is_waiting = bool((waiting_flags(group) if waiting is None else waiting)[t])
    if t == 0:
        names = [n for n in (_text(x) for x in group["goal_names"][0]) if n]
        config = json.loads(group.attrs["assist_config"])
        return HudState(
            goal_names=names,
            belief=np.full(len(names), 1.0 / max(len(names), 1)),
            alpha=0.0 if is_waiting else float(config.get("alpha_start", 0.0)),
            mode=mode,
            phase=phase,
            waiting=is_waiting,
        )
    names = [n for n in (_text(x) for x in group["goal_names"][t - 1]) if n]
    belief = np.asarray(group["belief"][t - 1], dtype=np.float64)[: len(names)]
    return HudState(
        goal_names=names,
        belief=np.clip(belief, 0.0, 1.0),
        alpha=float(np.clip(group["alpha"][t - 1], 0.0, 1.0)),
        mode=mode,
        phase=phase,
        waiting=is_waiting,
    )


def waiting_flags(group: Any) -> NDArray[np.bool_]:
    """Per state ``t``, whether the robot waited for the operator's first input of the phase
    while the sim showed ``states[t]`` (``AssistConfig.wait_for_input``).

    Derived from the recorded streams as the core decides it: what the HUD shows before step
    ``t`` is the core after step ``t - 1``, which waits while no human action of at least
    ``input_threshold`` came since its goal names last changed. Always False in `teleop` and
    for files recorded before the rule (their ``assist_config`` lacks ``wait_for_input``).
    """
    config = json.loads(group.attrs["assist_config"])
    steps = int(group["states"].shape[0])
    if not config.get("wait_for_input", False) or config.get("mode") == "teleop":
        return np.zeros(steps, dtype=bool)
    names = np.asarray(group["goal_names"])
    human = np.clip(np.asarray(group["human_actions"], dtype=np.float64)[:, :3], -1.0, 1.0)
    pushed = np.linalg.norm(human, axis=1) >= float(config.get("input_threshold", 0.0))
    flags = np.ones(steps, dtype=bool)  # states[0]: nothing pushed yet
    engaged = False
    for step in range(min(steps - 1, len(pushed))):
        if step > 0 and not np.array_equal(names[step], names[step - 1]):
            engaged = False  # a new phase: the core restarted and waits again
        engaged = engaged or bool(pushed[step])
        flags[step + 1] = not engaged
    return flags


def _text(value: Any) -> str:
    return value.decode() if isinstance(value, bytes) else str(value)


def playback_demo(
    env: Any,
    group: Any,
    *,
    use_actions: bool = False,
    frame_sink: FrameSink | None = None,
    name: str = "demo",
) -> PlaybackResult:
    """Restore or replay one demo group (``f["data/demo_N"]``) in ``env``.

    Success is what every step's ``info["success"]`` says (a robosuite-sa task puts it there).

    Args:
        env: an env made from the file's ``env_info`` (:func:`make_playback_env`).
        group: the open demo group.
        use_actions: replay the actions open loop instead of restoring the states.
        frame_sink: called after the sim shows each ``states[t]`` (for a video).
        name: the demo's name, for the result and messages.

    Raises:
        DemoFileError: if the group lacks part of the layout, or its states or actions do
            not fit the env (another robot or task).
    """
    steps, states, actions = _load_demo(env, group, name)
    sink = frame_sink if frame_sink is not None else _no_frames
    if use_actions:
        worst, worst_step, succeeded = _replay_actions(env, states, actions, sink)
    else:
        worst, worst_step, succeeded = _restore_states(env, states, actions, sink)
    if worst > 1e-6:
        logger.warning("%s: playback diverged by %.3g at step %d", name, worst, worst_step)
    return PlaybackResult(
        demo=name,
        steps=steps,
        use_actions=use_actions,
        max_divergence=worst,
        worst_step=worst_step,
        recorded_success=bool(group.attrs["success"]),
        replayed_success=succeeded,
    )


def _no_frames(t: int, env: Any) -> None:
    """The frame sink of a playback without a video."""


def _load_demo(
    env: Any, group: Any, name: str
) -> tuple[int, NDArray[np.float64], NDArray[np.float64]]:
    """Check ``group``, reset ``env`` to its model and return its steps, states and actions.

    Raises:
        DemoFileError: as :func:`playback_demo`.
    """
    steps = check_demo(group, name)  # NaN, checksums, states that do not fit the model
    states = np.asarray(group["states"][()], dtype=np.float64)
    actions = np.asarray(group["actions"][()], dtype=np.float64)
    try:
        _reset_to_demo(env, group)
    except Exception as exc:  # MuJoCo's and robosuite's errors on a model they cannot load
        raise DemoFileError(
            f"{name}: its `model_file` or `ep_meta` does not load in the env from `env_info`: "
            f"{type(exc).__name__}: {exc}"
        ) from exc
    state_size = len(env.sim.get_state().flatten())
    if states.shape[1] != state_size or actions.shape[1] != env.action_dim:
        raise DemoFileError(
            f"{name}: states of size {states.shape[1]} and actions of size {actions.shape[1]} "
            f"do not fit the env from `env_info` (state {state_size}, action {env.action_dim})"
        )
    return steps, states, actions


def _step_succeeds(env: Any, action: NDArray[np.float64]) -> bool:
    """Step ``env`` with ``action``; whether the task reports success after it."""
    _, _, _, info = env.step(action)
    return bool(info["success"])


def _divergence(env: Any, state: NDArray[np.float64]) -> float:
    """The largest absolute difference between the sim's flattened state and ``state``."""
    return float(np.max(np.abs(env.sim.get_state().flatten() - state)))


def _replay_actions(
    env: Any, states: NDArray[np.float64], actions: NDArray[np.float64], sink: FrameSink
) -> tuple[float, int, bool]:
    """From ``states[0]``, the actions open loop: the largest divergence from the recorded
    states, its step, and whether the task succeeded at any step."""
    worst, worst_step = 0.0, 0
    succeeded = False
    set_state(env, states[0])
    sink(0, env)
    for t, action in enumerate(actions[:-1]):
        succeeded = _step_succeeds(env, action) or succeeded
        error = _divergence(env, states[t + 1])
        if error > worst:
            worst, worst_step = error, t + 1
        sink(t + 1, env)
    # the state after the last action is not recorded (robosuite)
    succeeded = _step_succeeds(env, actions[-1]) or succeeded
    return worst, worst_step, succeeded


def _restore_states(
    env: Any, states: NDArray[np.float64], actions: NDArray[np.float64], sink: FrameSink
) -> tuple[float, int, bool]:
    """Every recorded state restored in turn, each followed by its action: the largest
    one-step divergence, its step, and whether the task succeeded after any step."""
    steps = len(states)
    worst, worst_step = 0.0, 0
    succeeded = False
    for t in range(steps):
        set_state(env, states[t])
        sink(t, env)
        if t + 1 < steps:
            succeeded = _step_succeeds(env, actions[t]) or succeeded
            error = _divergence(env, states[t + 1])
            if error > worst:
                worst, worst_step = error, t + 1
    set_state(env, states[-1])
    succeeded = _step_succeeds(env, actions[-1]) or succeeded
    return worst, worst_step, succeeded
