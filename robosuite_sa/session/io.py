"""What the participant sees and presses: the window, the screens and the input devices.

:class:`SessionIO` owns the one pygame window (:class:`~robosuite_sa.render.window.Window`, as
teleop opens it), the :class:`~robosuite_sa.render.screens.ScreenPainter`, the menu input
(:class:`~robosuite_sa.session.controls.Controls`) and the trial's action source: the pad
(:class:`~robosuite_sa.session.controls.SessionGamepad`), the keyboard, or, with
``--device sim``, the simulated participant on a virtual pad
(:class:`~robosuite_sa.session.sim.SimPadSource`, its presses on the screens by
:class:`~robosuite_sa.session.sim.SimHand`).
"""

from __future__ import annotations

import contextlib
import logging
from collections.abc import Callable, Iterator
from typing import Any

from robosuite_sa.session.app import SessionOptions, SessionQuit, pace, sim_operator_for
from robosuite_sa.session.controls import (
    Controls,
    MenuEvent,
    SessionGamepad,
    SessionKeyboard,
    TrialSource,
)
from robosuite_sa.session.design import PlannedTrial
from robosuite_sa.session.questionnaire import Item, Questionnaire
from robosuite_sa.session.trial import TrialOutcome

__all__ = ["KEYS_HINT", "SessionIO"]

logger = logging.getLogger(__name__)

KEYS_HINT = {
    "gamepad": ("Press Start to begin", "Move: stick or d-pad    A: confirm    B: back"),
    "sim": ("Press Start to begin", "Move: stick or d-pad    A: confirm    B: back"),
    "keyboard": ("Press Space to begin", "Move: arrow keys    Enter: confirm    Backspace: back"),
}
"""Per device: what begins a trial, and how a Likert item is answered."""
RESEARCHER = "Researcher: R marks this trial invalid and repeats it"


class SessionIO:
    """The window, the screens and the input of one session.

    Args:
        options: the session's options (device, size, camera, pacing, scene).
        window: the window (``size``, ``show(frame)``, ``close()``).
        painter: draws the screens.
        pad: the virtual pad of ``--device sim`` (None otherwise).
        hand: presses the simulated participant's buttons on the screens (sim only).
    """

    def __init__(
        self,
        options: SessionOptions,
        window: Any,
        painter: Any,
        *,
        pad: Any = None,
        hand: Any = None,
    ) -> None:
        self.options = options
        self.window, self.painter = window, painter
        self.pad, self.hand = pad, hand
        self.gamepad: SessionGamepad | None = None
        self.keyboard: SessionKeyboard | None = None
        self.controls = Controls(None)
        unpaced = options.max_fr == 0
        self._frame = pace(0.0 if unpaced else 1.0 / 60.0)
        self.shown: list[tuple[str, Any]] = []
        """The last screen shown, as ``(kind, layout)`` (the tests read it)."""

    @classmethod
    def open(cls, options: SessionOptions) -> SessionIO:
        """The window and, for ``--device sim``, the virtual pad."""
        from robosuite_sa.render.screens import ScreenPainter
        from robosuite_sa.render.window import Window

        pad = hand = None
        if options.device == "sim":
            from robosuite_sa.devices import VirtualPad
            from robosuite_sa.session.sim import SimHand

            pad = VirtualPad()
            hand = SimHand(pad)
        window = Window(options.size, f"robosuite-sa session: participant {options.participant}")
        return cls(options, window, ScreenPainter(options.size), pad=pad, hand=hand)

    # ------------------------------------------------------------------ devices
    def prepare_env(self, env: Any) -> None:
        """Make the input device for ``env`` (the first time), or point it at ``env``."""
        if self.options.device == "keyboard":
            if self.keyboard is None:
                self.keyboard = SessionKeyboard(int(env.action_dim))
            return
        if self.gamepad is None:
            self.gamepad = SessionGamepad(env)
            self.controls = Controls(self.gamepad)
        else:
            self.gamepad.use_env(env)

    def belief_listeners(self) -> list[Any]:
        """The wrapper's belief listeners: the person's pad rumbles as teleop's does."""
        if self.options.device == "gamepad" and self.gamepad is not None:
            return [self.gamepad.notify_belief]
        return []

    def trial_source(self, env: Any, spec: Any, config: Any) -> TrialSource:
        """The trial's action source, with "give up?" asked on Back (Esc)."""
        from robosuite_sa.sources import GamepadSource

        if self.hand is not None:
            self.hand.rest()
        self.controls.end()
        inner: Any
        if self.options.device == "sim":
            from robosuite_sa.session.sim import SimPadSource

            inner = SimPadSource(env, self.gamepad, self.pad, sim_operator_for(env, spec, config))
        elif self.options.device == "gamepad":
            inner = GamepadSource(env, self.gamepad, back="save")
        else:
            inner = self.keyboard
        return TrialSource(inner, self.confirm_give_up)

    @contextlib.contextmanager
    def trial_view(self, wrapper: Any) -> Iterator[Callable[[float], None] | None]:
        """The window during a trial: the camera, drawn off the control loop, as teleop
        shows it (or, without the scene, a plain screen); yields the loop's ``idle``."""
        if not self.options.scene:
            frame, layout = self.painter.message("Go!", "The round is running.")
            self.window.show(frame)
            self.shown = [("running", layout)]
            yield None
            return
        from robosuite_sa.render.live import live_view

        view = live_view(wrapper, self.window, camera=self.options.camera)
        try:
            yield view.idle
            view.flush()
        finally:
            view.close()

    # ------------------------------------------------------------------ screens
    def _screen(
        self,
        kind: str,
        frame: Any,
        layout: Any,
        accept: dict[MenuEvent, Any],
        state: dict[str, Any] | None = None,
    ) -> Any:
        """Show one screen until an event of ``accept`` (its value is returned)."""
        self.controls.begin()
        self.shown = [(kind, layout)]
        while True:
            self.window.show(frame)
            if self.hand is not None:
                self.hand.on_screen(kind, state or {})
            for event in self.controls.poll():
                if event == "quit":
                    raise SessionQuit("the window was closed")
                if event in accept:
                    return accept[event]
            self._frame()

    def message(
        self,
        kind: str,
        title: str,
        body: str,
        hint: str,
        footer: str = "",
        accept: dict[MenuEvent, Any] | None = None,
    ) -> Any:
        """A message screen; Start (or A) goes on."""
        frame, layout = self.painter.message(title, body, hint, footer)
        return self._screen(kind, frame, layout, accept or {"start": True, "confirm": True})

    def instruction(self, planned: PlannedTrial, text: tuple[str, str], total: int) -> None:
        """The trial's instruction screen; Start begins it."""
        title, body = text
        begin = KEYS_HINT[self.options.device][0]
        self.message(
            "instruction",
            title,
            body,
            begin,
            f"trial {planned.trial_id} of {total}",
            accept={"start": True},
        )

    def confirm_give_up(self) -> bool:
        """ "Give up this round?": A (Enter) gives up, B (Backspace) goes on."""
        if self.hand is not None:
            self.hand.rest()
        result = self.message(
            "give_up",
            "Give up this round?",
            "The robot stops and the round ends.",
            "A: yes, give up     B: no, go on",
            accept={"confirm": True, "back": False},
        )
        self.controls.end()
        return bool(result)

    def result(self, planned: PlannedTrial, outcome: TrialOutcome) -> bool:
        """The result screen; True when the researcher marks the trial invalid (R)."""
        row = outcome.row
        if row["success"]:
            title, body = "Well done!", "You finished the task."
        elif row["ended"] == "gave_up":
            title, body = "Round stopped", "You gave up this round."
        else:
            title, body = "Time is up", "The time for this round is over."
        hint = "Press A to go on" if self.options.device != "keyboard" else "Press Enter to go on"
        return bool(
            self.message(
                "result",
                title,
                body,
                hint,
                RESEARCHER,
                accept={"confirm": False, "start": False, "repeat": True},
            )
        )

    def questionnaire(
        self,
        questionnaire: Questionnaire,
        items: list[Item],
        record: Callable[[Item, int], None],
        want: Callable[[Item], int] | None,
    ) -> None:
        """Ask ``items`` one at a time; each confirmed answer goes to ``record``. Left and
        right (or up and down) move the mark, A confirms, B goes back to the item before."""
        scale = questionnaire.scale
        keys = KEYS_HINT[self.options.device][1]
        if questionnaire.intro:
            self.message(
                "intro",
                "A few questions",
                questionnaire.intro,
                "Press A to start" if self.options.device != "keyboard" else "Press Enter to start",
            )
        marked: dict[str, int] = {}
        i = 0
        while i < len(items):
            item = items[i]
            value = marked.get(item.id, scale.midpoint)
            self.controls.begin()
            while True:
                frame, layout = self.painter.likert(
                    f"Question {i + 1} of {len(items)}",
                    item.text,
                    scale.points,
                    scale.low,
                    scale.high,
                    value,
                    labels=scale.labels,
                    hint=keys,
                )
                self.shown = [("likert", layout)]
                self.window.show(frame)
                if self.hand is not None and want is not None:
                    self.hand.on_screen("likert", {"marked": value, "want": want(item)})
                step = None
                for event in self.controls.poll():
                    if event == "quit":
                        raise SessionQuit("the window was closed")
                    if event in ("left", "down"):
                        value = max(1, value - 1)
                    elif event in ("right", "up"):
                        value = min(scale.points, value + 1)
                    elif event == "confirm":
                        step = 1
                        break
                    elif event == "back" and i > 0:
                        step = -1
                        break
                marked[item.id] = value
                if step == 1:
                    record(item, value)
                if step is not None:
                    i += step
                    break
                self._frame()

    def close(self) -> None:
        """Close the devices and the window."""
        if self.gamepad is not None:
            self.gamepad.close()
        if self.pad is not None:
            self.pad.detach()
        self.window.close()
