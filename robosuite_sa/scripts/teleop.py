"""robosuite-sa-teleop: drive the robot with a gamepad (or the keyboard) under shared autonomy.

A pygame window shows the offscreen camera with the belief overlay (in the modes that show
it) while the pad drives the robot in real time at the control rate. Start resets the
episode, Back quits. Keyboard fallback (``--device keyboard``): arrows move in x/y, W/S up and
down, Q/E turn yaw, Space toggles the gripper, R resets, Esc quits.

The control loop keeps the control rate whatever drawing costs: the window is a
:class:`~robosuite_sa.render.live.LiveView`, drawn in a thread of its own from snapshots of
the state and shown between steps, dropping frames when the machine is short of time.
"""

from __future__ import annotations

import argparse
import logging
import sys
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Protocol, runtime_checkable

from robosuite_sa import AssistConfig, SharedAutonomyWrapper, loop
from robosuite_sa.checks import has_display
from robosuite_sa.devices import Gamepad, GamepadNotFound, KeyboardInput
from robosuite_sa.render.live import LiveStats, LiveView, leave_a_core_to_control, live_view
from robosuite_sa.render.window import Window
from robosuite_sa.scripts._common import (
    SessionConfig,
    add_session_arguments,
    configure_logging,
    make_session_env,
    resolve_name,
    session_from_args,
    skip_final_collection,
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
    """Mean time per step spent stepping and recording (without the pacing's wait)."""
    late_steps: int
    """Steps whose busy time exceeded the control period."""
    elapsed_s: float = 0.0
    """Seconds the steps took, pacing included (resets excluded)."""
    on_time_steps: int = 0
    """Steps that started within :data:`robosuite_sa.loop.ON_TIME_S` of their deadline."""
    display: LiveStats | None = None
    """What the window did (None without one)."""

    @property
    def max_rate_hz(self) -> float:
        """The control rate the loop could sustain."""
        return 1.0 / self.mean_busy_s if self.mean_busy_s > 0 else float("inf")

    @property
    def achieved_hz(self) -> float:
        """Steps per second the loop ran at."""
        return self.steps / self.elapsed_s if self.elapsed_s > 0 else 0.0

    @property
    def on_time_share(self) -> float:
        """The share of steps that started on time (1 with no steps)."""
        return self.on_time_steps / self.steps if self.steps else 1.0

    def summary(self) -> str:
        """One line for the log: the rate achieved, steps on time, the display's rate."""
        line = (
            f"{self.steps} steps, {self.resets} resets: {self.achieved_hz:.1f} steps/s of "
            f"{self.control_freq:.0f} Hz, {100 * self.on_time_share:.1f} % on time; the loop "
            f"is busy {1e3 * self.mean_busy_s:.1f} ms per step (it could sustain "
            f"{self.max_rate_hz:.0f} Hz)"
        )
        if self.display is not None:
            shown = self.display
            line += (
                f"; window {shown.display_fps:.1f} frames/s ({shown.rendered} drawn of "
                f"{shown.published} states, {1e3 * shown.render_s:.0f} ms each)"
            )
        return line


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
    view: LiveView | None,
    *,
    max_steps: int | None = None,
    realtime: bool = True,
) -> LoopStats:
    """Step and show until the operator quits (or ``max_steps``), episode after episode of
    :func:`robosuite_sa.loop.run`: a discard (Start, R) resets the episode.

    The window shows the latest state between steps (``view.idle``) and the last one when
    the loop ends (``view.flush``).

    Args:
        wrapper: a reset :class:`~robosuite_sa.wrappers.SharedAutonomyWrapper`.
        source: where the actions come from.
        view: the window (:func:`~robosuite_sa.render.live.live_view` of ``wrapper``), or
            None to show nothing.
        max_steps: stop after this many control steps (tests, benchmarks).
        realtime: pace the steps at the env's control rate (off: as fast as possible).
    """
    control_freq = float(wrapper.env.control_freq)
    busy: list[float] = []
    elapsed, on_time, resets = 0.0, 0, 0
    idle = view.idle if view is not None else None

    reset = False  # the caller reset the wrapper; later episodes follow a discard
    while not source.quit_requested and (max_steps is None or len(busy) < max_steps):
        result = loop.run(
            wrapper,
            source,
            horizon=None if max_steps is None else max_steps - len(busy),
            reset=reset,
            success_hold=None,  # teleop goes on after success until the operator resets
            rate_hz=control_freq if realtime else None,
            idle=idle,
        )
        busy.extend(result.step_busy_s)
        elapsed += result.elapsed_s
        on_time += result.on_time_steps
        if result.ended != "discard":
            break
        resets += 1
        reset = True
    if view is not None:
        view.flush()
    period = 1.0 / control_freq
    return LoopStats(
        steps=len(busy),
        resets=resets,
        control_freq=control_freq,
        mean_busy_s=sum(busy) / max(len(busy), 1),
        late_steps=sum(b > period for b in busy),
        elapsed_s=elapsed,
        on_time_steps=on_time,
        display=view.stats() if view is not None else None,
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
    skip_final_collection()
    cfg = parse_args(argv)
    if not has_display():
        print(
            "robosuite-sa-teleop needs a display (neither DISPLAY nor WAYLAND_DISPLAY is set); "
            "for a headless run use robosuite-sa-demo",
            file=sys.stderr,
        )
        return 3
    leave_a_core_to_control()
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
    view = live_view(wrapper, window, camera=cfg.camera)
    try:
        stats = run_loop(wrapper, source, view)
    finally:
        view.close()
        window.close()
    logger.info("%s", stats.summary())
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
