"""Files written so that a crash leaves the old file or the new one, never a mix.

Every write here goes the same way: to a temporary name beside the file (``.NAME.tmp``: the
same directory, so the rename is atomic), flushed and fsync'd, renamed into place, and then the
directory entry fsync'd so that the rename itself survives a power cut. An error or Ctrl-C
before the rename removes the temporary file and re-raises; a full disk becomes one
:class:`~robosuite_sa.errors.DiskFull` (``no space left on DIR: ...``), the old file unchanged.
A ``kill -9`` leaves at most the temporary file, which readers skip by its leading dot (the
gatherer removes a stray ``.ep_NNNNNN.hdf5.tmp``).

:func:`replacing` yields the temporary path to a writer that opens the file itself (h5py);
:func:`write_bytes`, :func:`write_text` and :func:`write_json` write a whole content at once.
"""

from __future__ import annotations

import contextlib
import json
import logging
import os
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from robosuite_sa.errors import disk_full, is_no_space

__all__ = [
    "fsync_directory",
    "replacing",
    "temporary_path",
    "write_bytes",
    "write_json",
    "write_text",
]

logger = logging.getLogger(__name__)


def temporary_path(path: str | Path) -> Path:
    """The name ``path`` is written under before its rename: ``.NAME.tmp`` beside it."""
    path = Path(path)
    return path.with_name(f".{path.name}.tmp")


def fsync_directory(directory: str | Path) -> None:
    """Make a rename or a new file in ``directory`` durable (POSIX; a no-op where unsupported)."""
    try:
        fd = os.open(directory, os.O_RDONLY)
    except OSError:  # e.g. Windows cannot open directories
        return
    try:
        os.fsync(fd)
    except OSError:
        logger.debug("fsync of directory %s not supported", directory)
    finally:
        os.close(fd)


@contextlib.contextmanager
def _into_place(path: Path, what: str) -> Iterator[Path]:
    """Yield the temporary path; once the block (which writes and fsyncs it) ends, rename it
    to ``path`` and fsync the directory. On any error, remove it and re-raise."""
    tmp = temporary_path(path)
    try:
        yield tmp
        os.replace(tmp, path)
    except BaseException as exc:
        tmp.unlink(missing_ok=True)  # an error (or Ctrl-C) mid-write leaves no debris
        # h5py reports a full disk as OSError or RuntimeError and chains the failed close's
        # errors to the write's: one clear message instead
        if isinstance(exc, (OSError, RuntimeError)) and is_no_space(exc):
            raise disk_full(path.parent, what or f"cannot write {path.name}") from None
        raise
    fsync_directory(path.parent)


@contextlib.contextmanager
def replacing(path: str | Path, *, what: str = "") -> Iterator[Path]:
    """Replace ``path`` atomically and durably with what the block writes to the yielded path.

    The block writes and closes the temporary file (:func:`temporary_path`); when it ends the
    file is fsync'd, renamed to ``path`` (readers see the old file or the new one, never a
    mix) and the directory fsync'd.

    Args:
        path: the final file name; a file there is replaced only once the new one is whole.
        what: what the :class:`~robosuite_sa.errors.DiskFull` message says after
            ``no space left on DIR:``; by default ``cannot write NAME``.

    Yields:
        The temporary path to write.

    Raises:
        DiskFull: if the disk filled; the old file, if any, stays and the temporary one is
            removed. Any other error of the block is re-raised, the temporary file removed.
    """
    with _into_place(Path(path), what) as tmp:
        yield tmp
        fd = os.open(tmp, os.O_RDWR)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)


def _write(path: str | Path, data: Any, mode: str, what: str) -> None:
    with _into_place(Path(path), what) as tmp:
        with open(tmp, mode, encoding=None if "b" in mode else "utf-8") as stream:
            stream.write(data)
            stream.flush()
            os.fsync(stream.fileno())


def write_bytes(path: str | Path, data: bytes | bytearray | memoryview, *, what: str = "") -> None:
    """Write ``data`` to ``path`` atomically and durably (see :func:`replacing`).

    Args:
        path: the file; an existing one is replaced only once the new one is whole.
        data: the file's whole content.
        what: the :class:`~robosuite_sa.errors.DiskFull` message's detail, as for
            :func:`replacing`.

    Raises:
        DiskFull: if the disk filled (the old file stays, no temporary file is left).
    """
    _write(path, data, "wb", what)


def write_text(path: str | Path, text: str, *, what: str = "") -> None:
    """Write ``text`` to ``path`` (UTF-8) atomically and durably (see :func:`replacing`).

    Args:
        path: the file; an existing one is replaced only once the new one is whole.
        text: the file's whole content.
        what: the :class:`~robosuite_sa.errors.DiskFull` message's detail, as for
            :func:`replacing`.

    Raises:
        DiskFull: if the disk filled (the old file stays, no temporary file is left).
    """
    _write(path, text, "w", what)


def write_json(
    path: str | Path,
    data: Any,
    *,
    indent: int = 2,
    sort_keys: bool = False,
    trailing_newline: bool = False,
    what: str = "",
) -> None:
    """Write ``data`` as JSON to ``path`` atomically and durably (see :func:`replacing`).

    Args:
        path: the file; an existing one is replaced only once the new one is whole.
        data: anything :func:`json.dumps` takes.
        indent: as for :func:`json.dumps`.
        sort_keys: as for :func:`json.dumps`.
        trailing_newline: end the file with a newline.
        what: the :class:`~robosuite_sa.errors.DiskFull` message's detail, as for
            :func:`replacing`.

    Raises:
        DiskFull: if the disk filled (the old file stays, no temporary file is left).
        TypeError: if ``data`` is not JSON-able (nothing is written).
    """
    text = json.dumps(data, indent=indent, sort_keys=sort_keys)
    write_text(path, (text + "\n") if trailing_newline else text, what=what)
