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
import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray

from robosuite_sa.checks import has_display
from robosuite_sa.devices.keyboard import KeyboardInput, device_action_vector
from robosuite_sa.scripts._common import (
    SessionConfig,
    add_session_arguments,
    configure_logging,
    make_session_env,
    resolve_name,
    session_from_args,
)

__all__ = [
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


class InputSource(Protocol):
    """What the loop needs of a gamepad or the keyboard."""

    def start(self) -> None:
        """Start an episode (clear reset and quit signals)."""

    def action(self) -> NDArray[np.float64] | None:
        """The env action now, or None when a reset or quit was asked for."""

    @property
    def quit_requested(self) -> bool:
        """True once the operator asked to leave."""


class GamepadInput:
    """A :class:`~robosuite_sa.devices.Gamepad` as an :class:`InputSource` (Start/Back)."""

    def __init__(self, env: Any, gamepad: Any) -> None:
        self.env = env
        self.gamepad = gamepad
        self._quit = False

    def start(self) -> None:
        self.gamepad.start_control()

    def action(self) -> NDArray[np.float64] | None:
        action_dict = self.gamepad.input2action()
        if action_dict is None:
            self._quit = bool(self.gamepad.episode_end_requested)
            return None
        return device_action_vector(self.env, action_dict)

    @property
    def quit_requested(self) -> bool:
        return self._quit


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
    """Step, render and show until the operator quits (or ``max_steps``).

    Args:
        wrapper: a reset :class:`~robosuite_sa.wrappers.SharedAutonomyWrapper`.
        source: where the actions come from.
        surface: the pygame display surface to draw on.
        camera: camera to show.
        size: frame width and height in pixels.
        max_steps: stop after this many control steps (tests, benchmarks).
        realtime: wait out each control period (off: run as fast as possible).
    """
    import pygame

    control_freq = float(wrapper.env.control_freq)
    period = 1.0 / control_freq
    steps = resets = late = 0
    busy_total = 0.0
    source.start()
    while not source.quit_requested and (max_steps is None or steps < max_steps):
        started = time.perf_counter()
        action = source.action()
        if action is None:
            if source.quit_requested:
                break
            wrapper.reset()
            source.start()
            resets += 1
            continue
        wrapper.step(action)
        frame = wrapper.render_frame(camera, size, size)
        pygame.surfarray.blit_array(surface, frame.swapaxes(0, 1))
        pygame.display.flip()
        steps += 1
        busy = time.perf_counter() - started
        busy_total += busy
        late += busy > period
        if realtime and busy < period:
            time.sleep(period - busy)
    return LoopStats(
        steps=steps,
        resets=resets,
        control_freq=control_freq,
        mean_busy_s=busy_total / max(steps, 1),
        late_steps=late,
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
    import pygame

    from robosuite_sa import AssistConfig, SharedAutonomyWrapper

    env = make_session_env(cfg, ignore_done=True)
    pygame.init()
    surface = pygame.display.set_mode((cfg.size, cfg.size))
    pygame.display.set_caption(f"robosuite-sa: {cfg.task}, {cfg.mode}")
    listeners = []
    source: InputSource
    if cfg.device == "gamepad":
        from robosuite_sa.devices import Gamepad, GamepadNotFound

        try:
            gamepad = Gamepad(env)
        except GamepadNotFound as exc:
            print(f"{exc}\nUse --device keyboard to drive with the keyboard.", file=sys.stderr)
            return 4
        source = GamepadInput(env, gamepad)
        listeners.append(gamepad.notify_belief)
    else:
        source = KeyboardInput(env.action_dim)
    wrapper = SharedAutonomyWrapper(
        env, AssistConfig.preset(cfg.preset, cfg.mode), belief_listeners=listeners
    )
    wrapper.reset()
    stats = run_loop(wrapper, source, surface, camera=cfg.camera, size=cfg.size)
    logger.info(
        "%d steps, %d resets; the loop could sustain %.0f Hz (control rate %.0f Hz)",
        stats.steps,
        stats.resets,
        stats.max_rate_hz,
        stats.control_freq,
    )
    pygame.quit()
    env.close()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
