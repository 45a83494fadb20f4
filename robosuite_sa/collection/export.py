"""Export ``demo.hdf5`` as a robomimic dataset: observations, rewards, dones and masks.

robomimic trains from a file laid out as its ``dataset_states_to_obs.py`` writes it::

    data                      attrs env_args (JSON: env_name, env_version, type 1, env_kwargs),
                              total
    data/demo_N               attrs model_file, ep_meta, num_samples
        actions (T, A), states (T, S), rewards (T,), dones (T,)
        obs/<key> (T, ...), next_obs/<key> (T, ...)
    mask/train, mask/valid    demo names (bytes), the train/validation split

:func:`export_robomimic` writes that by robomimic's own loop: the env is rebuilt from
``env_args``; each demo is reset to its model, episode metadata and first state, and for every
step the next observation comes from the next recorded state (the last from replaying the
last action); the reward is the env's reward after the transition and ``done`` is 1 at
success or at the end (robomimic's ``done_mode`` 2). Observation keys are robomimic's
(``object``: the object state; every ``robot0_*`` key but the proprio concatenation) plus the
task's named observables (``goal_pos``, ``phase_index``, ``object_pos``). Restoring states
gives the recorded phase and goals because the task's state is part of the MuJoCo state.

The shared-autonomy streams of each demo (``human_actions``, ``robot_actions``, ``alpha``,
``belief``, ``goal_names``, ``phase``, ``intended_goal``) are copied beside ``actions``;
robomimic's ``SequenceDataset`` loads any numeric one named in ``dataset_keys``.
"""

from __future__ import annotations

import json
import logging
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import h5py
import numpy as np
import robosuite

from robosuite_sa.collection.episode import atomic_write_hdf5
from robosuite_sa.collection.layout import (
    STEP_DATASETS,
    DemoFileError,
    check_hdf5,
    demo_sort_key,
)
from robosuite_sa.collection.playback import reset_to_model, set_state
from robosuite_sa.errors import InvalidConfig

__all__ = [
    "SA_STREAMS",
    "ExportResult",
    "export_robomimic",
    "make_env_from_env_args",
    "robomimic_observation",
]

logger = logging.getLogger(__name__)

SA_STREAMS: tuple[str, ...] = tuple(
    name for name in STEP_DATASETS if name not in ("states", "actions", "rewards", "dones")
)
"""The shared-autonomy datasets copied into every exported demo (the layout's, but robosuite's)."""
_TASK_OBSERVABLES = ("goal_pos", "phase_index", "object_pos")


@dataclass(frozen=True)
class ExportResult:
    """What an export wrote."""

    path: Path
    demos: int
    samples: int
    train: tuple[str, ...]
    valid: tuple[str, ...]


def make_env_from_env_args(env_args: dict[str, Any], *, reward_shaping: bool = True) -> Any:
    """The env of robomimic's ``env_args``, made as robomimic's ``EnvRobosuite`` makes it for
    data processing (no renderer, ``ignore_done``, object observations, no cameras)."""
    if env_args.get("type") != 1:
        raise InvalidConfig(f"env_args type {env_args.get('type')!r} is not robosuite's (1)")
    kwargs = dict(env_args["env_kwargs"])
    kwargs.update(
        has_renderer=False,
        has_offscreen_renderer=False,
        ignore_done=True,
        use_object_obs=True,
        use_camera_obs=False,
        reward_shaping=reward_shaping,
    )
    env = robosuite.make(env_args["env_name"], **kwargs)
    for name in env.observation_names:  # robomimic activates these (inactive in robosuite)
        if "joint_pos" in name or "eef_vel" in name:
            env.modify_observable(observable_name=name, attribute="active", modifier=True)
    return env


def robomimic_observation(env: Any) -> dict[str, np.ndarray]:
    """The observation dict robomimic's ``EnvRobosuite.get_observation`` builds, plus the task's
    named observables, from the current (forwarded) simulation state."""
    raw = env._get_observations(force_update=True)
    out: dict[str, np.ndarray] = {}
    if "object-state" in raw:
        out["object"] = np.array(raw["object-state"])
    for robot in env.robots:
        prefix = robot.robot_model.naming_prefix
        for key, value in raw.items():
            if key.startswith(prefix) and key not in out and not key.endswith("proprio-state"):
                out[key] = np.array(value)
    for key in _TASK_OBSERVABLES:
        if key in raw:
            out[key] = np.atleast_1d(np.array(raw[key]))
    return out


def _observation_at(env: Any, state: np.ndarray) -> dict[str, np.ndarray]:
    """The observation of a recorded (flattened) state."""
    set_state(env, state)
    return robomimic_observation(env)


def _stack(dicts: list[dict[str, np.ndarray]]) -> dict[str, np.ndarray]:
    return {k: np.array([d[k] for d in dicts]) for k in dicts[0]}


def _split(demos: list[str], valid_fraction: float, seed: int) -> tuple[list[str], list[str]]:
    count = round(valid_fraction * len(demos))
    if valid_fraction > 0 and len(demos) > 1:
        count = min(max(count, 1), len(demos) - 1)  # both splits non-empty when possible
    chosen = set(np.random.default_rng(seed).permutation(len(demos))[:count].tolist())
    valid = [d for i, d in enumerate(demos) if i in chosen]
    return [d for d in demos if d not in valid], valid


def export_robomimic(
    source: str | Path,
    out: str | Path,
    *,
    valid_fraction: float = 0.1,
    seed: int = 0,
    reward_shaping: bool | None = None,
) -> ExportResult:
    """Write the robomimic dataset of ``source`` (a ``demo.hdf5``) to ``out``.

    Args:
        source: the collected file.
        out: the file to write (replaced atomically if it exists; never ``source``).
        valid_fraction: share of demos in ``mask/valid`` (at least one when there are two or
            more demos and the fraction is positive), drawn with ``seed``.
        seed: seed of the split.
        reward_shaping: the rewards' kind; None: as the collection recorded it
            (``env_kwargs["reward_shaping"]``, else sparse as robomimic's default).

    Raises:
        DemoFileError: for a source that is not a demo file of this package.
        InvalidConfig: for a ``valid_fraction`` outside [0, 1) or ``out`` equal to ``source``.
    """
    source, out = Path(source), Path(out)
    if not 0.0 <= valid_fraction < 1.0:
        raise InvalidConfig(f"`valid_fraction` must be in [0, 1), got {valid_fraction}")
    if out.resolve() == source.resolve():
        raise InvalidConfig(f"the export must not overwrite its source {source}")
    summary = check_hdf5(source)
    env_args = _read_env_args(source)
    if reward_shaping is None:
        reward_shaping = bool(env_args["env_kwargs"].get("reward_shaping", False))
    env = make_env_from_env_args(env_args, reward_shaping=reward_shaping)
    demos = sorted(summary.demos, key=demo_sort_key)
    train, valid = _split(demos, valid_fraction, seed)
    samples = 0

    def fill(f_out: Any) -> None:
        nonlocal samples
        data = f_out.create_group("data")
        with h5py.File(source, "r") as f:
            for name in demos:
                samples += _export_demo(env, f["data"][name], data.create_group(name))
            data.attrs["total"] = samples
            data.attrs["env_args"] = json.dumps(env_args)
            for attr in ("env", "env_info", "repository_version"):
                data.attrs[attr] = f["data"].attrs[attr]
        f_out.create_dataset("mask/train", data=np.array(train, dtype="S"))
        f_out.create_dataset("mask/valid", data=np.array(valid, dtype="S"))

    try:
        atomic_write_hdf5(out, fill)
    finally:
        env.close()
    logger.info("exported %d demos (%d samples) to %s", len(demos), samples, out)
    return ExportResult(out, len(demos), samples, tuple(train), tuple(valid))


def _read_env_args(source: Path) -> dict[str, Any]:
    """robomimic's ``env_args`` that the gather stored in ``data``."""
    with h5py.File(source, "r") as f:
        if "env_args" not in f["data"].attrs:
            raise DemoFileError(f"{source}: `data` has no `env_args`; gather it again")
        return json.loads(f["data"].attrs["env_args"])


def _export_demo(env: Any, src: Any, dst: Any) -> int:
    """robomimic's ``extract_trajectory`` (``done_mode`` 2) for one demo; returns ``T``."""
    states = src["states"][()]
    actions = src["actions"][()]
    steps = len(actions)
    reset_to_model(env, src.attrs["model_file"], src.attrs.get("ep_meta"))
    obs = [_observation_at(env, states[0])]
    next_obs, rewards, dones = [], [], []
    for t in range(1, steps + 1):
        if t == steps:
            env.step(actions[t - 1])  # the state after the last action was not recorded
            env.sim.forward()
            following = robomimic_observation(env)
        else:
            following = _observation_at(env, states[t])
        rewards.append(float(env.reward()))
        dones.append(int(t == steps or env.succeeded))
        next_obs.append(following)
        if t < steps:
            obs.append(following)
    for key, values in _stack(obs).items():
        dst.create_dataset(f"obs/{key}", data=values)
    for key, values in _stack(next_obs).items():
        dst.create_dataset(f"next_obs/{key}", data=values)
    dst.create_dataset("actions", data=actions)
    dst.create_dataset("states", data=states)
    dst.create_dataset("rewards", data=np.array(rewards))
    dst.create_dataset("dones", data=np.array(dones, dtype=np.int64))
    for name in SA_STREAMS:
        src.file.copy(src[name], dst, name=name)
    for attr in ("model_file", "ep_meta", "mode", "assist_config", "success", "operator", "seed"):
        if attr in src.attrs:
            dst.attrs[attr] = src.attrs[attr]
    dst.attrs["num_samples"] = steps
    return steps
