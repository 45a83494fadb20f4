"""A recorded study small enough for the suite, shared by the fit's tests (built once)."""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

import pytest


@dataclasses.dataclass
class Recorded:
    """Two recorded episodes of one simulated participant (ReachCube, 30 steps at most)."""

    root: Path
    episodes: list[Any]  # the EpisodeSpecs run
    traces: dict[str, Any]  # per mode, the study's own trace of the episode
    rows: dict[str, Any]  # per mode, the study's CSV row of the episode


@pytest.fixture(scope="session")
def recorded(tmp_path_factory: pytest.TempPathFactory) -> Recorded:
    """``study1`` with ``--record``: participant 0 on ReachCube layout 0, teleop and
    communication, each episode run in this process (as the study's single worker runs it)."""
    from robosuite_sa.study.participant_episode import run_episode
    from robosuite_sa.study.runner import build_episodes, study_preset

    root = tmp_path_factory.mktemp("recorded")
    spec = study_preset("study1", participants=1, tasks=["ReachCube/0"], horizon=30)
    spec = dataclasses.replace(spec, modes=("teleop", "communication"), record_dir=str(root))
    episodes = build_episodes(spec)
    traces, rows = {}, {}
    for ep in episodes:
        rows[ep.mode], traces[ep.mode] = run_episode(ep)
    return Recorded(root, episodes, traces, rows)
