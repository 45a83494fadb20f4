"""Fixtures of the fault tests: a small tmpfs to fill, and a few real episode files.

A full disk is a tmpfs of its own, mounted for the test (the machine's disks are never filled)
and filled to the last byte by :func:`fill`. Mounting needs root; without it the disk tests
are skipped here and run again, whole, in a user namespace where the test is root
(``test_disk_full.py::test_the_disk_cases_run_in_a_user_namespace_without_root``).
"""

from __future__ import annotations

import os
import shutil
import subprocess
from collections.abc import Callable, Iterator
from pathlib import Path

import pytest
from fault_helpers import HORIZON


def can_mount() -> bool:
    """Whether this process may mount a tmpfs (root, or root in a user namespace)."""
    return hasattr(os, "geteuid") and os.geteuid() == 0 and shutil.which("mount") is not None


@pytest.fixture
def small_disk(tmp_path: Path) -> Iterator[Callable[[int], Path]]:
    """``small_disk(kib)`` mounts a tmpfs of ``kib`` KiB in ``tmp_path`` and returns it;
    every one is unmounted after the test."""
    if not can_mount():
        pytest.skip("mounting a tmpfs needs root: the user-namespace test runs these cases")
    mounts: list[Path] = []

    def mount(kib: int) -> Path:
        target = tmp_path / f"disk{len(mounts)}"
        target.mkdir()
        done = subprocess.run(
            ["mount", "-t", "tmpfs", "-o", f"size={kib}k,mode=0755", "tmpfs", str(target)],
            capture_output=True,
            text=True,
        )
        if done.returncode != 0:
            pytest.skip(f"cannot mount a tmpfs here: {done.stderr.strip()}")
        mounts.append(target)
        return target

    yield mount
    for target in reversed(mounts):
        subprocess.run(["umount", "-l", str(target)], check=False)


@pytest.fixture(scope="session")
def reach_episodes(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A collection directory with two short ReachCube sim episodes (kept, gathered)."""
    from robosuite_sa.collection import CollectionSettings, Collector, build_env

    settings = CollectionSettings(task="ReachCube", device="sim", horizon=HORIZON, keep="all")
    env, env_info = build_env(settings)
    directory = tmp_path_factory.mktemp("faults") / "demos"
    try:
        Collector(directory, settings, env=env, env_info=env_info).run(2)
    finally:
        env.close()
    return directory
