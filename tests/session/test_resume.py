"""kill -9 in the middle of a trial, then --resume: nothing finished is lost or doubled."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

import pytest
from session_run import OPTIONS, answers_file, read_jsonl

from robosuite_sa.study.journal import ROW_FIELDS

pytestmark = [pytest.mark.sim]

#: What a resumed session must reproduce (the rest is the wall clock and the loop's timing).
SAME = [*ROW_FIELDS, "trial", "trial_id", "attempt", "practice", "repeated", "ended", "demo"]


def test_kill_9_in_a_trial_then_resume_equals_an_uninterrupted_session(
    two_sessions: dict[int, Path],
    tmp_path: Path,
    run_session: Callable[..., int],
    capsys: pytest.CaptureFixture[str],
) -> None:
    out = tmp_path / "p01"
    # paced, so that a trial lasts long enough to be killed in
    argv = [
        *OPTIONS,
        "--participant",
        "1",
        "--out",
        str(out),
        "--answers",
        str(answers_file(tmp_path, 1)),
    ]
    argv[argv.index("--max-fr") + 1] = "30"
    env = {**os.environ, "SDL_VIDEODRIVER": "dummy", "PYTHONUNBUFFERED": "1"}
    child = subprocess.Popen(
        [sys.executable, "-m", "robosuite_sa.scripts.session", *argv],
        stderr=subprocess.PIPE,
        stdout=subprocess.DEVNULL,
        text=True,
        env=env,
    )
    try:
        for line in child.stderr:  # the third trial has started: kill it in its middle
            if "trial t03 attempt 1 starts" in line:
                time.sleep(0.15)
                break
        child.send_signal(signal.SIGKILL)
    finally:
        child.wait(timeout=60)
    before = read_jsonl(out / "episodes.jsonl")
    assert [e["row"]["trial_id"] for e in before] == ["t01", "t02"]  # t03 was in progress
    answered = read_jsonl(out / "answers.jsonl")

    capsys.readouterr()
    assert run_session(["--resume", str(out)]) == 0
    assert "resumes at trial t03" in capsys.readouterr().err

    after = read_jsonl(out / "episodes.jsonl")
    reference = read_jsonl(two_sessions[1] / "episodes.jsonl")
    assert after[:2] == before  # the finished trials, kept as they were
    assert [e["row"]["trial_id"] for e in after] == [f"t{k:02d}" for k in range(1, 9)]
    assert [{k: e["row"][k] for k in SAME} for e in after] == [
        {k: e["row"][k] for k in SAME} for e in reference
    ]
    assert [e["key"] for e in after] == [e["key"] for e in reference]
    answers = read_jsonl(out / "answers.jsonl")
    assert answers[: len(answered)] == answered
    keys = [(a["trial_id"], a["item"]) for a in answers]
    assert len(keys) == len(set(keys))  # each answer once
    strip = [{k: v for k, v in a.items() if k != "answered_at"} for a in answers]
    ref = [
        {k: v for k, v in a.items() if k != "answered_at"}
        for a in read_jsonl(two_sessions[1] / "answers.jsonl")
    ]
    assert strip == ref
    session = json.loads((out / "session.json").read_text())
    assert (
        session["design"]["order"]
        == json.loads((two_sessions[1] / "session.json").read_text())["design"]["order"]
    )
    # the killed trial's demo was never written: one episode file per row
    files = sorted(p.name for p in (out / "demos").rglob("ep_*.hdf5"))
    assert len(files) == 8
