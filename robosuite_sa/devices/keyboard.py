"""The keyboard fallback in a pygame window, and robosuite's flat action from a device's dict."""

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
    """Keyboard fallback in a pygame window, an :class:`~robosuite_sa.sources.ActionSource`.

    Arrows move in x/y, W/S up and down, Q/E turn yaw, Space toggles the gripper, R discards
    the episode (teleop: resets it) and Esc (or closing the window) quits. With
    ``enter_saves`` (collection), Enter stops the episode and saves it.

    Args:
        action_dim: the env's action size (the gripper is the last entry).
        speed: the action of a held key, in [0, 1].
        enter_saves: Enter ends the episode with ``save`` (otherwise Enter does nothing).
    """

    operator = "keyboard"

    def __init__(self, action_dim: int, *, speed: float = 0.8, enter_saves: bool = False) -> None:
        import pygame  # heavy, and only the keyboard needs it here

        self._pg = pygame
        self.action_dim = action_dim
        self.speed = speed
        self.enter_saves = enter_saves
        self._held: set[int] = set()
        self._grip = -1.0
        self._reset = False
        self._save = False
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
        self._save = False

    def process_event(self, event: Any) -> None:
        """Update from one pygame event (testable with constructed events)."""
        pg = self._pg
        if event.type == pg.QUIT:
            self._quit = True
        elif event.type == pg.KEYDOWN:
            if self.enter_saves and event.key in (pg.K_RETURN, pg.K_KP_ENTER):
                self._save = True
            elif event.key == pg.K_ESCAPE:
                self._quit = True
            elif event.key == pg.K_r:
                self._reset = True
            elif event.key == pg.K_SPACE:
                self._grip = -self._grip
            else:
                self._held.add(event.key)
        elif event.type == pg.KEYUP:
            self._held.discard(event.key)

    def action(self, hud: Any = None) -> NDArray[np.float64] | None:
        """The action of the keys held now, or None once R, Esc (or Enter) ended the episode;
        ``hud`` is not read (the window shows it)."""
        for event in self._pg.event.get((self._pg.KEYDOWN, self._pg.KEYUP, self._pg.QUIT)):
            self.process_event(event)
        if self._reset or self._quit or self._save:
            return None
        action = np.zeros(self.action_dim)
        for key in self._held:
            if key in self._axes:
                index, sign = self._axes[key]
                action[index] += sign * self.speed
        action[-1] = self._grip
        return np.clip(action, -1.0, 1.0)

    def end_reason(self) -> str:
        """After :meth:`action` returned None: ``quit`` (Esc), ``save`` (Enter) or
        ``discard`` (R)."""
        if self._quit:
            return "quit"
        return "save" if self._save else "discard"

    @property
    def quit_requested(self) -> bool:
        """True once Esc (or closing the window) asked to leave."""
        return self._quit
