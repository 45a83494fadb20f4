"""Fixtures for the collection tests: one ReachCube env, two sim episodes collected once, and
small tmpfs file systems to fill (root only)."""

from __future__ import annotations

import os
import subprocess
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import pytest

from robosuite_sa.collection import CollectionSettings, Collector, build_env

#: Short episodes: the scripted operator reaches the green cube in about 25 steps.
SIM_SETTINGS = CollectionSettings(task="ReachCube", mode="aligned", device="sim", horizon=60)


@pytest.fixture(scope="session")
def reach_env() -> Iterator[tuple[Any, str]]:
    """One headless ReachCube/Panda env and its env_info, shared by the collectors."""
    env, env_info = build_env(SIM_SETTINGS)
    yield env, env_info
    env.close()


@pytest.fixture(scope="session")
def sim_collection(
    tmp_path_factory: pytest.TempPathFactory, reach_env: tuple[Any, str]
) -> tuple[Path, Any]:
    """A directory with two sim episodes and their demo.hdf5, and the run's report."""
    directory = tmp_path_factory.mktemp("sim") / "demos"
    env, env_info = reach_env
    collector = Collector(directory, SIM_SETTINGS, env=env, env_info=env_info)
    report = collector.run(2, max_attempts=4)
    return directory, report


@pytest.fixture(scope="session")
def playback_env(sim_collection: tuple[Path, Any]) -> Iterator[Any]:
    """An env made only from the file's env_info, as robosuite's playback script does."""
    import h5py

    from robosuite_sa.collection import make_playback_env

    directory, _ = sim_collection
    with h5py.File(directory / "demo.hdf5", "r") as f:
        env = make_playback_env(f["data"].attrs)
    yield env
    env.close()


@pytest.fixture
def mount_tmpfs(tmp_path: Path) -> Iterator[Callable[..., Path]]:
    """Mount small tmpfs file systems under ``tmp_path`` (root only); unmounted after."""
    mounted: list[Path] = []
    if os.geteuid() != 0:
        pytest.skip("mounting a tmpfs needs root (CI runs as root)")

    def mount(name: str, options: str) -> Path:
        point = tmp_path / name
        point.mkdir()
        done = subprocess.run(["mount", "-t", "tmpfs", "-o", options, "tmpfs", str(point)])
        if done.returncode:
            pytest.skip(f"cannot mount a tmpfs here (mount exited {done.returncode})")
        mounted.append(point)
        return point

    yield mount
    for point in mounted:
        subprocess.run(["umount", "-l", str(point)], check=False)
