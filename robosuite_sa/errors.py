"""The package's own exception types.

Every one of them is also a :class:`ValueError` (or :class:`KeyError` for unknown names), so
callers that catch the built-in types keep working, while callers that want to tell the
package's errors apart can catch :class:`RobosuiteSAError`.
"""

from __future__ import annotations

import errno
from pathlib import Path

__all__ = [
    "EXIT_NO_SPACE",
    "DiskFull",
    "InvalidConfig",
    "InvalidInput",
    "RobosuiteSAError",
    "UnknownName",
    "disk_full",
    "is_no_space",
    "unknown_name",
]

EXIT_NO_SPACE = 74
"""Every app's exit status when the disk filled (sysexits.h's EX_IOERR): what was finished
before is kept, no temporary file is left."""


class RobosuiteSAError(Exception):
    """Base class of every error raised on purpose by robosuite-sa."""


class InvalidConfig(RobosuiteSAError, ValueError):
    """A configuration value is out of its allowed range or of the wrong kind."""


class InvalidInput(RobosuiteSAError, ValueError):
    """An array argument has the wrong shape or holds NaN or inf."""


class UnknownName(RobosuiteSAError, ValueError):
    """A name (task, mode, robot, camera, profile, ...) is not one of the allowed ones."""


def unknown_name(kind: str, name: object, allowed: list[str] | tuple[str, ...]) -> UnknownName:
    """Build an :class:`UnknownName` whose message lists the allowed values."""
    return UnknownName(f"unknown {kind} {name!r}; allowed: {', '.join(map(str, allowed))}")


class DiskFull(RobosuiteSAError, OSError):
    """A write failed because the file system is full (``ENOSPC`` or ``EDQUOT``).

    The message starts with ``no space left on DIR``; whoever raises it has removed its
    temporary files and kept what was durable before.
    """

    def __str__(self) -> str:
        return str(self.strerror) if self.strerror else super().__str__()


_NO_SPACE_ERRNOS = {errno.ENOSPC, errno.EDQUOT}


def is_no_space(exc: BaseException | None) -> bool:
    """Whether ``exc``, or an exception it was raised from, says the disk is full.

    h5py reports HDF5's failed writes as ``OSError`` whose ``errno`` is set, or only in the
    text (``errno = 28``, ``No space left on device``), and chains the close's errors to it.
    """
    seen: set[int] = set()
    while exc is not None and id(exc) not in seen:
        seen.add(id(exc))
        if isinstance(exc, DiskFull):
            return True
        if isinstance(exc, OSError) and exc.errno in _NO_SPACE_ERRNOS:
            return True
        text = str(exc)
        if "No space left on device" in text or "errno = 28," in text or "Disk quota" in text:
            return True
        exc = exc.__cause__ or exc.__context__
    return False


def disk_full(directory: str | Path, what: str = "") -> DiskFull:
    """A :class:`DiskFull` saying ``no space left on DIR`` and, after a colon, ``what``."""
    return DiskFull(errno.ENOSPC, f"no space left on {directory}" + (f": {what}" if what else ""))
