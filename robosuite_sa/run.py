"""Run robosuite's (or robomimic's) own scripts with this package's tasks and gamepad.

``robosuite-sa-run MODULE [ARGS...]`` (or ``python -m robosuite_sa.run MODULE [ARGS...]``)
imports :mod:`robosuite_sa`, which registers Seasoning, Drink, Utensil and ReachCube with
robosuite, then runs ``MODULE`` as ``__main__`` with ``ARGS`` (``runpy``), unchanged::

    robosuite-sa-run robosuite.demos.demo_video_recording --environment Seasoning \\
        --camera frontview --video_path seasoning.mp4 --timesteps 100

For that run only it also makes ``--device gamepad`` mean this package's
:class:`~robosuite_sa.devices.Gamepad` in robosuite's device-driven scripts
(``demo_device_control``, ``collect_human_demonstrations``, ``demo_sensor_corruption``,
``demo_usd_export``). Those scripts take ``--device`` as a free string and build the device
in a hard-coded if/elif; the least invasive way in is to let ``parse_args`` turn ``gamepad``
into the ``spacemouse`` branch (the one that passes only ``env`` and the sensitivities) and to
have ``robosuite.devices.SpaceMouse`` build the Gamepad while the script runs. Nothing is
changed on disk and everything is restored when the script returns.

``--headless`` replaces robosuite's on-screen viewers (``mjviewer`` and the OpenCV one)
with :class:`HeadlessViewer`, which shows nothing, for scripts that insist on a window
(``has_renderer=True``) on a machine without a display; ``--max-frames N`` ends the run
cleanly after ``N`` rendered frames (robosuite's playback and collection scripts loop
forever).
"""

from __future__ import annotations

import argparse
import contextlib
import logging
import runpy
import sys
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from typing import Any

__all__ = ["HeadlessViewer", "RunResult", "gamepad_device_choice", "headless_viewers", "main"]

logger = logging.getLogger("robosuite_sa.run")  # also when run as __main__

GAMEPAD = "gamepad"
"""The ``--device`` value that selects :class:`~robosuite_sa.devices.Gamepad`."""
_DEVICE_SLOT = "spacemouse"  # robosuite's branch that builds Device(env, pos/rot sensitivity)


class FramesDone(BaseException):
    """Raised by :class:`HeadlessViewer` after ``--max-frames`` frames; ends the run.

    A ``BaseException``, so that a script's ``except Exception`` does not swallow it.
    """


@dataclass
class RunResult:
    """What a :func:`run_module` call saw."""

    frames: int = 0
    """Frames the headless viewers rendered."""
    phases: list[str | None] = field(default_factory=list)
    """The env's ``task_phase`` at each rendered frame (None for envs without phases)."""
    stopped: bool = False
    """Whether the run was ended by ``max_frames``."""


class HeadlessViewer:
    """A stand-in for robosuite's on-screen viewers that shows nothing.

    It has the methods robosuite's envs and scripts call on ``env.viewer`` (``render``,
    ``update``, ``reset``, ``close``, ``set_camera``, ``add_keypress_callback``) and counts
    the rendered frames into a :class:`RunResult`.

    Args:
        env_or_sim: the env (what robosuite gives ``MjviewerRenderer``) or its sim (what it
            gives ``OpenCVViewer``).
        result: where to count frames.
        max_frames: raise :class:`FramesDone` once this many frames were rendered.
    """

    def __init__(self, env_or_sim: Any, result: RunResult, max_frames: int | None = None) -> None:
        self.env = env_or_sim if hasattr(env_or_sim, "sim") else None
        self.result = result
        self.max_frames = max_frames
        self.camera_id: Any = None
        self.keypress_callback: Any = None

    def render(self) -> None:
        """Count a frame (and the env's phase); stop the run after ``max_frames``."""
        self.result.frames += 1
        self.result.phases.append(getattr(self.env, "task_phase", None))
        if self.max_frames is not None and self.result.frames >= self.max_frames:
            self.result.stopped = True
            raise FramesDone(f"{self.result.frames} frames rendered")

    def update(self) -> None:
        """robosuite calls this after every step; nothing to show."""

    def reset(self) -> None:
        """Nothing to reset."""

    def close(self) -> None:
        """Nothing to close."""

    def set_camera(self, camera_id: Any = None) -> None:
        """Remember the camera (robosuite's scripts switch cameras)."""
        self.camera_id = camera_id

    def add_keypress_callback(self, keypress_callback: Any) -> None:
        """Keep the callback; no keys are ever pressed."""
        self.keypress_callback = keypress_callback


@contextlib.contextmanager
def _patched(target: Any, name: str, value: Any) -> Iterator[None]:
    missing = object()
    old = getattr(target, name, missing)
    setattr(target, name, value)
    try:
        yield
    finally:
        if old is missing:
            delattr(target, name)
        else:
            setattr(target, name, old)


@contextlib.contextmanager
def headless_viewers(result: RunResult, max_frames: int | None = None) -> Iterator[None]:
    """Replace robosuite's ``MjviewerRenderer`` and ``OpenCVViewer`` with
    :class:`HeadlessViewer` inside the ``with`` block."""
    import robosuite.environments.base as env_base
    import robosuite.renderers.viewer as viewers

    def make(*args: Any, **kwargs: Any) -> HeadlessViewer:
        # MjviewerRenderer(env=env, ...) or OpenCVViewer(sim)
        return HeadlessViewer(kwargs.get("env", args[0] if args else None), result, max_frames)

    with (
        _patched(viewers, "MjviewerRenderer", make),
        _patched(viewers, "OpenCVViewer", make),
        _patched(env_base, "OpenCVViewer", make),
    ):
        yield


@contextlib.contextmanager
def gamepad_device_choice() -> Iterator[None]:
    """Make ``--device gamepad`` build the Gamepad in robosuite's scripts, in the block.

    ``argparse`` results whose ``device`` is ``"gamepad"`` get robosuite's ``spacemouse``
    branch, and ``robosuite.devices.SpaceMouse`` builds a
    :class:`~robosuite_sa.devices.Gamepad` with the script's sensitivities.
    """
    # robosuite_sa.devices imports robosuite.devices with the pynput and SDL defaults a
    # machine without a display needs.
    from robosuite_sa.devices import Gamepad, GamepadConfig

    devices = sys.modules["robosuite.devices"]

    original_parse = argparse.ArgumentParser.parse_known_args
    spacemouse = getattr(devices, "SpaceMouse", None)
    chosen = {"gamepad": False}

    def parse_known_args(self: argparse.ArgumentParser, *args: Any, **kwargs: Any) -> Any:
        namespace, rest = original_parse(self, *args, **kwargs)
        if getattr(namespace, "device", None) == GAMEPAD:
            logger.info("--device gamepad: robosuite_sa.devices.Gamepad")
            namespace.device = _DEVICE_SLOT
            chosen["gamepad"] = True
        return namespace, rest

    def device(env: Any, pos_sensitivity: float = 1.0, rot_sensitivity: float = 1.0, **_: Any):
        if not chosen["gamepad"]:  # a real --device spacemouse
            if spacemouse is None:
                raise ImportError("robosuite's SpaceMouse needs the `hid` module")
            return spacemouse(
                env=env, pos_sensitivity=pos_sensitivity, rot_sensitivity=rot_sensitivity, **_
            )
        config = GamepadConfig(pos_sensitivity=pos_sensitivity, rot_sensitivity=rot_sensitivity)
        return Gamepad(env, config)

    with (
        _patched(argparse.ArgumentParser, "parse_known_args", parse_known_args),
        _patched(devices, "SpaceMouse", device),
    ):
        yield


def run_module(
    module: str,
    args: Sequence[str] = (),
    *,
    headless: bool = False,
    max_frames: int | None = None,
) -> RunResult:
    """Run ``module`` as ``__main__`` with ``args``, the tasks registered and the gamepad
    selectable; see the module docstring.

    Args:
        module: a module name, e.g. ``robosuite.scripts.collect_human_demonstrations``.
        args: its command line (without the program name).
        headless: replace robosuite's on-screen viewers by :class:`HeadlessViewer`.
        max_frames: with ``headless``, end the run after this many rendered frames.

    Returns:
        What the headless viewers saw (empty without ``headless``).
    """
    import robosuite_sa  # noqa: F401  (registers the tasks)

    result = RunResult()
    argv = sys.argv
    sys.argv = [module, *args]
    try:
        with contextlib.ExitStack() as stack:
            stack.enter_context(gamepad_device_choice())
            if headless:
                stack.enter_context(headless_viewers(result, max_frames))
            runpy.run_module(module, run_name="__main__", alter_sys=True)
    except FramesDone as done:
        logger.info("stopped after %s", done)
    finally:
        sys.argv = argv
    return result


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="robosuite-sa-run",
        description="Run a robosuite (or robomimic) script module with the robosuite_sa tasks "
        "registered and `--device gamepad` available.",
    )
    parser.add_argument(
        "--headless",
        action="store_true",
        help="replace robosuite's on-screen viewers by one that shows nothing",
    )
    parser.add_argument(
        "--max-frames",
        type=int,
        default=None,
        help="with --headless: end the run after this many rendered frames",
    )
    parser.add_argument("module", help="e.g. robosuite.demos.demo_video_recording")
    parser.add_argument("args", nargs=argparse.REMAINDER, help="the module's own arguments")
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Console entry point of ``robosuite-sa-run``."""
    parser = _parser()
    ns = parser.parse_args(argv)
    if ns.max_frames is not None and (ns.max_frames < 1 or not ns.headless):
        parser.error("--max-frames needs --headless and a positive number of frames")
    import importlib.util

    try:
        found = importlib.util.find_spec(ns.module)
    except (ImportError, ValueError):
        found = None
    if found is None:
        parser.error(f"no module named {ns.module!r} (give a module, not a file path)")
    logging.basicConfig(level=logging.INFO, format="%(name)s: %(message)s")
    run_module(ns.module, ns.args, headless=ns.headless, max_frames=ns.max_frames)
    return 0


if __name__ == "__main__":
    sys.exit(main())
