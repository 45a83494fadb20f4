"""Short whole sessions with --device sim, shared by the session tests."""

from __future__ import annotations

import contextlib
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import pytest
from session_run import OPTIONS, answers_file


@pytest.fixture(scope="session")
def run_session() -> Callable[..., int]:
    """Run ``robosuite-sa-session`` in this process (pygame shut down after)."""

    def run(argv: list[str]) -> int:
        import pygame

        from robosuite_sa.scripts.session import main

        try:
            return main(argv)
        finally:
            pygame.quit()

    return run


@pytest.fixture(scope="session")
def two_sessions(
    tmp_path_factory: pytest.TempPathFactory, run_session: Callable[..., int]
) -> dict[int, Path]:
    """Participants 1 and 2, each a whole session; in participant 2's the researcher marks
    trial t03 invalid on its result screen (R), and the participant gives up trial t04
    (Back at its 5th step, then A)."""
    root = tmp_path_factory.mktemp("sessions")
    out = {}
    for p in (1, 2):
        if p == 2:
            with _researcher_and_quitter():
                out[p] = root / f"p{p:02d}"
                argv = [
                    *OPTIONS,
                    "--participant",
                    "2",
                    "--out",
                    str(out[p]),
                    "--answers",
                    str(answers_file(root, p)),
                ]
                assert run_session(argv) == 0
            continue
        out[p] = root / f"p{p:02d}"
        argv = [
            *OPTIONS,
            "--participant",
            str(p),
            "--out",
            str(out[p]),
            "--answers",
            str(answers_file(root, p)),
        ]
        assert run_session(argv) == 0
    return out


@contextlib.contextmanager
def _researcher_and_quitter() -> Iterator[None]:
    """R on the third result screen (trial t03's), Back at the 5th step of the fifth trial run
    (t04: t03 runs twice) and A on "give up?"."""
    import pygame

    from robosuite_sa.session.sim import SimHand, SimPadSource

    on_screen, start, action = SimHand.on_screen, SimPadSource.start, SimPadSource.action
    count = {"result": 0, "runs": 0, "steps": 0}

    def screen(self: Any, kind: str, state: dict[str, Any]) -> None:
        if kind == "result" and self._held is None:
            count["result"] += 1
            if count["result"] == 3:
                pygame.event.post(pygame.event.Event(pygame.KEYDOWN, key=pygame.K_r))
                return
        if kind == "give_up":
            self.pad.release("back")
            if self._held is None:
                self.tap("a")
                return
        on_screen(self, kind, state)

    def begin(self: Any) -> None:
        count["runs"] += 1
        count["steps"] = 0
        start(self)

    def act(self: Any, hud: Any) -> Any:
        count["steps"] += 1
        if count["runs"] == 5 and count["steps"] == 5:
            self.pad.press("back")
        return action(self, hud)

    SimHand.on_screen, SimPadSource.start, SimPadSource.action = screen, begin, act
    try:
        yield
    finally:
        SimHand.on_screen, SimPadSource.start, SimPadSource.action = on_screen, start, action
