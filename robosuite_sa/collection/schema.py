"""The demonstration file's layout, and the checks that turn a bad file into a clear error.

``demo.hdf5`` follows robosuite's ``collect_human_demonstrations.py`` layout, with the
shared-autonomy streams added to every demo::

    data                      group; attrs env, env_info (JSON), date, time,
                              repository_version, total, env_args (robomimic's JSON)
    data/demo_N               group, N = 1, 2, ...; attrs model_file (the episode's XML),
                              ep_meta (JSON), num_samples, mode, assist_config (JSON),
                              success, operator, seed, episode (source file name)
        states     (T, S)     flattened MuJoCo state *before* each action
        actions    (T, A)     executed (blended) env actions: replaying them reproduces states
        human_actions (T, A)  the operator's env action, before assistance
        robot_actions (T, 3)  the robot's translation action, in the env action's (base) frame
        alpha      (T,)       arbitration weight used at each step
        belief     (T, G)     belief after each step over that step's goals, NaN-padded to G;
                              attr goal_names_by_phase
        goal_names (T, G)     names of those goals ("" padding)
        phase      (T,)       task phase before each step
        intended_goal (T,)    the goal the task wanted before each step
        rewards    (T,), dones (T,)  for robomimic-style loaders

Every per-step dataset has the length of ``actions``. Every dataset is written with HDF5's
Fletcher-32 checksum filter, so a flipped bit fails its read, naming the dataset (files
written before the filter have none and read as before); the string datasets are therefore
fixed-length UTF-8 (HDF5 filters no variable-length data), read as bytes like before.

:func:`check_demo` is the check every reader applies to a demo before using it (playback,
gather, export): the layout, the values, and the states' width against the demo's own model.
"""

from __future__ import annotations

import functools
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from robosuite_sa.errors import RobosuiteSAError

__all__ = [
    "DATA_ATTRS",
    "DEMO_ATTRS",
    "DEMO_FILE",
    "EPISODES_DIR",
    "STEP_DATASETS",
    "DemoFileError",
    "DemoFileSummary",
    "check_demo",
    "check_demo_group",
    "check_demo_model",
    "check_demo_values",
    "check_hdf5",
    "demo_sort_key",
    "model_state_size",
    "read_dataset",
]

DEMO_FILE = "demo.hdf5"
"""The assembled file in the collection directory."""
EPISODES_DIR = "episodes"
"""Sub-directory of the collection directory holding one durable file per finished episode."""

DATA_ATTRS: tuple[str, ...] = ("env", "env_info", "date", "time", "repository_version")
"""Attributes of the ``data`` group (robosuite's)."""
DEMO_ATTRS: tuple[str, ...] = (
    "model_file",
    "mode",
    "assist_config",
    "success",
    "operator",
    "seed",
)
"""Attributes every ``data/demo_N`` group has."""
STEP_DATASETS: tuple[str, ...] = (
    "states",
    "actions",
    "human_actions",
    "robot_actions",
    "alpha",
    "belief",
    "goal_names",
    "phase",
    "intended_goal",
    "rewards",
    "dones",
)
"""Datasets every ``data/demo_N`` group has, each with one row per action."""


class DemoFileError(RobosuiteSAError, ValueError):
    """A demonstration file is unreadable, foreign, or lacks part of the layout."""


@dataclass(frozen=True)
class DemoFileSummary:
    """What a checked demo file holds."""

    path: Path
    env: str
    demos: tuple[str, ...]
    steps: tuple[int, ...]


def demo_sort_key(name: str) -> tuple[int, str]:
    """Order ``demo_2`` before ``demo_10`` (numeric suffix), anything else after."""
    prefix, _, number = name.rpartition("_")
    return (int(number), prefix) if number.isdigit() else (1 << 62, name)


def _missing(names: Sequence[str], present: Any) -> list[str]:
    return [n for n in names if n not in present]


def check_demo_group(group: Any, where: str) -> int:
    """Check one demo group (``data/demo_N`` or an episode file's ``episode``).

    Args:
        group: an open h5py group.
        where: how to name it in messages (``"demo.hdf5: data/demo_3"``).

    Returns:
        The number of steps ``T``.

    Raises:
        DemoFileError: naming every missing attribute and dataset, or the first dataset whose
            length differs from ``actions``.
    """
    import h5py

    if not isinstance(group, h5py.Group):
        raise DemoFileError(f"{where} is not an HDF5 group")
    missing = [f"attribute `{a}`" for a in _missing(DEMO_ATTRS, group.attrs)]
    missing += [f"dataset `{d}`" for d in _missing(STEP_DATASETS, group)]
    if missing:
        raise DemoFileError(f"{where} is missing {', '.join(missing)}")
    steps = len(group["actions"])
    if steps == 0:
        raise DemoFileError(f"{where} has an empty `actions` dataset")
    for name in STEP_DATASETS:
        dataset = group[name]
        if not isinstance(dataset, h5py.Dataset):
            raise DemoFileError(f"{where}: `{name}` is not a dataset")
        if len(dataset) != steps:
            raise DemoFileError(
                f"{where}: `{name}` has {len(dataset)} rows but `actions` has {steps}"
            )
    return steps


def check_hdf5(path: str | Path) -> DemoFileSummary:
    """Open ``path`` and check it against the layout of this module.

    Raises:
        DemoFileError: if the file does not exist, is not HDF5 (or is truncated), has no
            ``data`` group, lacks one of :data:`DATA_ATTRS`, has no demos, or a demo lacks
            part of its layout; the message names the file and what is missing.
    """
    import h5py

    path = Path(path)
    if path.is_dir():
        hint = (
            " (a collection directory's file is DIR/demo.hdf5)"
            if (path / "demo.hdf5").is_file()
            else ""
        )
        raise DemoFileError(f"{path} is a directory, not a demo file{hint}")
    if not path.is_file():
        raise DemoFileError(f"{path}: no such file")
    try:
        f = h5py.File(path, "r")
    except OSError as exc:
        raise DemoFileError(
            f"{path} is not a readable HDF5 file (corrupt or truncated): {exc}"
        ) from exc
    with f:
        try:
            return _check_open_file(f, path)
        except (OSError, KeyError, RuntimeError) as exc:  # h5py's errors on damaged objects
            raise DemoFileError(f"{path} is damaged: {exc}") from exc


def _check_open_file(f: Any, path: Path) -> DemoFileSummary:
    if "data" not in f:
        top = ", ".join(sorted(f.keys())) or "nothing"
        raise DemoFileError(
            f"{path} is not a robosuite demonstration file: it has no `data` group "
            f"(top level holds {top})"
        )
    data = f["data"]
    missing = _missing(DATA_ATTRS, data.attrs)
    if missing:
        raise DemoFileError(
            f"{path}: `data` is missing attribute(s) {', '.join(f'`{m}`' for m in missing)}"
        )
    demos = sorted((k for k in data if k.startswith("demo_")), key=demo_sort_key)
    if not demos:
        raise DemoFileError(f"{path}: `data` holds no demo_N groups")
    steps = tuple(check_demo_group(data[d], f"{path}: data/{d}") for d in demos)
    return DemoFileSummary(path=path, env=str(data.attrs["env"]), demos=tuple(demos), steps=steps)


#: ``(dimensions, kind)`` of every per-step dataset: ``f`` real numbers (finite), ``b``
#: booleans or integers, ``s`` strings.
_STEP_KINDS: dict[str, tuple[int, str]] = {
    "states": (2, "f"),
    "actions": (2, "f"),
    "human_actions": (2, "f"),
    "robot_actions": (2, "f"),
    "alpha": (1, "f"),
    "belief": (2, "f"),
    "goal_names": (2, "s"),
    "phase": (1, "s"),
    "intended_goal": (1, "s"),
    "rewards": (1, "f"),
    "dones": (1, "b"),
}


#: The action streams whose values :func:`check_demo_values` bounds, and the bound: env actions
#: are in [-1, 1] per axis, and nothing a device or the blend gives comes near 10.
ACTION_STREAMS = ("actions", "human_actions", "robot_actions")
ACTION_BOUND = 10.0


def check_demo_values(group: Any, where: str) -> None:
    """Check what a demo's datasets hold, after :func:`check_demo_group` checked its layout.

    Every per-step dataset has its number of dimensions and kind (numbers, flags, strings);
    states, actions and every numeric stream are finite (``belief`` is NaN exactly where
    ``goal_names`` pads, and in [0, 1] elsewhere; ``alpha`` is in [0, 1]); ``ep_meta`` (if
    present) and ``assist_config`` are JSON objects and ``model_file`` is MuJoCo XML.

    Raises:
        DemoFileError: naming the demo and the first dataset or attribute that is wrong.
    """
    for name, (ndim, kind) in _STEP_KINDS.items():
        _check_dataset(group, name, ndim, kind, where)
    _check_demo_attrs(group, where)


def _check_dataset(group: Any, name: str, ndim: int, kind: str, where: str) -> None:
    """``group[name]`` has ``ndim`` dimensions and holds ``kind`` (``s`` strings, ``b`` flags,
    else finite numbers; see :func:`check_demo_values` for ``belief`` and ``alpha``)."""
    import numpy as np

    dataset = group[name]
    if dataset.ndim != ndim:
        raise DemoFileError(
            f"{where}: `{name}` has {dataset.ndim} dimension(s) (shape {dataset.shape}); "
            f"it must have {ndim}"
        )
    dtype = dataset.dtype
    if kind == "s":
        if dtype.kind not in "SUO":
            raise DemoFileError(f"{where}: `{name}` must hold strings, it holds {dtype}")
        read_dataset(dataset, where)  # its checksum
        return
    if kind == "b":
        if dtype.kind not in "biu":
            raise DemoFileError(f"{where}: `{name}` must hold flags, it holds {dtype}")
        read_dataset(dataset, where)
        return
    if dtype.kind not in "fiu":
        raise DemoFileError(f"{where}: `{name}` must hold numbers, it holds {dtype}")
    values = np.asarray(read_dataset(dataset, where), dtype=np.float64)
    bad = ~np.isfinite(values)
    if name == "belief":
        names = np.asarray(read_dataset(group["goal_names"], where))
        if names.shape != values.shape:
            raise DemoFileError(
                f"{where}: `belief` has shape {values.shape} but `goal_names` {names.shape}"
            )
        padding = np.vectorize(lambda x: len(x) == 0, otypes=[bool])(names)
        bad = np.where(padding, ~np.isnan(values), bad)
        values = np.where(padding, 0.0, values)
    if bad.any():
        row = int(np.argwhere(bad)[0][0])
        raise DemoFileError(
            f"{where}: `{name}` holds {int(bad.sum())} NaN or infinite value(s) (first at "
            f"step {row}); the demo is damaged"
        )
    if name in ("alpha", "belief") and ((values < 0) | (values > 1)).any():
        raise DemoFileError(f"{where}: `{name}` holds values outside [0, 1]")
    if name in ACTION_STREAMS and values.size and np.abs(values).max() > ACTION_BOUND:
        step = int(np.argwhere(np.abs(values) > ACTION_BOUND)[0][0])
        raise DemoFileError(
            f"{where}: `{name}` holds {np.abs(values).max():.3g} (first beyond "
            f"{ACTION_BOUND:g} at step {step}); env actions stay in [-1, 1] (devices and the "
            "controller clip them), so the demo is damaged"
        )


def _check_demo_attrs(group: Any, where: str) -> None:
    """``ep_meta`` (if present) and ``assist_config`` are JSON objects; ``model_file`` is XML."""
    import json

    for attr in ("ep_meta", "assist_config"):
        if attr not in group.attrs:
            continue
        try:
            value = json.loads(_attr_text(group.attrs[attr]))
        except (ValueError, TypeError) as exc:
            raise DemoFileError(f"{where}: attribute `{attr}` is not JSON: {exc}") from exc
        if not isinstance(value, dict):
            raise DemoFileError(f"{where}: attribute `{attr}` is not a JSON object")
    model = _attr_text(group.attrs["model_file"]).lstrip()
    if not model.startswith("<"):
        raise DemoFileError(f"{where}: attribute `model_file` is not MuJoCo XML")


def _attr_text(value: Any) -> str:
    if isinstance(value, bytes):
        return value.decode("utf-8", errors="replace")
    if not isinstance(value, str):
        raise TypeError(f"expected a string, got {type(value).__name__}")
    return value


def read_dataset(dataset: Any, where: str) -> Any:
    """All of ``dataset``; a read that fails (a Fletcher-32 checksum that does not match, a
    damaged chunk) is a DemoFileError naming the dataset.

    Raises:
        DemoFileError: ``{where}: `{name}` is damaged (...)``.
    """
    try:
        return dataset[()]
    except (OSError, RuntimeError) as exc:  # h5py's errors on a damaged chunk or checksum
        name = str(dataset.name).rsplit("/", 1)[-1]
        reason = (
            "its Fletcher-32 checksum does not match"
            if "filter" in str(exc).lower() or "checksum" in str(exc).lower()
            else str(exc)
        )
        raise DemoFileError(
            f"{where}: `{name}` is damaged ({reason}); the file is damaged"
        ) from exc


#: MuJoCo joint types and their ``(qpos, qvel)`` sizes.
_JOINT_SIZES = {"free": (7, 6), "ball": (4, 3), "slide": (1, 1), "hinge": (1, 1)}
#: Elements that make joints MuJoCo's compiler adds (the quick count cannot see them).
_GENERATORS = ("include", "composite", "flexcomp", "replicate", "attach", "frame")


@functools.lru_cache(maxsize=16)  # the episodes of a session share their model
def model_state_size(model_file: str) -> int:
    """The size of MuJoCo's flattened state (time, qpos, qvel) of a model's XML.

    robosuite's ``model_file`` is one XML with every joint written out, so its joints are
    counted from the XML (milliseconds, no meshes loaded). A model where the compiler would add
    joints or set their types (``include``, ``composite``, a ``default`` joint type) is compiled
    with MuJoCo instead.

    Raises:
        DemoFileError: if the XML does not parse, is not a MuJoCo model, or does not compile.
    """
    import xml.etree.ElementTree as ET

    try:
        root = ET.fromstring(model_file)
    except ET.ParseError as exc:
        raise DemoFileError(f"attribute `model_file` is not well-formed XML ({exc})") from None
    if root.tag != "mujoco":
        raise DemoFileError(f"attribute `model_file` is not MuJoCo XML (its root is <{root.tag}>)")
    worldbody = root.find("worldbody")
    defaults_set_type = any(j.get("type") for d in root.iter("default") for j in d.iter("joint"))
    if (
        worldbody is None
        or defaults_set_type
        or any(root.find(f".//{tag}") is not None for tag in _GENERATORS)
    ):
        return _compiled_state_size(model_file)
    nq = nv = 0
    for element in worldbody.iter():
        if element.tag == "freejoint":
            kind = "free"
        elif element.tag == "joint":
            kind = element.get("type", "hinge")
        else:
            continue
        if kind not in _JOINT_SIZES:
            raise DemoFileError(f"attribute `model_file` has a joint of unknown type {kind!r}")
        q, v = _JOINT_SIZES[kind]
        nq, nv = nq + q, nv + v
    return 1 + nq + nv


def _compiled_state_size(model_file: str) -> int:
    import mujoco
    from robosuite.environments.base import MujocoEnv

    try:  # robosuite's own path fix for a model saved on another machine
        xml = MujocoEnv.edit_model_xml(None, model_file)  # type: ignore[arg-type]
        model = mujoco.MjModel.from_xml_string(xml)
    except Exception as exc:  # MuJoCo's compiler errors are ValueErrors; ET's ParseError too
        raise DemoFileError(f"attribute `model_file` does not compile in MuJoCo: {exc}") from None
    return 1 + int(model.nq) + int(model.nv)


def check_demo_model(group: Any, where: str) -> None:
    """``states`` has the width of the demo's own model's state, and ``actions`` that of
    ``human_actions`` (both are env actions).

    Raises:
        DemoFileError: naming the demo and what does not fit.
    """
    try:
        size = model_state_size(_attr_text(group.attrs["model_file"]))
    except DemoFileError as exc:
        raise DemoFileError(f"{where}: {exc}") from None
    except TypeError as exc:
        raise DemoFileError(f"{where}: attribute `model_file` is not a string: {exc}") from None
    states = group["states"].shape[1]
    if states != size:
        raise DemoFileError(
            f"{where}: `states` has {states} columns but its `model_file`'s state has {size} "
            "(time, qpos, qvel); the demo is damaged or from another model"
        )
    actions, human = group["actions"].shape[1], group["human_actions"].shape[1]
    if actions != human:
        raise DemoFileError(
            f"{where}: `actions` has {actions} columns but `human_actions` {human}; both are "
            "the env's action"
        )


def check_demo(group: Any, where: str) -> int:
    """Every check a demo passes before it is played back, gathered or exported: its layout
    (:func:`check_demo_group`), its values (:func:`check_demo_values`, which also reads every
    dataset's checksum) and its model (:func:`check_demo_model`).

    Returns:
        The number of steps ``T``.

    Raises:
        DemoFileError: naming ``where`` and the first thing that is wrong.
    """
    steps = check_demo_group(group, where)
    check_demo_values(group, where)
    check_demo_model(group, where)
    return steps
