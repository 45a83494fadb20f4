"""The questionnaire screen, driven with the virtual pad through SDL, and what it shows."""

from __future__ import annotations

from types import SimpleNamespace
from typing import Any

import numpy as np
import pytest

from robosuite_sa.render.screens import BOX, MARK, ScreenPainter
from robosuite_sa.session.app import SessionOptions
from robosuite_sa.session.io import SessionIO
from robosuite_sa.session.questionnaire import default_questionnaire

pytestmark = pytest.mark.usefixtures("quit_pygame")


class ScriptedHand:
    """Presses the buttons of a script on the virtual pad, one tap per two frames, and keeps
    the frames and layouts it was shown."""

    def __init__(self, pad: Any, script: list[str], io: SessionIO) -> None:
        self.pad, self.script, self.io = pad, list(script), io
        self.held: str | None = None
        self.seen: list[tuple[int, str]] = []

    def rest(self) -> None:
        if self.held is not None:
            self.pad.release(self.held)
            self.held = None

    def on_screen(self, kind: str, state: dict[str, Any]) -> None:
        _, layout = self.io.shown[0]
        self.seen.append((layout.marked, layout.text().split("\n")[1]))
        if self.held is not None:
            self.rest()
        elif self.script:
            self.held = self.script.pop(0)
            self.pad.press(self.held)


def _io(script: list[str]) -> tuple[SessionIO, ScriptedHand]:
    from robosuite_sa.devices import VirtualPad
    from robosuite_sa.render.window import Window

    options = SessionOptions(study="study2", participant=1, device="sim", max_fr=0)
    pad = VirtualPad()
    io = SessionIO(options, Window(320, "test"), ScreenPainter(320), pad=pad)
    hand = ScriptedHand(pad, script, io)
    io.hand = hand
    fake_env = SimpleNamespace(robots=[SimpleNamespace(arms=["right"])])
    io.prepare_env(fake_env)  # the session's pad reads the virtual one
    return io, hand


def test_move_confirm_and_go_back_record_the_answers_given() -> None:
    q = default_questionnaire("study2")
    items = q.after_condition("aligned")
    # the intro: A; item 1: right twice (6), A; item 2: B (back to item 1, still 6), left
    # (5), A; item 2: down (3), A; item 3: A (4); item 4: right x3 (7), right (stays 7), A
    script = [
        "a",
        "dpright",
        "dpright",
        "a",
        "b",
        "dpleft",
        "a",
        "dpdown",
        "a",
        "a",
        "dpright",
        "dpright",
        "dpright",
        "dpright",
        "a",
    ]
    io, hand = _io(script)
    recorded: list[tuple[str, int]] = []
    io.questionnaire(q, items, lambda item, v: recorded.append((item.id, v)), want=lambda i: 1)
    assert recorded == [
        ("control", 6),
        ("control", 5),
        ("assistance", 3),
        ("predicted", 4),
        ("adapted", 7),
    ]
    assert not hand.script
    # every item was shown with its text, its mark starting at the midpoint
    for item in items:
        assert (4, item.text) in hand.seen
    assert (6, items[0].text) in hand.seen and (7, items[3].text) in hand.seen
    io.close()


def test_the_item_shows_its_text_and_the_marked_answer() -> None:
    painter = ScreenPainter(512)
    q = default_questionnaire("study2")
    item = q.item("predicted")
    frames = {}
    for marked in (2, 6):
        frame, layout = painter.likert(
            "Question 3 of 4", item.text, 7, q.scale.low, q.scale.high, marked, hint="A: confirm"
        )
        frames[marked] = frame
        assert layout.marked == marked and len(layout.boxes) == 7
        # the text lines are where the layout says, drawn as the painter draws that string
        for line in layout.lines:
            crop = frame[line.rect.slices]
            assert np.array_equal(
                crop,
                painter.text(line.text, line.px, line.color, line.background)[
                    : crop.shape[0], : crop.shape[1]
                ],
            )
        assert item.text.split()[0] in layout.text()
        assert " ".join(layout.text().split("\n")[1:3]).startswith("The robot correctly")
        # the marked box is filled yellow, the others grey (the number's pixels aside)
        for k, box in enumerate(layout.boxes, start=1):
            corner = frame[box.y + 1, box.x + 1]
            assert tuple(corner) == (MARK if k == marked else BOX)
    changed = np.any(frames[2] != frames[6], axis=2)
    ys, xs = np.nonzero(changed)
    # only the answer row changed between the two marks
    row = layout.boxes[0]
    assert ys.min() >= row.y and ys.max() < row.bottom
    assert xs.min() >= layout.boxes[1].x and xs.max() < layout.boxes[5].right
