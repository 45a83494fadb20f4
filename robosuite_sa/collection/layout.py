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
        belief     (T, G)     belief after each step over that step's goals, NaN-padded to G
        goal_names (T, G)     names of those goals ("" padding); attr goal_names_by_phase
        phase      (T,)       task phase before each step
        intended_goal (T,)    the goal the task wanted before each step
        rewards    (T,), dones (T,)  for robomimic-style loaders

Every per-step dataset has the length of ``actions``.
"""

from __future__ import annotations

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
    "check_demo_group",
    "check_hdf5",
    "demo_sort_key",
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
