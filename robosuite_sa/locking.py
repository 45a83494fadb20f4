"""An exclusive lock on a directory that the kernel releases when its holder dies.

A collection directory or a study's output directory is written by one process at a time.
:class:`DirectoryLock` takes ``fcntl.flock(LOCK_EX | LOCK_NB)`` on ``DIR/.lock`` and writes the
holder's pid and purpose into it; a second process gets :class:`DirectoryLocked` naming them.
The lock belongs to the open file, so a crash or ``kill -9`` never leaves a stale lock: the
file stays, the lock goes with the process.
"""

from __future__ import annotations

import logging
import os
from pathlib import Path
from types import TracebackType

from robosuite_sa.errors import RobosuiteSAError

__all__ = ["LOCK_FILE", "DirectoryLock", "DirectoryLocked", "lock_holder"]

logger = logging.getLogger(__name__)

LOCK_FILE = ".lock"

try:
    import fcntl
except ImportError:  # not POSIX: no lock (documented), never a crash
    fcntl = None  # type: ignore[assignment]


class DirectoryLocked(RobosuiteSAError, RuntimeError):
    """Another live process holds the directory's lock."""


def lock_holder(directory: str | Path) -> str:
    """What the lock file of ``directory`` says about its holder (``pid N (purpose)``)."""
    try:
        text = (Path(directory) / LOCK_FILE).read_text(errors="replace").strip()
    except OSError:
        return "another process"
    pid, _, purpose = text.partition(" ")
    if not pid.isdigit():
        return "another process"
    return f"pid {pid}" + (f" ({purpose})" if purpose else "")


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
        os.ftruncate(fd, 0)
        os.write(fd, f"{os.getpid()} {self.purpose}\n".encode())
        self._fd = fd
        return self

    def release(self) -> None:
        """Release the lock (idempotent); the lock file stays."""
        fd, self._fd = self._fd, None
        if fd is None:
            return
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
