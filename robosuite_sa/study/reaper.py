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
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

__all__ = ["Reaper", "start_reaper"]

logger = logging.getLogger(__name__)

#: Seconds between two looks at the driver's process tree.
POLL_S = 0.25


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


def _family(ray_dir: str, driver: int, tracked: dict[int, float]) -> None:
    """Add to ``tracked`` (pid: start time) the driver's children that run from ``ray_dir``,
    and every process below them or below one tracked before (one look at the process table)."""
    import psutil

    children: dict[int, list[Any]] = {}
    for process in psutil.process_iter(["ppid", "create_time"]):
        children.setdefault(process.info["ppid"], []).append(process)
    me = os.getpid()
    todo = []
    for child in children.get(driver, []):
        try:
            if child.pid != me and ray_dir in " ".join(child.cmdline()):
                todo.append(child)
        except psutil.Error:
            continue
    todo += [process for pid, started in tracked.items() for process in _same(pid, started)]
    while todo:
        process = todo.pop()
        if process.info.get("create_time") is None:
            continue
        tracked.setdefault(process.pid, process.info["create_time"])
        todo.extend(children.get(process.pid, []))


def _same(pid: int, started: float) -> list[Any]:
    """``[psutil.Process(pid)]`` if that process still runs (same start time), else []."""
    import psutil

    try:
        process = psutil.Process(pid)
        if process.create_time() == started:
            process.info = {"create_time": started}
            return [process]
    except psutil.Error:
        pass
    return []


def _kill(tracked: dict[int, float]) -> int:
    """Kill every tracked process still running; how many were."""
    import psutil

    alive = [p for pid, started in tracked.items() for p in _same(pid, started)]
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
    while True:
        ready, _, _ = select.select([stdin], [], [], POLL_S)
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
