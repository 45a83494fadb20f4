"""What the participant and the researcher press: trial sources and menu input.

During a trial the pad (or the keyboard) is an :class:`~robosuite_sa.sources.ActionSource`
as in collection, with one change: Back (Esc on the keyboard) asks "give up?" on the screen
instead of ending the trial at once (:class:`TrialSource`); declining goes on with the same
trial, gripper as it was. Start (R) does nothing during a trial.

Between trials the same pad moves through the screens (:class:`Controls`): the stick or the
d-pad moves, A confirms, B goes back, Start starts; on the keyboard the arrows, Enter,
Backspace (or Esc) and Space. The researcher's key, R on the keyboard, marks the last trial
invalid and repeats it; closing the window ends the session as Ctrl-C does (resume later).

The pad is one :class:`SessionGamepad` for both: a :class:`~robosuite_sa.devices.Gamepad`
that, between trials, turns its button presses into menu events instead of gripper, reset
and robot-selection commands, so every input goes through the one SDL path.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from robosuite_sa.devices.gamepad import Gamepad
from robosuite_sa.devices.keyboard import KeyboardInput
from robosuite_sa.sources import EndReason, GamepadSource

__all__ = [
    "Controls",
    "MenuEvent",
    "SessionGamepad",
    "SessionKeyboard",
    "TrialSource",
]

logger = logging.getLogger(__name__)

MenuEvent = Literal["up", "down", "left", "right", "confirm", "back", "start", "repeat", "quit"]
"""What one press means on a screen."""

_PAD_EVENTS: dict[str, MenuEvent] = {
    "a": "confirm",
    "b": "back",
    "start": "start",
    "back": "back",
    "dpup": "up",
    "dpdown": "down",
    "dpleft": "left",
    "dpright": "right",
}
_STICK_ON, _STICK_OFF = 0.6, 0.3
"""A stick deflection past 0.6 is one move; it must come back under 0.3 before the next."""


class SessionGamepad(Gamepad):
    """A Gamepad whose presses are menu events while :attr:`menu` is set.

    Raises:
        GamepadNotFound: if SDL has no pad (the message lists what it sees).
    """

    menu = False
    """Between trials: presses become menu events, not commands."""

    def __init__(self, env: Any) -> None:
        self.presses: list[str] = []
        super().__init__(env)

    def _on_press(self, name: str) -> None:
        if self.menu:
            self.presses.append(name)
        else:
            super()._on_press(name)

    def take_presses(self) -> list[str]:
        """The buttons pressed since the last call (menu mode)."""
        presses, self.presses = self.presses, []
        return presses

    def left_stick(self) -> tuple[float, float]:
        """The left stick as SDL reads it now (x right, y down), before the deadzone."""
        return self._axes.get("leftx", 0.0), self._axes.get("lefty", 0.0)

    def use_env(self, env: Any) -> None:
        """Drive ``env`` from now on (the next task's; the same robot)."""
        self.env = env

    def set_grasp(self, closed: bool) -> None:
        """Put the gripper command back (Start and Back reset it in the Gamepad)."""
        self.grasp_states[self.active_robot][self.active_arm_index] = bool(closed)


class SessionKeyboard(KeyboardInput):
    """The keyboard as collection reads it, whose Esc (give up) can be taken back."""

    def __init__(self, action_dim: int, *, speed: float = 0.8) -> None:
        super().__init__(action_dim, speed=speed)

    def resume(self) -> None:
        """Go on with the trial after a declined Esc or an R (gripper as it was)."""
        self.start()
        self._quit = False


class TrialSource:
    """An action source for one trial: the pad's or the keyboard's, with "give up?" asked.

    Args:
        inner: a :class:`~robosuite_sa.sources.GamepadSource` (of a :class:`SessionGamepad`)
            or a :class:`SessionKeyboard`.
        confirm: asks the participant whether to give up (shows the screen); True: give up.
            It is called inside a step, so the time it takes is counted as a pause.
    """

    def __init__(self, inner: Any, confirm: Callable[[], bool]) -> None:
        self.inner = inner
        self.operator = inner.operator
        self.confirm = confirm
        self.gave_up = False
        self.paused_s = 0.0
        """Seconds spent in "give up?" screens (not control time)."""
        self.pauses = 0
        self.pause_steps: list[int] = []
        """The steps that started right after a pause (late by it, not by the loop)."""
        self._returned = 0
        self._last: NDArray[np.float64] | None = None

    def start(self) -> None:
        self.gave_up = False
        self.paused_s, self.pauses, self.pause_steps, self._returned = 0.0, 0, [], 0
        self.inner.start()

    def action(self, hud: Any) -> NDArray[np.float64] | None:
        while True:
            action = self.inner.action(hud)
            if action is not None:
                self._last = action
                self._returned += 1
                return action
            if self._asks_to_give_up():
                started = time.perf_counter()
                answer = self.confirm()
                self.paused_s += time.perf_counter() - started
                self.pauses += 1
                self.pause_steps.append(self._returned + 1)
                if answer:
                    self.gave_up = True
                    return None
            self._resume()

    def end_reason(self) -> EndReason:
        return "save"

    def _asks_to_give_up(self) -> bool:
        if isinstance(self.inner, GamepadSource):
            return bool(self.inner.gamepad.episode_end_requested)  # Back, not Start
        return self.inner.end_reason() in ("quit", "save")  # Esc or the window's close

    def _resume(self) -> None:
        """Go on with the same trial, the gripper as the last step commanded it."""
        closed = self._last is not None and self._last[-1] > 0
        if isinstance(self.inner, GamepadSource):
            self.inner.start()  # the pad's control back, and no end reason left over
            self.inner.gamepad.set_grasp(closed)
        else:
            self.inner.resume()


class Controls:
    """Menu input between trials: a :class:`SessionGamepad`'s presses and stick, the
    keyboard's keys, and the window's close button.

    Args:
        gamepad: the session's pad, or None (keyboard only).
    """

    def __init__(self, gamepad: Any = None) -> None:
        import pygame

        self._pg = pygame
        self.gamepad = gamepad
        self._stick_armed = True

    def begin(self) -> None:
        """Enter a screen: forget what was pressed before it (during a trial, say)."""
        self._pg.event.clear((self._pg.KEYDOWN, self._pg.KEYUP))
        if self.gamepad is not None:
            self.gamepad.menu = True
            self.gamepad.poll()
            self.gamepad.take_presses()
            self._stick_armed = max(map(abs, self.gamepad.left_stick())) < _STICK_OFF

    def end(self) -> None:
        """Leave the screens (a trial starts): the pad's presses are commands again."""
        if self.gamepad is not None:
            self.gamepad.menu = False

    def poll(self) -> list[MenuEvent]:
        """The menu events since the last poll, in order."""
        events: list[MenuEvent] = []
        if self.gamepad is not None:
            self.gamepad.poll()
            events += [_PAD_EVENTS[p] for p in self.gamepad.take_presses() if p in _PAD_EVENTS]
            events += self._stick()
        pg = self._pg
        keys: dict[int, MenuEvent] = {
            pg.K_UP: "up",
            pg.K_DOWN: "down",
            pg.K_LEFT: "left",
            pg.K_RIGHT: "right",
            pg.K_RETURN: "confirm",
            pg.K_KP_ENTER: "confirm",
            pg.K_BACKSPACE: "back",
            pg.K_ESCAPE: "back",
            pg.K_SPACE: "start",
            pg.K_r: "repeat",
        }
        for event in pg.event.get((pg.KEYDOWN, pg.QUIT)):
            if event.type == pg.QUIT:
                events.append("quit")
            elif event.key in keys:
                events.append(keys[event.key])
        return events

    def _stick(self) -> list[MenuEvent]:
        x, y = self.gamepad.left_stick()
        if self._stick_armed and max(abs(x), abs(y)) > _STICK_ON:
            self._stick_armed = False
            if abs(x) >= abs(y):
                return ["right" if x > 0 else "left"]
            return ["down" if y > 0 else "up"]
        if max(abs(x), abs(y)) < _STICK_OFF:
            self._stick_armed = True
        return []
