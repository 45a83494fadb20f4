"""One episode's streams in memory, and their durable per-episode file.

A finished episode is written to ``DIR/episodes/ep_NNNNNN.hdf5`` before the next one starts:
written under a temporary name, flushed, fsync'd, renamed into place, and the directory entry
fsync'd. A crash at any moment leaves either the complete file or no file under the final
name (at most a stray ``.ep_NNNNNN.hdf5.tmp``, which the gatherer ignores and removes).

An episode file holds the same group as a ``data/demo_N`` of ``demo.hdf5`` (see
:mod:`robosuite_sa.collection.schema`), under the name ``episode``, and at its root the
session's ``env``, ``env_info`` and ``repository_version``, so that ``demo.hdf5`` can be
rebuilt from the episode files alone.
"""

from __future__ import annotations

import contextlib
import json
import logging
import os
import re
import signal
import threading
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import h5py
import numpy as np
from numpy.typing import ArrayLike, NDArray

from robosuite_sa.collection.schema import DemoFileError, check_demo_group
from robosuite_sa.durable import replacing

__all__ = [
    "EPISODE_GROUP",
    "Episode",
    "EpisodeBuffer",
    "atomic_write_hdf5",
    "episode_path",
    "interrupts_deferred",
    "list_episode_files",
    "read_session_attrs",
    "session_attrs_of",
    "write_episode",
]

logger = logging.getLogger(__name__)

EPISODE_GROUP = "episode"
"""Name of the demo group inside an episode file."""
_EPISODE_RE = re.compile(r"^ep_(\d{6,})\.hdf5$")


@contextlib.contextmanager
def interrupts_deferred() -> Iterator[None]:
    """Hold Ctrl-C and SIGTERM until the block ends, then deliver the first one caught.

    A finished episode's write (or an assembly) runs to its end instead of being thrown away.
    Python runs signal handlers in the main thread only, so outside it this does nothing.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    caught: list[int] = []

    def hold(signum: int, frame: Any) -> None:
        caught.append(signum)

    previous = {sig: signal.signal(sig, hold) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
    if caught:  # deliver it now, as it would have been: the handler, or the default action
        handler = previous[signal.Signals(caught[0])]
        if callable(handler):
            handler(caught[0], None)
        elif handler == signal.SIG_DFL:
            if caught[0] == signal.SIGINT:
                raise KeyboardInterrupt
            os.kill(os.getpid(), caught[0])


def atomic_write_hdf5(path: Path, fill: Callable[[Any], None]) -> Path:
    """Write an HDF5 file durably (:func:`~robosuite_sa.durable.replacing`): temporary name,
    fsync, rename, fsync of the directory.

    Args:
        path: the final file name; an existing file there is replaced atomically (readers see
            the old or the new file, never a mix).
        fill: called with the open ``h5py.File`` to write the content.

    Returns:
        ``path``.

    Raises:
        DiskFull: if the disk filled (``no space left on DIR``); the old file, if any, stays
            and the temporary one is removed.
    """
    path = Path(path)
    with replacing(path) as tmp:
        with h5py.File(tmp, "w") as f:
            fill(f)
            f.flush()
    return path


def episode_path(directory: Path, index: int) -> Path:
    """``directory/ep_NNNNNN.hdf5`` for episode ``index`` (1-based)."""
    return Path(directory) / f"ep_{index:06d}.hdf5"


def list_episode_files(directory: Path) -> list[tuple[int, Path]]:
    """The finished episode files in ``directory`` as ``(index, path)``, by index."""
    directory = Path(directory)
    if not directory.is_dir():
        return []
    found = []
    for entry in directory.iterdir():
        match = _EPISODE_RE.match(entry.name)
        if match and entry.is_file():
            found.append((int(match.group(1)), entry))
    return sorted(found)


def _strings(values: Any) -> NDArray[Any]:
    return np.array([str(v) for v in values], dtype=object)


@dataclass
class Episode:
    """One finished episode: what ``data/demo_N`` stores (see :mod:`~.schema`).

    ``states[t]`` is the state before ``actions[t]``; every per-step array has ``T`` rows.
    """

    model_file: str
    ep_meta: dict[str, Any]
    states: NDArray[np.float64]
    actions: NDArray[np.float64]
    human_actions: NDArray[np.float64]
    robot_actions: NDArray[np.float64]
    alpha: NDArray[np.float64]
    belief: NDArray[np.float64]
    goal_names: NDArray[Any]
    phase: NDArray[Any]
    intended_goal: NDArray[Any]
    rewards: NDArray[np.float64]
    dones: NDArray[np.int64]
    mode: str
    assist_config: dict[str, Any]
    success: bool
    operator: str
    seed: int
    goal_names_by_phase: dict[str, list[str]] = field(default_factory=dict)

    @property
    def num_samples(self) -> int:
        """``T``, the number of actions."""
        return len(self.actions)

    def write_group(self, group: Any) -> None:
        """Write the attributes and datasets into an open (empty) h5py group; every dataset
        with the Fletcher-32 checksum filter (a damaged byte fails the read)."""
        group.attrs["model_file"] = self.model_file
        group.attrs["ep_meta"] = json.dumps(self.ep_meta)
        group.attrs["num_samples"] = self.num_samples
        group.attrs["mode"] = self.mode
        group.attrs["assist_config"] = json.dumps(self.assist_config)
        group.attrs["success"] = bool(self.success)
        group.attrs["operator"] = self.operator
        group.attrs["seed"] = int(self.seed)
        for name in ("states", "actions", "human_actions", "robot_actions", "alpha", "rewards"):
            _checked_dataset(group, name, np.asarray(getattr(self, name), dtype=np.float64))
        _checked_dataset(group, "dones", np.asarray(self.dones, dtype=np.int64))
        belief = _checked_dataset(group, "belief", np.asarray(self.belief, dtype=np.float64))
        belief.attrs["goal_names_by_phase"] = json.dumps(self.goal_names_by_phase)
        belief.attrs["padding"] = "NaN beyond the step's number of goals"
        for name in ("goal_names", "phase", "intended_goal"):
            _checked_dataset(group, name, np.asarray(getattr(self, name), dtype=object))


def _checked_dataset(group: Any, name: str, data: NDArray[Any]) -> Any:
    """``group[name] = data`` with the Fletcher-32 checksum filter.

    Strings are stored as fixed-length UTF-8 (HDF5 filters no variable-length data; readers
    get bytes, as from h5py's variable-length strings, and ``.asstr()`` works alike). HDF5
    filters no empty dataset either: one without a goal column is written plain.
    """
    if data.dtype == object:
        encoded = np.array([str(v).encode("utf-8") for v in data.ravel()]).reshape(data.shape)
        width = max(encoded.dtype.itemsize if encoded.size else 1, 1)
        data = encoded.astype(h5py.string_dtype("utf-8", width))
    return group.create_dataset(name, data=data, fletcher32=data.size > 0)


def write_episode(path: Path, episode: Episode, session_attrs: Mapping[str, str]) -> Path:
    """Write ``episode`` durably to ``path`` (see the module docstring).

    Args:
        path: the episode file, normally :func:`episode_path`.
        episode: what to write.
        session_attrs: ``env``, ``env_info`` and ``repository_version`` of the session.

    Raises:
        DemoFileError: if ``path`` exists already (episode files are never overwritten).
    """
    path = Path(path)
    if path.exists():
        raise DemoFileError(f"{path} exists already; episode files are never overwritten")

    def fill(f: Any) -> None:
        for key, value in session_attrs.items():
            f.attrs[key] = value
        episode.write_group(f.create_group(EPISODE_GROUP))

    atomic_write_hdf5(path, fill)
    logger.info("episode of %d steps durable in %s", episode.num_samples, path)
    return path


def read_session_attrs(path: Path) -> dict[str, str]:
    """The session attributes (``env``, ``env_info``, ...) of an episode file, checked.

    Raises:
        DemoFileError: for an unreadable file, or one without the episode layout.
    """
    try:
        with h5py.File(path, "r") as f:
            attrs = session_attrs_of(f, f"episode file {path}")
            check_demo_group(f[EPISODE_GROUP], f"episode file {path}")
            return attrs
    except OSError as exc:
        raise DemoFileError(f"episode file {path} is not a readable HDF5 file: {exc}") from exc


def session_attrs_of(f: Any, where: str) -> dict[str, str]:
    """The session attributes of an open episode file, after checking that it has ``env``,
    ``env_info`` and the ``episode`` group.

    Raises:
        DemoFileError: naming ``where`` and what is missing.
    """
    missing = [k for k in ("env", "env_info") if k not in f.attrs]
    if EPISODE_GROUP not in f:
        missing.append(f"group `{EPISODE_GROUP}`")
    if missing:
        raise DemoFileError(f"{where} is missing {', '.join(missing)}")
    return {k: str(v) for k, v in f.attrs.items()}


class EpisodeBuffer:
    """Collects the shared-autonomy streams of one episode, step by step.

    Call :meth:`record` after every ``SharedAutonomyWrapper.step`` with the operator's action,
    the phase and intended goal read *before* the step, and the step's reward and info; then
    :meth:`finish` with the states and executed actions that ``DataCollectionWrapper`` kept.
    """

    def __init__(self) -> None:
        self.human_actions: list[NDArray[np.float64]] = []
        self.robot_actions: list[NDArray[np.float64]] = []
        self.executed: list[NDArray[np.float64]] = []
        self.alpha: list[float] = []
        self.beliefs: list[tuple[tuple[str, ...], NDArray[np.float64]]] = []
        self.phase: list[str] = []
        self.intended_goal: list[str] = []
        self.rewards: list[float] = []
        self.goal_names_by_phase: dict[str, list[str]] = {}

    def __len__(self) -> int:
        return len(self.alpha)

    def record(
        self,
        human_action: ArrayLike,
        phase: str,
        intended_goal: str,
        reward: float,
        info: Mapping[str, Any],
    ) -> None:
        """Append one step; ``info`` is the step's info dict (with ``info["assist"]``)."""
        assist = info["assist"]
        names = tuple(str(n) for n in assist["goal_names"])
        belief = np.array([assist["belief"][n] for n in names], dtype=np.float64)
        self.human_actions.append(np.array(human_action, dtype=np.float64))
        self.robot_actions.append(np.array(assist["robot_action"], dtype=np.float64))
        self.executed.append(np.array(assist["executed_action"], dtype=np.float64))
        self.alpha.append(float(assist["alpha"]))
        self.beliefs.append((names, belief))
        self.phase.append(str(phase))
        self.intended_goal.append(str(intended_goal))
        self.rewards.append(float(reward))
        self.goal_names_by_phase.setdefault(str(phase), list(names))

    def finish(
        self,
        *,
        states: ArrayLike,
        actions: ArrayLike,
        model_file: str,
        ep_meta: dict[str, Any],
        mode: str,
        assist_config: dict[str, Any],
        success: bool,
        operator: str,
        seed: int,
    ) -> Episode:
        """The finished :class:`Episode`.

        Args:
            states: ``T + 1`` states (the initial one and one after each action), as
                ``DataCollectionWrapper`` records them; the last is dropped, as robosuite's
                gatherer does, so that ``states[t]`` precedes ``actions[t]``.
            actions: the ``T`` executed actions ``DataCollectionWrapper`` recorded.

        Raises:
            DemoFileError: if the recorded lengths disagree (a bug, not a user error).
        """
        states = np.asarray(states, dtype=np.float64)
        actions = np.asarray(actions, dtype=np.float64)
        self._check_recorded(states, actions)
        steps = len(self)
        belief, goal_names = self._padded_beliefs()
        dones = np.zeros(steps, dtype=np.int64)
        if steps:
            dones[-1] = 1
        return Episode(
            model_file=model_file,
            ep_meta=ep_meta,
            states=states[:-1],
            actions=actions,
            human_actions=np.array(self.human_actions).reshape(steps, -1),
            robot_actions=np.array(self.robot_actions).reshape(steps, 3),
            alpha=np.array(self.alpha),
            belief=belief,
            goal_names=goal_names,
            phase=_strings(self.phase),
            intended_goal=_strings(self.intended_goal),
            rewards=np.array(self.rewards),
            dones=dones,
            mode=mode,
            assist_config=assist_config,
            success=success,
            operator=operator,
            seed=seed,
            goal_names_by_phase=dict(self.goal_names_by_phase),
        )

    def _check_recorded(self, states: NDArray[np.float64], actions: NDArray[np.float64]) -> None:
        """Raise unless the recorder kept one action per step (the executed one) and
        ``T + 1`` states."""
        steps = len(self)
        if len(actions) != steps or len(states) != steps + 1:
            raise DemoFileError(
                f"recorded lengths disagree: {len(states)} states, {len(actions)} actions, "
                f"{steps} assisted steps"
            )
        if steps and not np.allclose(actions, np.array(self.executed), atol=0.0, rtol=0.0):
            raise DemoFileError("DataCollectionWrapper's actions differ from the executed ones")

    def _padded_beliefs(self) -> tuple[NDArray[np.float64], NDArray[Any]]:
        """The per-step beliefs and goal names as ``(T, G)`` arrays, G the largest goal set:
        NaN and empty names beyond a step's own goals."""
        width = max((len(n) for n, _ in self.beliefs), default=0)
        belief = np.full((len(self), width), np.nan)
        goal_names = np.full((len(self), width), "", dtype=object)
        for t, (names, b) in enumerate(self.beliefs):
            belief[t, : len(b)] = b
            goal_names[t, : len(names)] = names
        return belief, goal_names
