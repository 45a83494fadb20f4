"""Export ``demo.hdf5`` as a robomimic dataset: observations, rewards, dones and masks.

robomimic trains from a file laid out as its ``dataset_states_to_obs.py`` writes it::

    data                      attrs env_args (JSON: env_name, env_version, type 1, env_kwargs),
                              total, object_layout (JSON: where each task observable lies
                              in `object`)
    data/demo_N               attrs model_file, ep_meta, num_samples
        actions (T, A), states (T, S), rewards (T,), dones (T,)
        obs/<key> (T, ...), next_obs/<key> (T, ...)
    mask/train, mask/valid    demo names (bytes), the train/validation split

:func:`export_robomimic` writes that by robomimic's own loop: the env is rebuilt from
``env_args``; each demo is reset to its model, episode metadata and first state, and for every
step the next observation comes from the next recorded state (the last from replaying the
last action); the reward is the env's reward after the transition and ``done`` is 1 at
success or at the end (robomimic's ``done_mode`` 2).

Observation keys are exactly those robomimic's env wrapper (``EnvRobosuite.get_observation``)
hands a policy at rollout: ``object`` (robosuite's ``object-state``) and every ``robot0_*``
key but the proprio concatenation. The task's own observables (``goal_pos``, ``phase_index``,
``object_pos``) are robosuite ``object`` observables, so they are inside ``object``, where
the attribute ``object_layout`` says (``{"goal_pos": [0, 15], "phase_index": [15, 16],
...}``); a policy trained on ``object`` gets them at rollout too. Restoring states gives the
recorded phase and goals because the task's state is part of the MuJoCo state.

The last row of ``next_obs`` comes from re-stepping the last action from a restored state;
robosuite's controller state is not part of the MuJoCo state, so it can differ from what the
live env reached by a centimetre or two (robomimic's own script has the same row).

The shared-autonomy streams of each demo (``human_actions``, ``robot_actions``, ``alpha``,
``belief``, ``goal_names``, ``phase``, ``intended_goal``) are copied beside ``actions``;
robomimic's ``SequenceDataset`` loads any numeric one named in ``dataset_keys``.

Before any of it is written, the source is checked as playback checks it (layout, finite
values in range, JSON metadata, MuJoCo XML) and against the env: every demo's model loads,
its states and actions have the env's widths and lie within MuJoCo's own bound on a state.
"""

from __future__ import annotations

import io
import json
import logging
import os
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import h5py
import numpy as np
import robosuite

from robosuite_sa.checks import check_seed
from robosuite_sa.collection.demo_playback import reset_to_model, set_state
from robosuite_sa.collection.schema import (
    STEP_DATASETS,
    DemoFileError,
    check_demo_values,
    check_hdf5,
    demo_sort_key,
)
from robosuite_sa.durable import write_bytes
from robosuite_sa.envs.observables import object_state_layout
from robosuite_sa.errors import InvalidConfig

__all__ = [
    "MJ_MAXVAL",
    "SA_STREAMS",
    "DemoSource",
    "ExportResult",
    "check_demos_fit",
    "check_output_file",
    "export_robomimic",
    "make_env_from_env_args",
    "open_source",
    "robomimic_observation",
]

logger = logging.getLogger(__name__)

SA_STREAMS: tuple[str, ...] = tuple(
    name for name in STEP_DATASETS if name not in ("states", "actions", "rewards", "dones")
)
"""The shared-autonomy datasets copied into every exported demo (the layout's, but robosuite's)."""

MJ_MAXVAL = 1e10
"""MuJoCo's ``mjMAXVAL``: ``mj_checkPos`` and ``mj_checkVel`` reset a simulation whose
position or velocity exceeds it; a recorded state beyond it is damaged, not physics."""


@dataclass(frozen=True)
class ExportResult:
    """What an export wrote."""

    path: Path
    demos: int
    samples: int
    train: tuple[str, ...]
    valid: tuple[str, ...]


@dataclass(frozen=True)
class DemoSource:
    """A checked ``demo.hdf5``: its env's ``env_args`` and its demos in order."""

    path: Path
    env_args: dict[str, Any]
    demos: tuple[str, ...]
    steps: tuple[int, ...]


def make_env_from_env_args(
    env_args: dict[str, Any], *, reward_shaping: bool = True, offscreen: bool = False
) -> Any:
    """The env of robomimic's ``env_args``, made as robomimic's ``EnvRobosuite`` makes it for
    data processing (no renderer, ``ignore_done``, object observations, no cameras).

    Args:
        env_args: robomimic's ``env_args`` (``type`` 1, ``env_name``, ``env_kwargs``).
        reward_shaping: the rewards' kind.
        offscreen: make it with an offscreen renderer (to render frames of it).

    Raises:
        InvalidConfig: if ``env_args`` is not robosuite's (type 1).
        DemoFileError: if robosuite cannot make the env it describes.
    """
    if env_args.get("type") != 1:
        raise InvalidConfig(f"env_args type {env_args.get('type')!r} is not robosuite's (1)")
    kwargs = dict(env_args["env_kwargs"])
    kwargs.update(
        has_renderer=False,
        has_offscreen_renderer=offscreen,
        ignore_done=True,
        use_object_obs=True,
        use_camera_obs=False,
        reward_shaping=reward_shaping,
    )
    try:
        env = robosuite.make(env_args["env_name"], **kwargs)
    except Exception as exc:  # robosuite raises bare exceptions of many kinds for a bad config
        raise DemoFileError(
            f"`data` attribute `env_args` does not make an env robosuite knows "
            f"({env_args.get('env_name')!r}): {type(exc).__name__}: {exc}"
        ) from exc
    for name in env.observation_names:  # robomimic activates these (inactive in robosuite)
        if "joint_pos" in name or "eef_vel" in name:
            env.modify_observable(observable_name=name, attribute="active", modifier=True)
    return env


def robomimic_observation(env: Any) -> dict[str, np.ndarray]:
    """The observation dict robomimic's ``EnvRobosuite.get_observation`` builds from the
    current (forwarded) simulation state: ``object`` and the robots' keys."""
    raw = env._get_observations(force_update=True)
    out: dict[str, np.ndarray] = {"object": np.array(raw["object-state"])}
    for robot in env.robots:
        prefix = robot.robot_model.naming_prefix
        for key, value in raw.items():
            if key.startswith(prefix) and key not in out and not key.endswith("proprio-state"):
                out[key] = np.array(value)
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


def _check_path_text(path: str | Path, what: str) -> Path:
    """``path`` as a Path; an empty one (which would mean the working directory) is refused."""
    if isinstance(path, str) and not path.strip():
        raise InvalidConfig(f"{what} is empty; give a path")
    return Path(path)


def check_output_file(out: str | Path, source: Path, flag: str = "the output") -> Path:
    """``out`` as the file an export writes, checked before any work starts.

    Raises:
        InvalidConfig: for an empty path, a directory, a missing or unwritable directory,
            or ``out`` being ``source``; the message names ``flag``.
    """
    out = _check_path_text(out, flag)
    if out.is_dir():
        raise InvalidConfig(f"{flag} {out} is a directory; give a file name")
    _check_parent(out, flag)
    if out.exists() and not os.access(out, os.W_OK):
        raise InvalidConfig(f"{flag} {out} is not writable")
    if out.resolve() == source.resolve():
        raise InvalidConfig(f"the export must not overwrite its source {source}")
    return out


def _check_parent(out: Path, flag: str) -> None:
    """``out``'s directory exists and can take a new file (and its temporary file)."""
    parent = out.parent
    if not parent.exists():
        raise InvalidConfig(f"{flag} {out}: its directory {parent} does not exist")
    if not parent.is_dir():
        raise InvalidConfig(f"{flag} {out}: {parent} is not a directory")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise InvalidConfig(f"{flag} {out}: its directory {parent} is not writable")


def open_source(source: str | Path) -> DemoSource:
    """Check ``source`` as playback does, before any env is built: the layout, every demo's
    values (finite, in range, of their kinds; JSON metadata; MuJoCo XML), states within
    :data:`MJ_MAXVAL`, and robomimic's ``env_args``, which must name the file's env.

    Raises:
        DemoFileError: naming the file, the demo and the dataset or attribute that is wrong.
        InvalidConfig: for an empty path.
    """
    path = _check_path_text(source, "the demo file")
    summary = check_hdf5(path)
    with h5py.File(path, "r") as f:
        data = f["data"]
        env_args = _read_env_args(path, data)
        for name in summary.demos:
            where = f"{path}: data/{name}"
            try:
                check_demo_values(data[name], where)
                _check_magnitudes(data[name], where)
            except (OSError, KeyError, RuntimeError) as exc:  # h5py's errors on damaged data
                raise DemoFileError(f"{where} is damaged: {exc}") from None
    return DemoSource(path, env_args, summary.demos, summary.steps)


def _read_env_args(path: Path, data: Any) -> dict[str, Any]:
    """robomimic's ``env_args`` that the gather stored in ``data``, checked against ``env``
    and ``env_info`` (a file edited to name another env would load no demo)."""
    if "env_args" not in data.attrs:
        raise DemoFileError(f"{path}: `data` has no `env_args`; gather it again")
    env_args = _json_object(path, data.attrs["env_args"], "env_args")
    if not isinstance(env_args.get("env_name"), str) or not isinstance(
        env_args.get("env_kwargs"), dict
    ):
        raise DemoFileError(f"{path}: `data` attribute `env_args` lacks `env_name` or `env_kwargs`")
    env = _text(data.attrs["env"])
    env_info = _json_object(path, data.attrs["env_info"], "env_info")
    names = {"env": env, "env_args": env_args["env_name"], "env_info": env_info.get("env_name")}
    if len(set(names.values())) != 1:
        said = ", ".join(f"`{k}` {v!r}" for k, v in names.items())
        raise DemoFileError(f"{path}: `data` names different envs ({said})")
    return env_args


def _json_object(path: Path, value: Any, attr: str) -> dict[str, Any]:
    try:
        parsed = json.loads(_text(value))
    except (ValueError, TypeError) as exc:
        raise DemoFileError(f"{path}: `data` attribute `{attr}` is not JSON: {exc}") from None
    if not isinstance(parsed, dict):
        raise DemoFileError(f"{path}: `data` attribute `{attr}` is not a JSON object")
    return parsed


def _text(value: Any) -> str:
    return value.decode("utf-8", errors="replace") if isinstance(value, bytes) else str(value)


def _check_magnitudes(group: Any, where: str) -> None:
    """States beyond :data:`MJ_MAXVAL` are no physics MuJoCo would have kept."""
    states = np.abs(np.asarray(group["states"][()], dtype=np.float64))
    if states.ndim == 2 and (states > MJ_MAXVAL).any():
        step, column = (int(i) for i in np.argwhere(states > MJ_MAXVAL)[0])
        raise DemoFileError(
            f"{where}: `states` holds {states[step, column]:.3g} (step {step}, column {column}), "
            f"beyond MuJoCo's bound {MJ_MAXVAL:.0e} on a state; the demo is damaged"
        )


def check_demos_fit(env: Any, source: DemoSource) -> None:
    """Every demo's model and episode metadata load in ``env``, and its states and actions
    have the env's widths (what playback checks before it restores a state).

    Raises:
        DemoFileError: naming the file, the demo and what does not fit.
    """
    with h5py.File(source.path, "r") as f:
        for name in source.demos:
            _reset_to_demo(env, f["data"][name], f"{source.path}: data/{name}")


def _reset_to_demo(env: Any, group: Any, where: str) -> None:
    """Load the demo's model and metadata into ``env``, and check its widths against it."""
    _reset_and_check(
        env,
        group.attrs["model_file"],
        group.attrs.get("ep_meta"),
        (group["states"].shape[1], group["actions"].shape[1]),
        where,
        reset_first=False,  # a check: the reset to the env's own model would be replaced
    )


def _reset_to_recorded(env: Any, src: _Recorded, where: str) -> None:
    widths = (src.datasets["states"].shape[1], src.datasets["actions"].shape[1])
    _reset_and_check(env, src.attrs["model_file"], src.attrs.get("ep_meta"), widths, where)


def _reset_and_check(
    env: Any,
    model_file: Any,
    ep_meta: Any,
    widths: tuple[int, int],
    where: str,
    *,
    reset_first: bool = True,
) -> None:
    try:
        reset_to_model(env, model_file, ep_meta, reset_first=reset_first)
    except Exception as exc:  # MuJoCo's and robosuite's errors on a model they cannot load
        raise DemoFileError(
            f"{where}: its `model_file` or `ep_meta` does not load in the {type(env).__name__} "
            f"env of `env_args`: {type(exc).__name__}: {exc}"
        ) from None
    state_size = len(env.sim.get_state().flatten())
    states, actions = widths
    if states != state_size or actions != env.action_dim:
        raise DemoFileError(
            f"{where}: states of width {states} and actions of width {actions} do not fit the "
            f"env of `env_args` (state {state_size}, action {env.action_dim})"
        )


def write_atomically(out: Path, fill: Callable[[Any], None], source: Path) -> None:
    """Write the HDF5 file ``fill`` makes to ``out``, atomically and durably.

    The file is built in memory and its bytes written with plain writes
    (:func:`~robosuite_sa.durable.write_bytes`: temporary name, fsync, rename, fsync of the
    directory): HDF5 itself never meets a full disk, after which it fails to close its files
    and can crash the process even at exit. A full disk is then one clear error, and the
    temporary file is removed (``out``, if it existed, is unchanged).

    Raises:
        DiskFull: ``no space left on DIR``.
    """
    image = io.BytesIO()
    with h5py.File(image, "w") as f:
        fill(f)
    write_bytes(out, image.getbuffer(), what=f"{out} not written (from {source})")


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
        DemoFileError: for a source that is not a demo file of this package, or a demo that
            is damaged or does not fit its env (nothing is written then).
        InvalidConfig: for a ``valid_fraction`` outside [0, 1), a ``seed`` outside
            [0, 2**63), or an ``out`` that is empty,
            a directory, in a missing or unwritable directory, or ``source`` itself.
        DiskFull: if the disk filled while writing (no temporary file is left).
    """
    source = _check_path_text(source, "the demo file")
    if not 0.0 <= valid_fraction < 1.0:
        raise InvalidConfig(f"`valid_fraction` must be in [0, 1), got {valid_fraction}")
    seed = check_seed(seed)
    out = check_output_file(out, source)
    src = open_source(source)
    if reward_shaping is None:
        reward_shaping = bool(src.env_args["env_kwargs"].get("reward_shaping", False))
    env = make_env_from_env_args(src.env_args, reward_shaping=reward_shaping)
    demos = sorted(src.demos, key=demo_sort_key)
    train, valid = _split(demos, valid_fraction, seed)
    samples = 0

    with h5py.File(source, "r") as f:
        data_attrs = {a: f["data"].attrs[a] for a in ("env", "env_info", "repository_version")}

    def fill(f_out: Any) -> None:
        # The source is open only while a demo is read: HDF5 can crash closing a file that
        # was open while a write to another failed (a full disk gave a segmentation fault).
        nonlocal samples
        data = f_out.create_group("data")
        for name in demos:
            where = f"{source}: data/{name}"
            with h5py.File(source, "r") as f:
                recorded = _read_demo(f["data"][name])
            samples += _export_demo(env, recorded, data.create_group(name), where)
        data.attrs["total"] = samples
        data.attrs["env_args"] = json.dumps(src.env_args)
        data.attrs["object_layout"] = json.dumps(
            object_state_layout(env, env._get_observations(force_update=True))
        )
        for attr, value in data_attrs.items():
            data.attrs[attr] = value
        f_out.create_dataset("mask/train", data=np.array(train, dtype="S"))
        f_out.create_dataset("mask/valid", data=np.array(valid, dtype="S"))

    try:
        check_demos_fit(env, src)
        write_atomically(out, fill, source)
    finally:
        env.close()
    logger.info("exported %d demos (%d samples) to %s", len(demos), samples, out)
    return ExportResult(out, len(demos), samples, tuple(train), tuple(valid))


def _check_finite(values: dict[str, np.ndarray], where: str, what: str) -> None:
    for key, array in values.items():
        bad = ~np.isfinite(array)
        if bad.any():
            step = int(np.argwhere(bad)[0][0])
            raise DemoFileError(
                f"{where}: the recorded state of step {step} gives a non-finite `{what}/{key}`;"
                " the demo is damaged"
            )


_DEMO_ATTRS = ("model_file", "ep_meta", "mode", "assist_config", "success", "operator", "seed")


@dataclass(frozen=True)
class _Recorded:
    """One demo of the source, read whole: its datasets and attributes."""

    datasets: dict[str, np.ndarray]
    attrs: dict[str, Any]


def _read_demo(group: Any) -> _Recorded:
    return _Recorded(
        {name: group[name][()] for name in ("states", "actions", *SA_STREAMS)},
        {attr: group.attrs[attr] for attr in _DEMO_ATTRS if attr in group.attrs},
    )


def _export_demo(env: Any, src: _Recorded, dst: Any, where: str) -> int:
    """robomimic's ``extract_trajectory`` (``done_mode`` 2) for one demo; returns ``T``."""
    states = src.datasets["states"]
    actions = src.datasets["actions"]
    steps = len(actions)
    _reset_to_recorded(env, src, where)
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
    for prefix, rows in (("obs", obs), ("next_obs", next_obs)):
        stacked = _stack(rows)
        _check_finite(stacked, where, prefix)
        for key, values in stacked.items():
            dst.create_dataset(f"{prefix}/{key}", data=values)
    dst.create_dataset("actions", data=actions)
    dst.create_dataset("states", data=states)
    dst.create_dataset("rewards", data=np.array(rewards))
    dst.create_dataset("dones", data=np.array(dones, dtype=np.int64))
    for name in SA_STREAMS:
        dst.create_dataset(name, data=src.datasets[name])
    for attr, value in src.attrs.items():
        dst.attrs[attr] = value
    dst.attrs["num_samples"] = steps
    return steps
