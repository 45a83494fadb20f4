"""Short whole sessions with --device sim, shared by the session tests."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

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
    """Participants 1 and 2, each a whole session."""
    root = tmp_path_factory.mktemp("sessions")
    out = {}
    for p in (1, 2):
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
