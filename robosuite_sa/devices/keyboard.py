"""Keyboard fallback in a pygame window, and robosuite's flat action from a device's dict."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = ["KeyboardInput", "device_action_vector"]


def device_action_vector(env: Any, action_dict: dict[str, Any]) -> NDArray[np.float64]:
    """robosuite's flat env action from a device's action dict (single robot, delta input)."""
    robot = env.robots[0]
    full = dict(action_dict)
    for arm in robot.arms:
        full[arm] = action_dict[f"{arm}_delta"]
    return np.asarray(robot.create_action_vector(full), dtype=np.float64)


class KeyboardInput:
    """Keyboard fallback in a pygame window.

    Arrows move in x/y, W/S up and down, Q/E turn yaw, Space toggles the gripper, R asks for a
    reset and Esc (or closing the window) for the end. Has the ``start()`` / ``action()`` /
    ``quit_requested`` interface of the teleop loop.
    """

    def __init__(self, action_dim: int, *, speed: float = 0.8) -> None:
        import pygame

        self._pg = pygame
        self.action_dim = action_dim
        self.speed = speed
        self._held: set[int] = set()
        self._grip = -1.0
        self._reset = False
        self._quit = False
        k = pygame
        self._axes = {
            k.K_UP: (0, 1.0),
            k.K_DOWN: (0, -1.0),
            k.K_LEFT: (1, 1.0),
            k.K_RIGHT: (1, -1.0),
            k.K_w: (2, 1.0),
            k.K_s: (2, -1.0),
            k.K_q: (5, 1.0),
            k.K_e: (5, -1.0),
        }

    def start(self) -> None:
        self._reset = False

    def process_event(self, event: Any) -> None:
        """Update from one pygame event (testable with constructed events)."""
        pg = self._pg
        if event.type == pg.QUIT:
            self._quit = True
        elif event.type == pg.KEYDOWN:
            if event.key == pg.K_ESCAPE:
                self._quit = True
            elif event.key == pg.K_r:
                self._reset = True
            elif event.key == pg.K_SPACE:
                self._grip = -self._grip
            else:
                self._held.add(event.key)
        elif event.type == pg.KEYUP:
            self._held.discard(event.key)

    def action(self) -> NDArray[np.float64] | None:
        for event in self._pg.event.get((self._pg.KEYDOWN, self._pg.KEYUP, self._pg.QUIT)):
            self.process_event(event)
        if self._reset or self._quit:
            return None
        action = np.zeros(self.action_dim)
        for key in self._held:
            if key in self._axes:
                index, sign = self._axes[key]
                action[index] += sign * self.speed
        action[-1] = self._grip
        return np.clip(action, -1.0, 1.0)

    @property
    def quit_requested(self) -> bool:
        return self._quit
