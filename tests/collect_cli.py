"""The collect command line the subprocess tests of collection start (tests/ is on sys.path)."""

from __future__ import annotations


def paced_collect_args(episodes: int, *extra: str) -> list[str]:
    """``python -m robosuite_sa.scripts.collect`` arguments for sim ReachCube episodes, paced at
    the control rate, 20 steps/s: an episode (about 35 steps) lasts over 1.5 s, long enough to
    race or signal (a test acts within a few tens of ms of the file it waits for). Issue 21: 10
    steps/s before, which only made the tests wait longer."""
    return [
        "-m",
        "robosuite_sa.scripts.collect",
        "--device",
        "sim",
        "--task",
        "reachcube",
        "--episodes",
        str(episodes),
        "--horizon",
        "60",
        "--max_fr",
        "20",
        *extra,
        "--quiet",
    ]
