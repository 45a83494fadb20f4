"""During a trial the window shows the camera, drawn by the live view as teleop's is."""

from __future__ import annotations

import contextlib
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest

pytestmark = [pytest.mark.sim, pytest.mark.render]


def test_the_trial_shows_the_scene_between_the_screens(
    tmp_path: Path, run_session: Callable[..., int], monkeypatch: pytest.MonkeyPatch
) -> None:
    from robosuite_sa.render.window import Window
    from robosuite_sa.session.io import SessionIO

    shown: list[tuple[str, np.ndarray]] = []
    show = Window.show

    def record(self: Any, frame: np.ndarray) -> None:
        shown.append((self._kind, frame.copy()))
        show(self, frame)

    @contextlib.contextmanager
    def view(self: SessionIO, wrapper: Any) -> Iterator[Any]:
        self.window._kind = "trial"
        try:
            with original(self, wrapper) as idle:
                yield idle
        finally:
            self.window._kind = "screen"

    original = SessionIO.trial_view
    monkeypatch.setattr(Window, "show", record)
    monkeypatch.setattr(Window, "_kind", "screen", raising=False)
    monkeypatch.setattr(SessionIO, "trial_view", view)
    argv = [
        "study2",
        "--participant",
        "1",
        "--out",
        str(tmp_path / "p"),
        "--device",
        "sim",
        "--tasks",
        "Seasoning",
        "--modes",
        "teleop",
        "--practice",
        "0",
        "--horizon",
        "8",
        "--max-fr",
        "0",
        "--size",
        "256",
    ]
    assert run_session(argv) == 0
    trial = [f for kind, f in shown if kind == "trial"]
    screens = [f for kind, f in shown if kind == "screen"]
    assert trial and screens
    # the scene has many colours; a screen has its background, text and the marks only
    colours = len(np.unique(trial[-1].reshape(-1, 3), axis=0))
    assert colours > 10 * len(np.unique(screens[0].reshape(-1, 3), axis=0))
