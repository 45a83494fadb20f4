"""What the session tests share: short whole sessions with --device sim."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

#: Study 2 with 2 tasks and 2 modes plus teleop, a short horizon, unpaced, no camera.
OPTIONS = [
    "study2",
    "--device",
    "sim",
    "--tasks",
    "Seasoning",
    "Drink",
    "--modes",
    "teleop",
    "learning",
    "aligned",
    "--horizon",
    "12",
    "--practice",
    "1",
    "--max-fr",
    "0",
    "--no-scene",
    "--size",
    "256",
]
ANSWERS = {
    1: {"control": {"teleop": 5, "learning": 3, "aligned": 6}, "assistance": 5},
    2: {"control": {"teleop": 4, "learning": 4, "aligned": 7}, "assistance": {"aligned": 6}},
}


def read_jsonl(path: Path) -> list[dict[str, Any]]:
    return [json.loads(line) for line in path.read_text().splitlines() if line.strip()]


def answers_file(directory: Path, participant: int) -> Path:
    path = directory / f"answers-{participant}.json"
    path.write_text(json.dumps(ANSWERS[participant]))
    return path
