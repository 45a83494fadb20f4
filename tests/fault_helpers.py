"""Helpers of the fault tests in tests/faults (tests/ is on ``sys.path``:
``from fault_helpers import fill``)."""

from __future__ import annotations

import shutil
from collections.abc import Callable
from pathlib import Path
from typing import Any

#: Short sim episodes: the scripted operator reaches the green cube in about 25 steps.
HORIZON = 30


def fill(disk: Path) -> Path:
    """Fill ``disk`` to its last byte with a ballast file (delete it to free the space)."""
    ballast = disk / "ballast"
    chunk = b"\0" * 4096
    with ballast.open("ab", buffering=0) as fh:
        try:
            while True:
                fh.write(chunk)
        except OSError:
            pass
        try:  # the last partial page
            while True:
                fh.write(b"\0")
        except OSError:
            pass
    return ballast


def temporary_files(root: Path) -> list[Path]:
    """Every temporary file (``.*.tmp``) and staging directory left under ``root``."""
    return sorted(p for p in root.rglob("*") if p.name.endswith(".tmp"))


def copy_collection(source: Path, target: Path) -> Path:
    """A copy of a collection directory without its demo.hdf5 (to be gathered again)."""
    shutil.copytree(source, target, ignore=shutil.ignore_patterns("demo.hdf5", ".lock"))
    return target


def episode_file(directory: Path, index: int) -> Path:
    return directory / "episodes" / f"ep_{index:06d}.hdf5"


def edit_episode(path: Path, edit: Callable[[Any], None]) -> None:
    """Open an episode file for writing and apply ``edit`` to its ``episode`` group."""
    import h5py

    with h5py.File(path, "r+") as f:
        edit(f["episode"])
