"""A trial's source: "give up?" answered no goes on with the same trial, the pad in control."""

from __future__ import annotations

from typing import Any

import numpy as np

from robosuite_sa.session.controls import TrialSource
from robosuite_sa.sources import GamepadSource


class _Robot:
    arms = ("right",)

    def create_action_vector(self, full: dict[str, Any]) -> np.ndarray:
        return np.concatenate([full["right"], [full["grip"]]])


class _Env:
    robots = (_Robot(),)


class _Pad:
    """Two pushes, then Back (the pad's "end the episode"), then two more pushes."""

    def __init__(self) -> None:
        self.script: list[Any] = [0.1, 0.2, None, 0.3, 0.4]
        self.episode_end_requested = False
        self.started = 0
        self.grasp: list[bool] = []

    def start_control(self) -> None:
        self.started += 1
        self.episode_end_requested = False

    def set_grasp(self, closed: bool) -> None:
        self.grasp.append(closed)

    def input2action(self) -> dict[str, Any] | None:
        x = self.script.pop(0)
        if x is None:
            self.episode_end_requested = True
            return None
        return {"right_delta": np.full(6, x), "grip": 1.0}


def test_declining_to_give_up_resumes_the_trial_with_no_end_left_over() -> None:
    pad = _Pad()
    inner = GamepadSource(_Env(), pad, back="quit")
    asked: list[bool] = []
    source = TrialSource(inner, confirm=lambda: asked.append(True) or False)
    source.start()
    got = [source.action(None) for _ in range(4)]
    assert [a[0] for a in got] == [0.1, 0.2, 0.3, 0.4]  # Back asked, declined, the trial went on
    assert asked == [True] and not source.gave_up and source.pauses == 1
    assert pad.started == 2 and pad.grasp == [True]  # control back, the gripper as it was (closed)
    assert not inner.quit_requested  # Back's end does not linger after the resume
