"""Assemble ``DIR/demo.hdf5`` from the durable episode files in ``DIR/episodes``.

The assembled file is always rebuilt from the episode files (never patched in place) and
replaces the old one atomically (:func:`~robosuite_sa.collection.episode_file.atomic_write_hdf5`),
so an interrupted gather leaves the previous ``demo.hdf5`` intact. An existing ``demo.hdf5``
is replaced only if every demo it holds came from an episode file that the new one keeps;
otherwise :class:`~robosuite_sa.collection.schema.DemoFileError` says which demos would be
lost, and nothing is written.

Every episode file is checked as playback checks a demo
(:func:`~robosuite_sa.collection.schema.check_demo`: layout, values, checksums, the states'
width against its model, and the session's ``env_info``) before anything is written. A damaged
one stops the gather, naming it and what is wrong; with ``skip_damaged`` (``--skip-damaged``)
it is left out, left on disk and reported.
"""

from __future__ import annotations

import datetime
import json
import logging
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

from robosuite_sa.collection.episode_file import (
    EPISODE_GROUP,
    atomic_write_hdf5,
    list_episode_files,
    session_attrs_of,
)
from robosuite_sa.collection.schema import (
    DEMO_FILE,
    EPISODES_DIR,
    DemoFileError,
    check_demo,
    check_hdf5,
)
from robosuite_sa.errors import unknown_name

__all__ = [
    "KEEP_POLICIES",
    "GatherResult",
    "Keep",
    "check_episode_file",
    "check_keep",
    "damaged_episodes",
    "describe",
    "gather",
    "robomimic_env_args",
]

logger = logging.getLogger(__name__)

Keep = Literal["success", "all"]
KEEP_POLICIES: tuple[str, ...] = ("success", "all")
"""Which finished episodes go into ``demo.hdf5``: successful ones (robosuite's rule) or all."""


def check_keep(keep: str) -> Keep:
    """``keep`` if it is one of :data:`KEEP_POLICIES`, else UnknownName listing them."""
    if keep not in KEEP_POLICIES:
        raise unknown_name("keep policy", keep, KEEP_POLICIES)
    return keep  # type: ignore[return-value]


@dataclass(frozen=True)
class GatherResult:
    """What a gather did."""

    path: Path | None
    """The written ``demo.hdf5``; None when no episode qualified (nothing written)."""
    demos: int
    """Demos in the file."""
    episodes: int
    """Readable episode files found."""
    skipped_unsuccessful: int
    """Episode files left out by the ``success`` policy."""
    damaged: tuple[Path, ...]
    """Damaged episode files left out (with ``skip_damaged``; left on disk)."""
    removed_partial: tuple[Path, ...]
    """Temporary files of interrupted writes, removed."""
    damage: tuple[str, ...] = ()
    """What is wrong with each of ``damaged``, in its order."""


def robomimic_env_args(
    env: str, env_info: str, repository_version: str, env_kwargs: str | None = None
) -> str:
    """robomimic's ``env_args`` JSON (EnvType 1 = robosuite) for the session's env.

    ``env_kwargs`` (JSON) is every argument the env was made with, when the session recorded
    it; else ``env_info``'s (robosuite's ``robots`` and ``controller_configs``).
    """
    source = env_kwargs if env_kwargs is not None else env_info
    kwargs = {k: v for k, v in json.loads(source).items() if k != "env_name"}
    return json.dumps(
        {"env_name": env, "env_version": repository_version, "type": 1, "env_kwargs": kwargs}
    )


def _remove_partials(directory: Path, episodes: Path) -> list[Path]:
    removed = []
    for folder in (directory, episodes):
        if not folder.is_dir():
            continue
        for tmp in folder.glob(".*.hdf5.tmp"):
            tmp.unlink(missing_ok=True)
            removed.append(tmp)
            logger.warning("removed %s, left by an interrupted write", tmp)
    return removed


def _existing_sources(path: Path) -> list[tuple[str, str | None]]:
    """``(demo, episode file name or None)`` for every demo of an existing ``demo.hdf5``."""
    import h5py

    check_hdf5(path)  # a damaged or foreign file is never replaced silently
    with h5py.File(path, "r") as f:
        return [(name, f["data"][name].attrs.get("episode")) for name in f["data"]]


def gather(
    directory: str | Path,
    keep: Keep = "success",
    *,
    lock: bool = True,
    skip_damaged: bool = False,
) -> GatherResult:
    """Rebuild ``directory/demo.hdf5`` from ``directory/episodes/ep_*.hdf5``.

    Args:
        directory: the collection directory.
        keep: ``success``: only successful episodes (robosuite's rule); ``all``: every one.
        lock: take the directory's lock for the gather (a collector that holds it passes
            False); while a live collector holds it, nothing is touched: its temporary files
            are its own.
        skip_damaged: leave damaged episode files out (and report them) instead of refusing.

    Returns:
        What was written and skipped.

    Raises:
        DemoFileError: if ``directory`` is no collection directory, an episode file is damaged
            (without ``skip_damaged``), the episode files disagree on the env, or an existing
            ``demo.hdf5`` would lose demos (or is foreign or damaged); nothing is written then.
        DiskFull: if the disk filled; the old ``demo.hdf5`` stays, no temporary file is left.
        UnknownName: for an unknown ``keep``.
        DirectoryLocked: while a live collector (or another gather) holds the directory.
    """
    keep = check_keep(keep)
    directory = Path(directory)
    if not directory.is_dir():
        raise DemoFileError(f"{directory}: no such collection directory")
    _check_is_collection(directory)
    if not lock:
        return _gather(directory, keep, skip_damaged)
    from robosuite_sa.locking import DirectoryLock, DirectoryLocked

    try:
        with DirectoryLock(directory, "gather"):
            return _gather(directory, keep, skip_damaged)
    except DirectoryLocked as exc:
        raise DirectoryLocked(
            f"{exc}; a collector rebuilds demo.hdf5 itself when it ends, so gather is needed "
            "only after a crash"
        ) from None
    except PermissionError as exc:
        raise DemoFileError(f"{directory} is not writable: {exc.strerror}") from exc


def _check_is_collection(directory: Path) -> None:
    """Refuse a directory without ``episodes/`` or ``collection.json`` (a study's, say)."""
    from robosuite_sa.collection.settings import MANIFEST

    if (directory / EPISODES_DIR).is_dir() or (directory / MANIFEST).is_file():
        return
    hint = "give the directory robosuite-sa-collect --directory wrote"
    if (directory / "run.json").is_file() or (directory / "episodes.jsonl").is_file():
        hint = (
            "it holds a study (run.json, episodes.jsonl): `robosuite-sa-study --resume "
            f"{directory}` finishes one"
        )
    raise DemoFileError(
        f"{directory} is not a collection directory (it has no {EPISODES_DIR}/ and no "
        f"{MANIFEST}); {hint}"
    )


def _gather(directory: Path, keep: Keep, skip_damaged: bool) -> GatherResult:
    import robosuite

    episodes_dir = directory / EPISODES_DIR
    removed = _remove_partials(directory, episodes_dir)
    readable, damaged = _read_episodes(episodes_dir)
    if damaged and not skip_damaged:
        raise DemoFileError(
            f"{len(damaged)} damaged episode file(s) in {episodes_dir}, so nothing was written: "
            + "; ".join(reason for _, reason in damaged)
            + f". Move them away, or `robosuite-sa-collect gather {directory} --skip-damaged` "
            "leaves them out"
        )
    for _, reason in damaged:
        logger.error("skipping a damaged episode file: %s", reason)
    _check_one_env(readable, episodes_dir)
    chosen = [(p, a) for p, a, ok in readable if ok or keep == "all"]
    skipped = len(readable) - len(chosen)
    out = directory / DEMO_FILE
    if out.exists():
        _check_nothing_lost(out, chosen, episodes_dir, keep)
    paths, reasons = tuple(p for p, _ in damaged), tuple(r for _, r in damaged)
    if not chosen:
        logger.warning("no episode in %s qualifies (keep=%s); nothing written", episodes_dir, keep)
        return GatherResult(None, 0, len(readable), skipped, paths, tuple(removed), reasons)
    session = chosen[0][1]
    version = session.get("repository_version", robosuite.__version__)
    atomic_write_hdf5(out, lambda f: _fill_demo(f, chosen, session, version))
    logger.info("wrote %s: %d demos from %d episode files", out, len(chosen), len(readable))
    return GatherResult(out, len(chosen), len(readable), skipped, paths, tuple(removed), reasons)


def check_episode_file(path: Path) -> tuple[dict[str, str], bool]:
    """Check one episode file as playback checks a demo; its session attributes and success.

    Raises:
        DemoFileError: naming the file and what is wrong with it.
    """
    import h5py

    where = f"episode file {path}"
    try:
        with h5py.File(path, "r") as f:
            attrs = session_attrs_of(f, where)
            _check_session_json(attrs, where)
            group = f[EPISODE_GROUP]
            check_demo(group, where)
            return attrs, bool(group.attrs["success"])
    except (OSError, KeyError, RuntimeError) as exc:  # h5py on damaged objects
        raise DemoFileError(f"{where} is damaged or not HDF5: {exc}") from exc


def _check_session_json(attrs: dict[str, str], where: str) -> None:
    """``env_info`` (and ``env_kwargs``, if there) are JSON objects; ``env_info`` names the
    env, as playback needs it to."""
    for key in ("env_info", "env_kwargs"):
        if key not in attrs:
            continue
        try:
            value = json.loads(attrs[key])
        except ValueError as exc:
            raise DemoFileError(f"{where}: attribute `{key}` is not JSON: {exc}") from None
        if not isinstance(value, dict) or (key == "env_info" and "env_name" not in value):
            raise DemoFileError(f"{where}: attribute `{key}` does not name an env (`env_name`)")


def damaged_episodes(episodes_dir: Path) -> list[tuple[Path, str]]:
    """The damaged episode files of ``episodes_dir`` and what is wrong with each."""
    return _read_episodes(episodes_dir)[1]


def _read_episodes(
    episodes_dir: Path,
) -> tuple[list[tuple[Path, dict[str, str], bool]], list[tuple[Path, str]]]:
    """The episode files as ``(path, session attributes, success)``, and the damaged ones
    with what is wrong with them."""
    readable: list[tuple[Path, dict[str, str], bool]] = []
    damaged: list[tuple[Path, str]] = []
    for _, path in list_episode_files(episodes_dir):
        try:
            attrs, success = check_episode_file(path)
        except DemoFileError as exc:
            damaged.append((path, str(exc)))
            continue
        readable.append((path, attrs, success))
    return readable, damaged


def _check_one_env(
    readable: Sequence[tuple[Path, dict[str, str], bool]], episodes_dir: Path
) -> None:
    """Refuse episode files from different envs or env settings (one demo.hdf5, one env)."""
    envs = {(a["env"], a["env_info"]) for _, a, _ in readable}
    if len(envs) > 1:
        by_env: dict[str, list[str]] = {}
        for path, attrs, _ in readable:
            by_env.setdefault(attrs["env"], []).append(path.name)
        raise DemoFileError(
            f"the episode files in {episodes_dir} come from different envs or env settings "
            f"({json.dumps(by_env)}); one demo.hdf5 holds one env: move the others away"
        )


def _check_nothing_lost(
    out: Path, chosen: Sequence[tuple[Path, dict[str, str]]], episodes_dir: Path, keep: Keep
) -> None:
    """Refuse to rebuild ``out`` if a demo in it would not come back from ``chosen``."""
    kept_names = {p.name for p, _ in chosen}
    lost = [
        f"{demo} ({source or 'no `episode` attribute'})"
        for demo, source in _existing_sources(out)
        if source not in kept_names
    ]
    if lost:
        raise DemoFileError(
            f"{out} exists and rebuilding it from {episodes_dir} with keep={keep!r} would "
            f"drop {', '.join(lost)}; move it away or gather with --keep all"
        )


def _fill_demo(
    f: Any, chosen: Sequence[tuple[Path, dict[str, str]]], session: dict[str, str], version: str
) -> None:
    """Write robosuite's demo layout into the open file ``f``: ``data/demo_N`` copied from
    the chosen episode files, and the session's attributes on ``data``."""
    import h5py

    data = f.create_group("data")
    total = 0
    for number, (path, _) in enumerate(chosen, start=1):
        with h5py.File(path, "r") as src:
            name = f"demo_{number}"
            src.copy(src[EPISODE_GROUP], data, name=name)
            data[name].attrs["episode"] = path.name
            total += int(data[name].attrs["num_samples"])
    now = datetime.datetime.now()
    data.attrs["date"] = f"{now.month}-{now.day}-{now.year}"
    data.attrs["time"] = f"{now.hour}:{now.minute}:{now.second}"
    data.attrs["repository_version"] = version
    data.attrs["env"] = session["env"]
    data.attrs["env_info"] = session["env_info"]
    data.attrs["env_args"] = robomimic_env_args(
        session["env"], session["env_info"], version, session.get("env_kwargs")
    )
    data.attrs["total"] = total


def describe(result: GatherResult) -> Sequence[str]:
    """Lines for the user about a gather."""
    lines = []
    if result.path is None:
        lines.append(f"no demo.hdf5 written: none of {result.episodes} episode(s) qualifies")
    else:
        lines.append(f"{result.path}: {result.demos} demo(s) from {result.episodes} episode(s)")
    if result.skipped_unsuccessful:
        lines.append(
            f"{result.skipped_unsuccessful} unsuccessful episode(s) left out "
            "(kept on disk; --keep all includes them)"
        )
    reasons = result.damage or tuple(str(p) for p in result.damaged)
    for reason in reasons:
        lines.append(f"damaged episode file left out (kept on disk): {reason}")
    for path in result.removed_partial:
        lines.append(f"removed a partial write: {path}")
    return lines
