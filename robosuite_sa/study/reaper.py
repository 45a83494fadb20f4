"""Ends a local Ray instance's processes when the study that started it ends, even by kill -9.

``ray.init()`` starts Ray's GCS, raylet and helpers as children of the driver (the study). Ray
ends the GCS and the raylet with the driver, but not the raylet's agents
(``ray::DashboardAgent``, ``ray::RuntimeEnvAgent``, about 80 MB each), which then wait for a
GCS that is gone, forever. :func:`start_reaper` starts this file as a script (``python -I
reaper.py DRIVER_PID RAY_DIR``) beside the driver, with the read end of a pipe whose write end
only the driver holds. The reaper follows the driver's Ray processes (its children whose
command runs from Ray's package directory, and every process below them) and, once the pipe
reaches its end (the driver closed it, or died), kills those still running. It ignores Ctrl-C
and SIGTERM (a terminal sends them to the whole process group): it ends when the driver does.
"""

from __future__ import annotations

import logging
import os
import select
import signal
import subprocess
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

__all__ = ["Reaper", "start_reaper"]

logger = logging.getLogger(__name__)

#: Seconds between two looks at the driver's process tree while Ray starts (its first
#: ``STARTUP_S`` seconds), then after.
POLL_S = (0.25, 1.0)
STARTUP_S = 30.0


@dataclass
class Reaper:
    """The reaper process and the write end of its pipe (held by the driver only)."""

    process: subprocess.Popen[bytes]
    pipe: int | None

    def close(self, timeout_s: float = 10.0) -> None:
        """Tell the reaper the driver is done (it kills what Ray left running) and wait."""
        pipe, self.pipe = self.pipe, None
        if pipe is None:
            return
        os.close(pipe)
        try:
            self.process.wait(timeout=timeout_s)
        except subprocess.TimeoutExpired:
            logger.warning("the Ray reaper (pid %d) did not end; killing it", self.process.pid)
            self.process.kill()
            self.process.wait()


def start_reaper(ray_dir: str, timeout_s: float = 30.0) -> Reaper | None:
    """Start the reaper of this process's Ray processes (those run from ``ray_dir``) and wait
    until it follows them.

    It runs this file as a script (``python -I``), so that it starts in a fraction of a second
    (the package's import of robosuite takes seconds, long enough to miss a kill during Ray's
    start-up). Returns None where it cannot work (not POSIX, or no psutil): the local instance
    then ends only with a driver that ends normally.
    """
    if os.name != "posix":
        return None
    try:
        import psutil  # noqa: F401  (Ray's own dependency)
    except ImportError:
        return None
    read_end, write_end = os.pipe()  # not inheritable: only this process holds the write end
    try:
        process = subprocess.Popen(
            [sys.executable, "-I", __file__, str(os.getpid()), ray_dir],
            stdin=read_end,
            stdout=subprocess.PIPE,
            close_fds=True,
        )
    except OSError:
        os.close(write_end)
        raise
    finally:
        os.close(read_end)
    reaper = Reaper(process, write_end)
    assert process.stdout is not None
    ready, _, _ = select.select([process.stdout], [], [], timeout_s)
    if not ready or process.stdout.readline() != b"following\n":
        reaper.close(timeout_s=1.0)
        logger.warning("the Ray reaper did not start: Ray may outlive a killed study")
        return None
    process.stdout.close()
    return reaper


def _children(pid: int) -> list[int]:
    """The children of ``pid``: from ``/proc/PID/task/*/children`` (Linux; one small read per
    thread), else from psutil's scan of every process."""
    import psutil

    tasks = Path(f"/proc/{pid}/task")
    if tasks.is_dir():
        found: list[int] = []
        try:
            for task in tasks.iterdir():
                found += [int(c) for c in (task / "children").read_text().split()]
            return found
        except OSError:
            pass  # gone, or no CONFIG_PROC_CHILDREN: ask psutil
    try:
        return [c.pid for c in psutil.Process(pid).children()]
    except psutil.Error:
        return []


def _family(ray_dir: str, driver: int, tracked: dict[int, float]) -> None:
    """Add to ``tracked`` (pid: start time) the driver's children that run from ``ray_dir``,
    and every process below them or below one tracked before."""
    import psutil

    todo = []
    for pid in _children(driver):
        if pid == os.getpid() or pid in tracked:
            continue
        try:
            if ray_dir in " ".join(psutil.Process(pid).cmdline()):
                todo.append(pid)
        except psutil.Error:
            continue
    todo += [pid for pid, started in tracked.items() if _same(pid, started)]
    seen: set[int] = set()
    while todo:
        pid = todo.pop()
        if pid in seen:
            continue
        seen.add(pid)
        if pid not in tracked:
            try:
                tracked[pid] = psutil.Process(pid).create_time()
            except psutil.Error:
                continue
        todo.extend(_children(pid))


def _same(pid: int, started: float) -> Any:
    """``psutil.Process(pid)`` if that process still runs (the same start time), else None."""
    import psutil

    try:
        process = psutil.Process(pid)
        return process if process.create_time() == started else None
    except psutil.Error:
        return None


def _kill(tracked: dict[int, float]) -> int:
    """Kill every tracked process still running; how many were."""
    import psutil

    alive = [p for p in (_same(pid, t) for pid, t in tracked.items()) if p is not None]
    for process in alive:
        try:
            process.kill()
        except psutil.Error:
            continue
    psutil.wait_procs(alive, timeout=5)
    return len(alive)


def main(argv: Sequence[str]) -> int:
    """``python reaper.py DRIVER_PID RAY_DIR`` (stdin: the driver's pipe)."""
    import psutil

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
    driver, ray_dir = int(argv[0]), argv[1]
    tracked: dict[int, float] = {}
    _family(ray_dir, driver, tracked)
    sys.stdout.write("following\n")
    sys.stdout.flush()
    stdin = sys.stdin.fileno()
    started = time.monotonic()
    while True:
        poll = POLL_S[0] if time.monotonic() - started < STARTUP_S else POLL_S[1]
        ready, _, _ = select.select([stdin], [], [], poll)
        if ready and not os.read(stdin, 4096):
            break  # the pipe's end: the driver closed it or died
        if os.getppid() != driver or not psutil.pid_exists(driver):
            break
        _family(ray_dir, driver, tracked)
    _family(ray_dir, driver, tracked)  # what the tracked processes started last
    _kill(tracked)
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
