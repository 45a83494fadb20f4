"""An exclusive lock on a directory that the kernel releases when its holder dies.

A collection directory or a study's output directory is written by one process at a time.
:class:`DirectoryLock` takes ``fcntl.flock(LOCK_EX | LOCK_NB)`` on ``DIR/.lock`` and writes the
holder's pid and purpose into it; a second process gets :class:`DirectoryLocked` naming them.
The lock belongs to the open file, so a crash or ``kill -9`` never leaves a stale lock: the
file stays, the lock goes with the process.

A ``flock`` is shared by every descriptor of the open file, forked children's included: a pool
worker forked while its parent held the lock would hold it on after the parent's death. So a
forked child closes its copies of the held locks' descriptors at once (``os.register_at_fork``):
only the process that took a lock holds it.
"""

from __future__ import annotations

import logging
import os
import weakref
from pathlib import Path
from types import TracebackType

from robosuite_sa.errors import RobosuiteSAError, disk_full, is_no_space

__all__ = ["LOCK_FILE", "DirectoryLock", "DirectoryLocked", "lock_holder", "process_alive"]

logger = logging.getLogger(__name__)

LOCK_FILE = ".lock"

try:
    import fcntl
except ImportError:  # not POSIX: no lock (documented), never a crash
    fcntl = None  # type: ignore[assignment]


class DirectoryLocked(RobosuiteSAError, RuntimeError):
    """Another live process holds the directory's lock."""


def lock_holder(directory: str | Path) -> str:
    """What the lock file of ``directory`` says about its holder (``pid N (purpose)``).

    If that pid no longer runs, another process holds the lock (one that the holder started
    and that inherited it outside this package): the text says so rather than blame the dead.
    """
    try:
        text = (Path(directory) / LOCK_FILE).read_text(errors="replace").strip()
    except OSError:
        return "another process"
    pid, _, purpose = text.partition(" ")
    if not pid.isdigit():
        return "another process"
    holder = f"pid {pid}" + (f" ({purpose})" if purpose else "")
    if not process_alive(int(pid)):
        return (
            f"another process: the lock file names {holder}, which no longer runs, so a "
            f"process it started holds the lock (`fuser {Path(directory) / LOCK_FILE}` names it)"
        )
    return holder


def process_alive(pid: int) -> bool:
    """Whether process ``pid`` exists (a zombie counts; another user's does too)."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:  # another user's process: alive
        return True
    return True


#: Every lock held in this process, so that a forked child can let go of them.
_HELD: weakref.WeakSet[DirectoryLock] = weakref.WeakSet()


def _forget_locks_in_child() -> None:
    """In a forked child: close its copies of the held locks' descriptors (never unlock)."""
    for lock in list(_HELD):
        fd, lock._fd = lock._fd, None
        if fd is not None:
            try:
                os.close(fd)
            except OSError:
                pass
    _HELD.clear()


if hasattr(os, "register_at_fork"):
    os.register_at_fork(after_in_child=_forget_locks_in_child)


class DirectoryLock:
    """``with DirectoryLock(dir, "collect"):`` holds ``dir``'s lock, or raises at once."""

    def __init__(self, directory: str | Path, purpose: str) -> None:
        """Args:
        directory: an existing directory.
        purpose: what the holder does, shown to a second process (``collect``, ``gather``).
        """
        self.directory = Path(directory)
        self.purpose = purpose
        self._fd: int | None = None

    @property
    def held(self) -> bool:
        """Whether this object holds the lock."""
        return self._fd is not None

    def acquire(self) -> DirectoryLock:
        """Take the lock.

        Raises:
            DirectoryLocked: naming the holder's pid and purpose.
            DiskFull: if the disk is too full to write the holder's pid (no lock then).
            OSError: if the lock file cannot be created (unwritable directory).
        """
        if self._fd is not None:
            return self
        path = self.directory / LOCK_FILE
        fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
        if fcntl is None:
            logger.warning("no fcntl on this platform: %s is not locked", self.directory)
        else:
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                os.close(fd)
                raise DirectoryLocked(
                    f"{self.directory} is in use by {lock_holder(self.directory)}; wait for it "
                    "to finish or stop it (the lock goes with the process: nothing to clean up)"
                ) from None
        try:
            os.ftruncate(fd, 0)
            os.write(fd, f"{os.getpid()} {self.purpose}\n".encode())
        except OSError as exc:
            if fcntl is not None:
                fcntl.flock(fd, fcntl.LOCK_UN)
            os.close(fd)
            if is_no_space(exc):
                raise disk_full(self.directory, f"cannot write the lock file {path}") from None
            raise
        self._fd = fd
        _HELD.add(self)
        return self

    def release(self) -> None:
        """Release the lock (idempotent); the lock file stays."""
        fd, self._fd = self._fd, None
        if fd is None:
            return
        _HELD.discard(self)
        try:
            os.ftruncate(fd, 0)
        except OSError:
            pass
        if fcntl is not None:
            fcntl.flock(fd, fcntl.LOCK_UN)
        os.close(fd)

    def __del__(self) -> None:  # a forgotten lock is released with its object
        self.release()

    def __enter__(self) -> DirectoryLock:
        return self.acquire()

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.release()
