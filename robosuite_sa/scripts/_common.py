"""What the console entry points share: name checks that run before any simulation."""

from __future__ import annotations

import argparse
import os
from collections.abc import Sequence

from robosuite_sa.errors import unknown_name

__all__ = [
    "CAMERAS",
    "ROBOTS",
    "headless_defaults",
    "resolve_name",
]

#: Cameras of robosuite's table arena, plus the robot's own.
CAMERAS = (
    "frontview",
    "birdview",
    "agentview",
    "sideview",
    "robot0_robotview",
    "robot0_eye_in_hand",
)
#: Single-arm robots the shared-autonomy wrapper supports, as robosuite names them.
ROBOTS = ("Panda", "UR5e", "IIWA", "Jaco", "Kinova3", "Sawyer", "XArm7")


def headless_defaults() -> None:
    """Offscreen EGL rendering and no X for pynput, unless the user chose otherwise."""
    os.environ.setdefault("MUJOCO_GL", "egl")
    os.environ.setdefault("PYOPENGL_PLATFORM", os.environ["MUJOCO_GL"])
    os.environ.setdefault("PYNPUT_BACKEND", "dummy")


def resolve_name(
    parser: argparse.ArgumentParser, kind: str, value: str, allowed: Sequence[str]
) -> str:
    """``value`` matched case-insensitively against ``allowed``; exits with the list if none."""
    for name in allowed:
        if name.lower() == value.lower():
            return name
    parser.error(str(unknown_name(kind, value, allowed)))
    raise AssertionError("unreachable")  # parser.error exits
