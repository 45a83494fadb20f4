"""Durable writes: a crash or an error leaves the old file or the new one, never a mix."""

from __future__ import annotations

import errno
import logging
import os
import re
import stat
from pathlib import Path

import pytest

from robosuite_sa.durable import (
    fsync_directory,
    replacing,
    temporary_path,
    write_bytes,
    write_json,
    write_text,
)
from robosuite_sa.errors import DiskFull


@pytest.fixture
def events(monkeypatch: pytest.MonkeyPatch) -> list[tuple[str, object]]:
    """What os.fsync was called on (device and inode) and each os.replace, in order."""
    seen: list[tuple[str, object]] = []
    real_fsync, real_replace = os.fsync, os.replace

    def fsync(fd: int) -> None:
        st = os.fstat(fd)
        seen.append(("fsync", (st.st_dev, st.st_ino)))
        real_fsync(fd)

    def replace(src: str | Path, dst: str | Path) -> None:
        seen.append(("replace", (Path(src).name, Path(dst).name)))
        real_replace(src, dst)

    monkeypatch.setattr(os, "fsync", fsync)
    monkeypatch.setattr(os, "replace", replace)
    return seen


def _identity(path: Path) -> tuple[int, int]:
    st = path.stat()
    return st.st_dev, st.st_ino


def test_the_temporary_file_is_a_hidden_name_beside_the_file(tmp_path: Path) -> None:
    # the gatherer removes `.*.hdf5.tmp` and the fault tests look for `*.tmp`: the name is kept
    assert temporary_path(tmp_path / "ep_000001.hdf5") == tmp_path / ".ep_000001.hdf5.tmp"
    with replacing(tmp_path / "demo.hdf5") as tmp:
        assert tmp == tmp_path / ".demo.hdf5.tmp"
        tmp.write_bytes(b"new")


@pytest.mark.parametrize("kind", ["bytes", "text", "json", "path"])
def test_a_write_replaces_the_old_file_whole(tmp_path: Path, kind: str) -> None:
    path = tmp_path / "file"
    path.write_bytes(b"the old content, longer than the new one\n")
    if kind == "bytes":
        write_bytes(path, memoryview(b"new"))
    elif kind == "text":
        write_text(path, "new")
    elif kind == "json":
        write_json(path, "new")
    else:
        with replacing(path) as tmp:
            tmp.write_bytes(b"new")
    assert path.read_bytes() == (b'"new"' if kind == "json" else b"new")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["file"]


def test_the_file_is_fsyncd_before_its_rename_and_the_directory_after(
    tmp_path: Path, events: list[tuple[str, object]]
) -> None:
    path = tmp_path / "out.json"
    write_json(path, {"a": 1})
    assert events == [
        ("fsync", _identity(path)),  # the rename keeps the inode: this was the temporary file
        ("replace", (".out.json.tmp", "out.json")),
        ("fsync", _identity(tmp_path)),
    ]


def test_a_file_written_through_its_path_is_fsyncd_too(
    tmp_path: Path, events: list[tuple[str, object]]
) -> None:
    path = tmp_path / "demo.hdf5"
    with replacing(path) as tmp:
        tmp.write_bytes(b"content")
        assert events == []  # nothing is synced before the writer is done
    assert events == [
        ("fsync", _identity(path)),
        ("replace", (".demo.hdf5.tmp", "demo.hdf5")),
        ("fsync", _identity(tmp_path)),
    ]


@pytest.mark.parametrize("error", [RuntimeError("boom"), KeyboardInterrupt()])
def test_an_error_inside_the_write_keeps_the_old_file_and_leaves_no_temporary(
    tmp_path: Path, events: list[tuple[str, object]], error: BaseException
) -> None:
    path = tmp_path / "demo.hdf5"
    path.write_bytes(b"old")
    with pytest.raises(type(error)), replacing(path) as tmp:
        tmp.write_bytes(b"half a file")
        raise error
    assert path.read_bytes() == b"old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["demo.hdf5"]
    assert not any(kind == "replace" for kind, _ in events)


def test_a_failed_rename_leaves_no_temporary(tmp_path: Path) -> None:
    path = tmp_path / "taken"
    (path / "inside").mkdir(parents=True)  # a non-empty directory cannot be replaced
    with pytest.raises(OSError):
        write_text(path, "new")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["taken"]


def test_data_that_is_not_json_writes_nothing(tmp_path: Path) -> None:
    path = tmp_path / "run.json"
    path.write_text("{}")
    with pytest.raises(TypeError):
        write_json(path, {"x": object()})
    assert path.read_text() == "{}"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.json"]


def test_json_is_written_as_the_callers_wrote_it_by_hand(tmp_path: Path) -> None:
    data = {"b": 1, "a": [1, 2]}
    write_json(tmp_path / "collection.json", data)  # the manifest's and session.json's form
    assert (tmp_path / "collection.json").read_bytes() == (
        b'{\n  "b": 1,\n  "a": [\n    1,\n    2\n  ]\n}'
    )
    write_json(tmp_path / "run.json", data, indent=1, sort_keys=True, trailing_newline=True)
    assert (tmp_path / "run.json").read_bytes() == b'{\n "a": [\n  1,\n  2\n ],\n "b": 1\n}\n'


def _no_space(*args: object) -> None:
    raise OSError(errno.ENOSPC, "No space left on device")


def test_a_full_disk_is_one_clear_error_and_keeps_the_old_file(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    path = tmp_path / "collection.json"
    path.write_text("old")
    monkeypatch.setattr(os, "fsync", _no_space)
    with pytest.raises(DiskFull) as caught:
        write_json(path, {"a": 1})
    assert str(caught.value) == f"no space left on {tmp_path}: cannot write {path.name}"
    assert caught.value.errno == errno.ENOSPC
    assert caught.value.__suppress_context__  # not the OSError chained beneath it
    with pytest.raises(DiskFull, match=re.escape(f"no space left on {tmp_path}: out not written")):
        write_bytes(path, b"new", what="out not written")
    assert path.read_text() == "old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["collection.json"]


def test_a_full_disk_that_h5py_reports_as_runtime_error_is_a_disk_full(tmp_path: Path) -> None:
    path = tmp_path / "ep_000001.hdf5"
    expected = re.escape(f"no space left on {tmp_path}: cannot write ep_000001.hdf5")
    with pytest.raises(DiskFull, match=expected), replacing(path) as tmp:
        tmp.write_bytes(b"half")
        raise RuntimeError("Can't write data (file write failed: errno = 28, ...)")
    assert list(tmp_path.iterdir()) == []


def test_an_unsupported_directory_fsync_is_logged_and_the_write_stands(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, caplog: pytest.LogCaptureFixture
) -> None:
    real_fsync = os.fsync

    def fsync(fd: int) -> None:
        if stat.S_ISDIR(os.fstat(fd).st_mode):
            raise OSError(errno.EINVAL, "Invalid argument")  # as some file systems answer
        real_fsync(fd)

    monkeypatch.setattr(os, "fsync", fsync)
    with caplog.at_level(logging.DEBUG, logger="robosuite_sa.durable"):
        write_text(tmp_path / "file", "new")
    assert (tmp_path / "file").read_text() == "new"
    assert f"fsync of directory {tmp_path} not supported" in caplog.text


def test_a_directory_that_cannot_be_opened_is_not_an_error(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    def no_open(*args: object, **kwargs: object) -> int:
        raise PermissionError(errno.EACCES, "Permission denied")  # as Windows answers

    monkeypatch.setattr(os, "open", no_open)
    fsync_directory(tmp_path)  # nothing to sync, nothing raised
