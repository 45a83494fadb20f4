"""kill -9 of a study's driver: its pool workers end with it and never hold its lock, so
``--resume`` works at once; a local Ray instance it started ends with it too."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from robosuite_sa.locking import DirectoryLock
from robosuite_sa.scripts import study
from robosuite_sa.study.journal import JOURNAL_FILE

REPO = Path(__file__).resolve().parents[2]
# Three ReachCube episodes on two workers: the third starts only when one of the first two
# ends, so a kill as the first ends lands in the middle of one.
STUDY = ["study1", "--participants", "1", "--tasks", "ReachCube/0", "--horizon", "30"]


def _start(args: list[str]) -> subprocess.Popen[str]:
    return subprocess.Popen(
        [sys.executable, *args],
        env={**os.environ, "PYTHONPATH": str(REPO)},
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )


def _children(pid: int) -> list[int]:
    path = Path(f"/proc/{pid}/task/{pid}/children")
    return [int(c) for c in path.read_text().split()] if path.exists() else []


def _descendants(pid: int) -> list[int]:
    found, todo = [], [pid]
    while todo:
        for child in _children(todo.pop()):
            found.append(child)
            todo.append(child)
    return found


def _running(pid: int) -> bool:
    """Alive and not a zombie (an orphan's zombie waits for init, holding nothing)."""
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except (FileNotFoundError, ProcessLookupError, IndexError):
        return False
    return state not in ("Z", "X")


def _wait(condition, timeout: float, what: str, proc: subprocess.Popen[str] | None = None):
    """``condition()``'s first true value within ``timeout`` seconds (a guard against a hang,
    not a timing test)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        value = condition()
        if value:
            return value
        if proc is not None and proc.poll() is not None:
            raise AssertionError(f"exited early ({proc.returncode}): {proc.stderr.read()}")
        time.sleep(0.05)
    raise AssertionError(f"timed out waiting for {what}")


def _names(pids: list[int]) -> list[str]:
    names = []
    for pid in pids:
        try:
            names.append(Path(f"/proc/{pid}/comm").read_text().strip())
        except OSError:
            continue
    return names


def ray_processes(pid: int) -> list[int]:
    """The Ray processes below ``pid`` (the reaper and other children left out)."""
    found = []
    for child in _descendants(pid):
        try:
            command = Path(f"/proc/{child}/cmdline").read_bytes().replace(b"\0", b" ")
        except OSError:
            continue
        if (b"/ray/" in command or command.startswith(b"ray::")) and b"reaper" not in command:
            found.append(child)
    return found


@pytest.mark.sim
@pytest.mark.parametrize("when", ["start-up", "mid-run"])
def test_kill_9_of_the_driver_ends_its_workers_and_resume_works_at_once(
    tmp_path: Path, when: str
) -> None:
    """(That a resume gives the uninterrupted run's CSV is tests/study/test_study_durable.py's.)"""
    out = tmp_path / "study"
    args = ["-m", "robosuite_sa.scripts.study", *STUDY, "--workers", "2", "--no-progress"]
    proc = _start([*args, "--out", str(out)])
    try:
        if when == "start-up":  # the pool's workers exist, no episode has finished
            _wait(lambda: len(_children(proc.pid)) == 2, 120, "the pool's workers", proc)
            workers = _children(proc.pid)
        else:
            _wait(
                lambda: (out / JOURNAL_FILE).exists() and (out / JOURNAL_FILE).stat().st_size,
                240,
                "a finished episode",
                proc,
            )
            workers = _children(proc.pid)
        assert len(workers) == 2
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(timeout=10)
        _wait(lambda: not any(_running(w) for w in workers), 5, "the orphaned workers to end")
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    # nobody holds the lock: the resume starts at once and finishes the study
    with DirectoryLock(out, "test"):
        pass
    assert study.main(["--resume", str(out), "--no-progress"]) == 0
    lines = (out / JOURNAL_FILE).read_text().splitlines()
    assert len({json.loads(line)["key"] for line in lines}) == len(lines) == 3  # none twice
    assert len((out / "episodes.csv").read_text().splitlines()) == 1 + 3


def test_the_lock_names_a_dead_holder_as_dead(tmp_path: Path) -> None:
    """A lock held by a process that inherited it (outside this package) from a dead pid."""
    from robosuite_sa.locking import DirectoryLocked

    (tmp_path / ".lock").write_text("999999999 study\n")
    holder = subprocess.Popen(
        [
            sys.executable,
            "-c",
            "import fcntl, sys, time; f = open(sys.argv[1], 'a');"
            "fcntl.flock(f, fcntl.LOCK_EX); print('held', flush=True); time.sleep(30)",
            str(tmp_path / ".lock"),
        ],
        stdout=subprocess.PIPE,
        text=True,
    )
    try:
        assert holder.stdout is not None and holder.stdout.readline() == "held\n"
        with pytest.raises(DirectoryLocked) as exc:
            DirectoryLock(tmp_path, "study").acquire()
        message = str(exc.value)
        assert "names pid 999999999 (study), which no longer runs" in message
        assert f"fuser {tmp_path / '.lock'}" in message
    finally:
        holder.kill()
        holder.wait()


def test_a_forked_child_does_not_hold_the_lock(tmp_path: Path) -> None:
    lock = DirectoryLock(tmp_path, "study").acquire()
    pid = os.fork()
    if pid == 0:  # the child: sleep, holding whatever it inherited
        time.sleep(5)
        os._exit(0)
    try:
        lock.release()
        with DirectoryLock(tmp_path, "second"):  # free although the child still runs
            pass
    finally:
        os.kill(pid, signal.SIGKILL)
        os.waitpid(pid, 0)


@pytest.mark.slow
def test_a_local_ray_instance_ends_with_a_killed_driver(tmp_path: Path) -> None:
    pytest.importorskip("ray")
    driver = _start(
        [
            "-c",
            "import sys, time\n"
            "from robosuite_sa.study.executor import RayExecutor\n"
            "RayExecutor(1)\n"
            "print('up', file=sys.stderr, flush=True)\n"
            "time.sleep(120)\n",
        ]
    )
    try:
        assert driver.stderr is not None
        line = ""
        while line.strip() != "up":
            line = driver.stderr.readline()
            assert line, "the driver ended before Ray was up"
        time.sleep(1.0)  # the raylet's agents start after it
        processes = ray_processes(driver.pid)
        assert {"raylet", "gcs_server"} <= set(_names(processes)), _names(processes)
        os.kill(driver.pid, signal.SIGKILL)
        driver.wait(timeout=10)
        try:
            _wait(lambda: not any(_running(p) for p in processes), 20, "Ray's processes")
        except AssertionError:
            left = _names([p for p in processes if _running(p)])
            raise AssertionError(f"Ray's processes outlived the driver: {left}") from None
    finally:
        if driver.poll() is None:
            os.killpg(driver.pid, signal.SIGKILL)
