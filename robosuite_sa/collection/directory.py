"""The collection directory's policy: what a new or resumed session may find there, its lock,
and the attempt (and so the seed) a resumed session goes on with."""

from __future__ import annotations

import logging
import os
from pathlib import Path

import h5py

from robosuite_sa.checks import SEED_LIMIT
from robosuite_sa.collection.episode_file import EPISODE_GROUP, list_episode_files
from robosuite_sa.collection.schema import DEMO_FILE, EPISODES_DIR, DemoFileError
from robosuite_sa.collection.settings import MANIFEST, CollectionSettings, read_manifest
from robosuite_sa.errors import DiskFull, InvalidConfig, disk_full, is_no_space
from robosuite_sa.locking import DirectoryLock, DirectoryLocked

__all__ = [
    "attempt_seed",
    "check_directory",
    "check_resumed_env",
    "lock_collection",
    "next_attempt",
]

logger = logging.getLogger(__name__)


def check_directory(directory: Path, settings: CollectionSettings, *, resume: bool) -> None:
    """Refuse a directory that does not suit the session, before anything is written.

    A new session needs a directory without a session (no manifest, episode files or
    ``demo.hdf5``); a resumed one needs a session there whose settings agree on
    :attr:`CollectionSettings.ENV_FIELDS` (one ``demo.hdf5`` holds one env and mode) and whose
    episode files are whole (checked as gather checks them: a damaged one would stop the
    session's final gather after the new episodes were collected).

    Raises:
        DemoFileError: naming what was found, and what to do instead.
    """
    episodes_dir = directory / EPISODES_DIR
    manifest = directory / MANIFEST
    if resume:
        if not manifest.is_file() and not list_episode_files(episodes_dir):
            raise DemoFileError(
                f"--resume: {directory} holds no collection session ({MANIFEST} "
                "and episode files are missing)"
            )
        if manifest.is_file():
            previous = CollectionSettings.from_dict(read_manifest(manifest)["settings"])
            differ = [
                f"{name} {getattr(previous, name)!r} (now {getattr(settings, name)!r})"
                for name in CollectionSettings.ENV_FIELDS
                if getattr(previous, name) != getattr(settings, name)
            ]
            if differ:
                raise DemoFileError(
                    f"--resume: the session in {directory} was collected with "
                    f"{', '.join(differ)}; one demo.hdf5 holds one env and mode"
                )
        from robosuite_sa.collection.gather import damaged_episodes

        damaged = damaged_episodes(episodes_dir)
        if damaged:
            raise DemoFileError(
                f"--resume: {len(damaged)} damaged episode file(s) in {episodes_dir}: "
                + "; ".join(reason for _, reason in damaged)
                + ". Move them away first (gather --skip-damaged rebuilds demo.hdf5 without them)"
            )
        return
    found = []
    if (directory / DEMO_FILE).exists():
        found.append(DEMO_FILE)
    if manifest.exists():
        found.append(MANIFEST)
    episodes = list_episode_files(episodes_dir)
    if episodes:
        found.append(f"{len(episodes)} episode file(s)")
    if found:
        raise DemoFileError(
            f"{directory} holds a collection already ({', '.join(found)}); continue it "
            "with --resume, rebuild demo.hdf5 with `robosuite-sa-collect gather "
            f"{directory}`, or choose another --directory"
        )


def check_resumed_env(directory: Path, env_name: str, env_info: str) -> None:
    """Refuse to resume a session recorded with another env (class or ``env_info``).

    Raises:
        DemoFileError: naming the env the manifest records.
    """
    manifest = directory / MANIFEST
    if not manifest.is_file():
        return
    data = read_manifest(manifest)
    if data["env_info"] != env_info or data["env"] != env_name:
        raise DemoFileError(
            f"--resume: {manifest} records env {data['env']} with other env_info than "
            f"this run's ({env_name}); one demo.hdf5 holds one env"
        )


def next_attempt(existing: list[tuple[int, Path]], base_seed: int) -> int:
    """The attempt a resumed session goes on with: one past the largest seed recorded in the
    ``existing`` episode files (attempt k runs with seed ``base_seed + k``)."""
    largest = -1
    for _, path in existing:
        try:
            with h5py.File(path, "r") as f:
                largest = max(largest, int(f[EPISODE_GROUP].attrs["seed"]) - base_seed)
        except (OSError, KeyError):
            logger.warning("cannot read the seed of %s", path)
    return largest + 1


def attempt_seed(base_seed: int, attempt: int) -> int:
    """The seed attempt ``attempt`` runs with, ``base_seed + attempt``.

    Raises:
        InvalidConfig: if it reaches 2**63 (its episode could not be written): before the
            episode runs, not after.
    """
    seed = base_seed + attempt
    if seed >= SEED_LIMIT:
        raise InvalidConfig(
            f"attempt {attempt} would run with seed {seed}, beyond 2**63 - 1: the session's "
            "seeds are used up; start another with a smaller --seed"
        )
    return seed


def lock_collection(directory: Path, purpose: str) -> DirectoryLock:
    """Create ``directory`` if needed and take its lock for ``purpose``.

    Raises:
        DemoFileError: if it is a file, cannot be created or written (unwritable, immutable).
        DirectoryLocked: if a live collector or gather holds it, naming its pid.
        DiskFull: if the disk is too full to write the lock file.
    """
    if directory.exists() and not directory.is_dir():
        raise DemoFileError(f"--directory {directory} is a file; give a directory")
    lock = DirectoryLock(directory, purpose)
    try:
        directory.mkdir(parents=True, exist_ok=True)
        lock.acquire()
        # an immutable or read-only directory may still let the lock file be opened: probe it
        probe = directory / f".write-test-{os.getpid()}"
        probe.write_bytes(b"")
        probe.unlink()
        return lock
    except (DirectoryLocked, DiskFull):
        raise
    except OSError as exc:
        lock.release()
        if is_no_space(exc):
            raise disk_full(directory, "cannot create it or its lock file") from None
        raise DemoFileError(
            f"--directory {directory} is not writable ({exc.strerror}); give a directory you "
            "can write"
        ) from exc
