"""What the console entry points share: name checks that run before any simulation."""

from __future__ import annotations

import argparse
import atexit
import gc
import logging
import os
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import robosuite as suite

from robosuite_sa.assist.config import MODES, PRESETS
from robosuite_sa.checks import check_output_dir as _check_output_dir
from robosuite_sa.checks import check_seed
from robosuite_sa.envs import TASKS, robot_options
from robosuite_sa.errors import EXIT_NO_SPACE, InvalidConfig, unknown_name

__all__ = [
    "CAMERAS",
    "EXIT_NO_SPACE",
    "ROBOTS",
    "TASKS",
    "SessionConfig",
    "add_session_arguments",
    "check_output_dir",
    "check_output_file",
    "check_size",
    "configure_logging",
    "make_session_env",
    "path_argument",
    "resolve_name",
    "seed_argument",
    "session_from_args",
    "skip_final_collection",
]


#: The tasks' operator view (the default), robosuite's table-arena cameras, the robot's own.
CAMERAS = (
    "operatorview",
    "frontview",
    "birdview",
    "agentview",
    "sideview",
    "robot0_robotview",
    "robot0_eye_in_hand",
)
#: Single-arm robots the shared-autonomy wrapper supports, as robosuite names them.
ROBOTS = ("Panda", "UR5e", "IIWA", "Jaco", "Kinova3", "Sawyer", "XArm7")


@dataclass(frozen=True, kw_only=True)
class SessionConfig:
    """What every app runs: every name already checked against the allowed ones."""

    task: str = "Seasoning"
    mode: str = "aligned"
    robot: str = "Panda"
    seed: int = 0
    """The env's seed: placements and the task's intent."""
    preset: str = "paper"
    """`paper` or `reference` (AssistConfig presets)."""
    camera: str = "operatorview"
    """``operatorview`` (every item distinct, none under the HUD) or one of robosuite's."""
    size: int = 256
    """Frame width and height, pixels."""


def configure_logging(level: int = logging.WARNING) -> None:
    """Log to stderr at ``level``; robosuite's own logger (its handler) at WARNING, once."""
    logging.basicConfig(level=level, format="%(levelname)s %(name)s: %(message)s")
    robosuite_logger = logging.getLogger("robosuite_logs")
    robosuite_logger.setLevel(logging.WARNING)  # not its per-env "Loading controller" INFO
    robosuite_logger.propagate = False  # it has a handler of its own: no line twice


def skip_final_collection() -> None:
    """End this process without Python's last full garbage collection (once per process).

    At exit the interpreter collects every reference cycle still alive; with robosuite's envs,
    MuJoCo's models and, in the LeRobot export, torch in the heap, the demo then took 0.8 s to
    end after its work was done and an export 2.3 s, also after Ctrl-C (0.2 and 0.4 s with the
    collection skipped; ``benchmarks/bench_app_exit.py``). An exit handler freezes the heap instead
    (``gc.freeze``) and the operating system takes it back. Only objects in cycles are left
    unfinalized; the apps close what they write in ``with`` blocks and ``finally`` clauses
    before ``main`` returns, and their files are written whole (``robosuite_sa.durable``)
    whether or not anything is finalized.
    """
    atexit.unregister(gc.freeze)  # registered once however often an app's main runs
    atexit.register(gc.freeze)


def resolve_name(
    parser: argparse.ArgumentParser, kind: str, value: str, allowed: Sequence[str]
) -> str:
    """``value`` matched case-insensitively against ``allowed``; exits with the list if none."""
    for name in allowed:
        if name.lower() == value.lower():
            return name
    parser.error(str(unknown_name(kind, value, allowed)))
    raise AssertionError("unreachable")  # parser.error exits


def path_argument(text: str) -> Path:
    """argparse ``type`` of a path option: refuses an empty one (``--out ''``), which would
    otherwise mean the current directory."""
    if not text.strip():
        raise argparse.ArgumentTypeError(
            "an empty path; give a file or directory name (use . for the current directory)"
        )
    return Path(text)


def seed_argument(text: str) -> int:
    """argparse ``type`` of every app's ``--seed``: an integer in ``[0, 2**63)``
    (:func:`robosuite_sa.checks.check_seed`, the one seed check)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None
    try:
        return check_seed(value, "the seed")
    except InvalidConfig as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def add_session_arguments(parser: argparse.ArgumentParser, *, size: int) -> None:
    """The options every app shares: task, mode, robot, seed, preset, camera and size."""
    parser.add_argument("--task", default="Seasoning", help=f"one of {', '.join(TASKS)}")
    parser.add_argument("--mode", default="aligned", help=f"one of {', '.join(MODES)}")
    parser.add_argument("--robot", default="Panda", help=f"one of {', '.join(ROBOTS)}")
    parser.add_argument(
        "--seed", type=seed_argument, default=0, help="the env's seed (placements, intent)"
    )
    parser.add_argument("--preset", default="paper", help=f"one of {', '.join(PRESETS)}")
    parser.add_argument("--camera", default="operatorview", help=f"one of {', '.join(CAMERAS)}")
    parser.add_argument("--size", type=int, default=size, help="frame width and height, pixels")


def check_size(parser: argparse.ArgumentParser, size: int) -> int:
    """``size`` (a frame's width and height, pixels); exits unless it is in [64, 2048]."""
    if not 64 <= size <= 2048:
        parser.error(f"--size must be in the range [64, 2048], got {size}")
    return size


def session_from_args(parser: argparse.ArgumentParser, args: argparse.Namespace) -> dict[str, Any]:
    """The options of :func:`add_session_arguments`, checked; names matched case-insensitively."""
    check_size(parser, args.size)
    return {
        "task": resolve_name(parser, "task", args.task, TASKS),
        "mode": resolve_name(parser, "mode", args.mode, MODES),
        "robot": resolve_name(parser, "robot", args.robot, ROBOTS),
        "seed": args.seed,
        "preset": resolve_name(parser, "preset", args.preset, PRESETS),
        "camera": resolve_name(parser, "camera", args.camera, CAMERAS),
        "size": args.size,
    }


def make_session_env(cfg: SessionConfig, **overrides: Any) -> Any:
    """The headless robosuite env of ``cfg``: offscreen rendering, no camera observations.

    ``overrides`` go to ``robosuite.make`` as well (e.g. ``horizon``, ``ignore_done``); the
    robot's recommended gripper (:func:`robosuite_sa.envs.robot_options`) is added.
    """
    kwargs: dict[str, Any] = {
        "robots": cfg.robot,
        "has_renderer": False,
        "has_offscreen_renderer": True,
        "use_camera_obs": False,
        "seed": cfg.seed,
        **robot_options(cfg.robot),
    }
    kwargs.update(overrides)
    return suite.make(cfg.task, **kwargs)


def check_output_dir(parser: argparse.ArgumentParser, path: Path, flag: str = "--out") -> Path:
    """``path`` as an output directory, created now; exits with a clear message if it is a
    file, cannot be created or is not writable (before any simulation starts)."""
    try:
        return _check_output_dir(path, flag)
    except InvalidConfig as exc:
        parser.error(str(exc))


def check_output_file(parser: argparse.ArgumentParser, path: Path, flag: str) -> Path:
    """``path`` as an output file: its directory is created now; exits with a clear message if
    ``path`` is a directory or cannot be written (before any simulation starts)."""
    if path.is_dir():
        parser.error(f"{flag} {path} is a directory; give a file name")
    check_output_dir(parser, path.parent if str(path.parent) else Path("."), flag=f"{flag} in")
    if path.exists() and not os.access(path, os.W_OK):
        parser.error(f"{flag} {path} is not writable")
    return path
