"""robosuite-sa-teleop: drive the robot with a gamepad (or the keyboard) under shared autonomy.

A pygame window shows the offscreen camera with the belief overlay (in the modes that show
it) while the pad drives the robot in real time at the control rate. Start resets the
episode, Back quits. Keyboard fallback (``--device keyboard``): arrows move in x/y, W/S up and
down, Q/E turn yaw, Space toggles the gripper, R resets, Esc quits.
"""

from __future__ import annotations

import argparse
import logging
import sys
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Protocol, runtime_checkable

from robosuite_sa import AssistConfig, SharedAutonomyWrapper, episode
from robosuite_sa.checks import has_display
from robosuite_sa.devices import Gamepad, GamepadNotFound, KeyboardInput
from robosuite_sa.render.window import Window, show_frame
from robosuite_sa.scripts._common import (
    SessionConfig,
    add_session_arguments,
    configure_logging,
    make_session_env,
    resolve_name,
    session_from_args,
)
from robosuite_sa.sources import ActionSource, GamepadSource

__all__ = [
    "GamepadInput",
    "InputSource",
    "KeyboardInput",
    "LoopStats",
    "TeleopConfig",
    "has_display",
    "main",
    "run_loop",
]

logger = logging.getLogger(__name__)


@dataclass(frozen=True, kw_only=True)
class TeleopConfig(SessionConfig):
    """What the teleop app runs: the shared options plus the input device."""

    size: int = 512
    device: str = "gamepad"
    """`gamepad` or `keyboard`."""


@dataclass(frozen=True)
class LoopStats:
    """How the interactive loop kept time."""

    steps: int
    resets: int
    control_freq: float
    mean_busy_s: float
    """Mean time per step spent stepping, rendering and drawing (without the wait)."""
    late_steps: int
    """Steps whose busy time exceeded the control period."""

    @property
    def max_rate_hz(self) -> float:
        """The control rate the loop could sustain."""
        return 1.0 / self.mean_busy_s if self.mean_busy_s > 0 else float("inf")


@runtime_checkable
class InputSource(ActionSource, Protocol):
    """What teleop needs of a gamepad or the keyboard: an action source that also says when
    the operator asked to leave (its discards are teleop's resets)."""

    @property
    def quit_requested(self) -> bool:
        """True once the operator asked to leave."""


class GamepadInput(GamepadSource):
    """The pad as teleop reads it: Back quits the app, Start resets the episode."""

    def __init__(self, env: Any, gamepad: Any) -> None:
        super().__init__(env, gamepad, back="quit")


def run_loop(
    wrapper: Any,
    source: InputSource,
    surface: Any,
    *,
    camera: str,
    size: int,
    max_steps: int | None = None,
    realtime: bool = True,
) -> LoopStats:
    """Step, render and show until the operator quits (or ``max_steps``), episode after
    episode of :func:`robosuite_sa.episode.run`: a discard (Start, R) resets the episode.

    Args:
        wrapper: a reset :class:`~robosuite_sa.wrappers.SharedAutonomyWrapper`.
        source: where the actions come from.
        surface: the pygame display surface to draw on.
        camera: camera to show.
        size: frame width and height in pixels.
        max_steps: stop after this many control steps (tests, benchmarks).
        realtime: wait out each control period (off: run as fast as possible).
    """
    control_freq = float(wrapper.env.control_freq)
    busy: list[float] = []
    resets = 0

    def show(step: episode.StepRecord) -> None:
        show_frame(surface, wrapper.render_frame(camera, size, size))

    reset = False  # the caller reset the wrapper; later episodes follow a discard
    while not source.quit_requested and (max_steps is None or len(busy) < max_steps):
        result = episode.run(
            wrapper,
            source,
            horizon=None if max_steps is None else max_steps - len(busy),
            reset=reset,
            success_hold=None,  # teleop goes on after success until the operator resets
            rate_hz=control_freq if realtime else None,
            on_step=show,
        )
        busy.extend(result.step_busy_s)
        if result.ended != "discard":
            break
        resets += 1
        reset = True
    period = 1.0 / control_freq
    return LoopStats(
        steps=len(busy),
        resets=resets,
        control_freq=control_freq,
        mean_busy_s=sum(busy) / max(len(busy), 1),
        late_steps=sum(b > period for b in busy),
    )


def parse_args(argv: Sequence[str] | None = None) -> TeleopConfig:
    """Parse and check the command line; unknown names exit with the allowed values."""
    parser = argparse.ArgumentParser(prog="robosuite-sa-teleop", description=__doc__.split("\n")[0])
    add_session_arguments(parser, size=512)
    parser.add_argument("--device", default="gamepad", help="gamepad or keyboard")
    args = parser.parse_args(argv)
    device = resolve_name(parser, "device", args.device, ("gamepad", "keyboard"))
    return TeleopConfig(**session_from_args(parser, args), device=device)


def main(argv: Sequence[str] | None = None) -> int:
    """Console entry point: ``robosuite-sa-teleop --help``."""
    configure_logging(logging.INFO)
    cfg = parse_args(argv)
    if not has_display():
        print(
            "robosuite-sa-teleop needs a display (neither DISPLAY nor WAYLAND_DISPLAY is set); "
            "for a headless run use robosuite-sa-demo",
            file=sys.stderr,
        )
        return 3
    env = make_session_env(cfg, ignore_done=True)
    window = Window(cfg.size, f"robosuite-sa: {cfg.task}, {cfg.mode}")
    source = _make_source(cfg, env)
    if source is None:
        return 4
    listeners = [source.gamepad.notify_belief] if isinstance(source, GamepadSource) else []
    wrapper = SharedAutonomyWrapper(
        env, AssistConfig.preset(cfg.preset, cfg.mode), belief_listeners=listeners
    )
    wrapper.reset()
    stats = run_loop(wrapper, source, window.surface, camera=cfg.camera, size=cfg.size)
    logger.info(
        "%d steps, %d resets; the loop could sustain %.0f Hz (control rate %.0f Hz)",
        stats.steps,
        stats.resets,
        stats.max_rate_hz,
        stats.control_freq,
    )
    window.close()
    env.close()
    return 0


def _make_source(cfg: TeleopConfig, env: Any) -> InputSource | None:
    """The input device of ``cfg``; None (and a message) when no gamepad is connected."""
    if cfg.device == "keyboard":
        return KeyboardInput(env.action_dim)  # R resets, Esc quits; Enter does nothing here
    try:
        return GamepadInput(env, Gamepad(env))
    except GamepadNotFound as exc:
        print(f"{exc}\nUse --device keyboard to drive with the keyboard.", file=sys.stderr)
        return None


if __name__ == "__main__":
    raise SystemExit(main())
