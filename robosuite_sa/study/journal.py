"""A study's durable record: one line per finished episode, appended and fsync'd as it ends.

``DIR/episodes.jsonl`` holds one JSON object per finished episode (its study label, participant,
condition, mode, seeds, CSV row and per-step input magnitude, for the figures); ``DIR/run.json``
holds what was run (the command's options), so ``--resume DIR`` can finish it. A kill at any
moment leaves every finished episode on disk: the line is written and fsync'd before the next
result is taken, and a line torn by a kill of this process is dropped on resume (that episode
runs again). The directory is locked (:class:`~robosuite_sa.locking.DirectoryLock`) while a
study writes it.

A resume checks every line as the command line checks its options (:func:`check_entry`): a
hand-edited or foreign line fails naming the file, the line and the field. A full disk stops
the record with :class:`~robosuite_sa.errors.DiskFull`: the episode that did not fit is cut
off again, every line before it stays.
"""

from __future__ import annotations

import json
import logging
import math
import os
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any

import numpy as np

from robosuite_sa.checks import check_output_dir as _check_output_dir
from robosuite_sa.checks import is_number
from robosuite_sa.durable import fsync_directory, write_json
from robosuite_sa.errors import InvalidConfig, disk_full, is_no_space
from robosuite_sa.locking import DirectoryLock
from robosuite_sa.study.metrics import input_magnitude_per_step
from robosuite_sa.study.participant_episode import EpisodeSpec, EpisodeTrace

__all__ = [
    "JOURNAL_FILE",
    "ROW_FIELDS",
    "RUN_FILE",
    "DurableLines",
    "StudyJournal",
    "check_entry",
    "check_output_dir",
    "episode_key",
    "read_lines",
    "read_run",
    "trace_from_entry",
]

logger = logging.getLogger(__name__)

JOURNAL_FILE = "episodes.jsonl"
RUN_FILE = "run.json"


def episode_key(study: str, spec: EpisodeSpec) -> str:
    """The episode's identity within a run: study label, participant, condition and mode."""
    return json.dumps([study, spec.participant, spec.condition, spec.mode])


def _plain(value: Any) -> Any:
    if isinstance(value, np.generic):
        return value.item()
    raise TypeError(f"{type(value).__name__} is not JSON serialisable")


#: What every episode's CSV row holds (:func:`robosuite_sa.study.participant_episode.run_episode`):
#: ``int`` an integer, ``float`` a number (NaN allowed: a metric without data), ``bool`` a flag,
#: ``str`` a string.
ROW_FIELDS: dict[str, str] = {
    "participant": "int",
    "task": "str",
    "condition": "str",
    "mode": "str",
    "order": "int",
    "target": "str",
    "success": "bool",
    "steps": "int",
    "task_time_s": "float",
    "total_inputs": "int",
    "input_magnitude": "float",
    "path_length_m": "float",
    "robot_led_share": "float",
    "mean_alpha": "float",
    "belief_accuracy": "float",
    "top_goal_accuracy": "float",
    "release_share": "float",
    "intervene_share": "float",
    "env_seed": "int",
    "operator_seed": "int",
}

_KINDS = {
    "int": "an integer",
    "float": "a number",
    "bool": "true or false",
    "str": "a string",
}


def _is_kind(value: Any, kind: str) -> bool:
    if kind == "bool":
        return isinstance(value, bool)
    if kind == "str":
        return isinstance(value, str)
    if isinstance(value, bool):
        return False
    if kind == "int":
        return isinstance(value, int)
    return (isinstance(value, float) and math.isnan(value)) or is_number(value)


def check_entry(entry: Any) -> str:
    """Check one journal line's record; its key.

    Raises:
        ValueError: naming the field that is missing or wrong, what it must be and what it is
            (the caller adds the file and the line).
    """
    if not isinstance(entry, dict):
        raise ValueError(f"the line must be a JSON object, got {_short(entry)}")
    for field, kind in (("key", "str"), ("seeds", "list"), ("row", "dict")):
        if field not in entry:
            raise ValueError(f"`{field}` is missing")
        value = entry[field]
        if not isinstance(value, {"str": str, "list": list, "dict": dict}[kind]):
            what = {"str": "a string", "list": "a list", "dict": "a JSON object"}[kind]
            raise ValueError(f"`{field}` must be {what}, got {_short(value)}")
    try:
        key = json.loads(entry["key"])
    except ValueError:
        key = None
    if not (isinstance(key, list) and len(key) == 4):
        raise ValueError(
            f"`key` must be [study, participant, condition, mode], got {entry['key']!r}"
        )
    row = entry["row"]
    for field, kind in ROW_FIELDS.items():
        if field not in row:
            raise ValueError(f"`row.{field}` is missing")
        if not _is_kind(row[field], kind):
            raise ValueError(f"`row.{field}` must be {_KINDS[kind]}, got {_short(row[field])}")
    for field, position in (("participant", 1), ("condition", 2), ("mode", 3)):
        if row[field] != key[position]:
            raise ValueError(
                f"`row.{field}` is {row[field]!r} but the line's `key` says {key[position]!r}"
            )
    seeds = entry["seeds"]
    if seeds != [row["env_seed"], row["operator_seed"]]:
        raise ValueError(
            f"`seeds` {_short(seeds)} differ from the row's env_seed and operator_seed "
            f"{[row['env_seed'], row['operator_seed']]}"
        )
    magnitude = entry.get("magnitude", [])
    if not isinstance(magnitude, list) or not all(_is_kind(m, "float") for m in magnitude):
        raise ValueError(f"`magnitude` must be a list of numbers, got {_short(magnitude)}")
    return entry["key"]


def _short(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def check_output_dir(directory: Path, names: Iterable[str] = ()) -> None:
    """Refuse ``directory`` before any simulation if it cannot hold the outputs.

    Raises:
        InvalidConfig: if it is a file, cannot be created or written, or one of ``names``
            inside it is a directory.
    """
    _check_output_dir(directory, "--out")
    for name in names:
        if (directory / name).is_dir():
            raise InvalidConfig(f"--out {directory}: {name} is a directory; move it away")


def read_lines(
    path: Path, check: Callable[[dict[str, Any]], Any] | None = None
) -> list[tuple[int, dict[str, Any]]]:
    """The records of a file of JSON lines, as ``(line number, record)``, repaired after a kill.

    A last line torn by a kill (no newline, not a whole record, or one ``check`` refuses) is
    cut off the file: that record was not finished. A whole last record whose newline was lost
    gets it back. ``check`` (:func:`check_entry`, say) raises ValueError for a bad record.

    Raises:
        InvalidConfig: naming the file, the line and what is wrong, for a bad line before the
            last.
    """
    path = Path(path)
    if not path.exists():
        return []
    raw = path.read_bytes()
    records: list[tuple[int, dict[str, Any]]] = []
    good = 0
    lines = raw.split(b"\n")
    for number, line in enumerate(lines, start=1):
        last = number == len(lines)  # no newline after it: a kill may have torn it
        if not line.strip():
            good += len(line) + (0 if last else 1)
            continue
        try:
            entry = json.loads(line)
            if not isinstance(entry, dict):
                raise ValueError(f"the line must be a JSON object, got {_short(entry)}")
            if check is not None:
                check(entry)
        except ValueError as exc:
            if last:
                logger.warning("%s: dropping an incomplete last line", path)
                with path.open("r+b") as fh:
                    fh.truncate(good)
                break
            raise InvalidConfig(f"{path}, line {number}: {exc}") from None
        records.append((number, entry))
        good += len(line) + 1
        if last:  # a whole record whose newline was lost: give it back
            with path.open("ab") as fh:
                fh.write(b"\n")
    return records


class DurableLines:
    """An append-only file of JSON records, one per line, each written and fsync'd before
    :meth:`append` returns: a kill leaves every appended record whole on disk (at most a torn
    last line, which :func:`read_lines` cuts off). Read the file first (:func:`read_lines`):
    this only appends.

    Args:
        path: the file (created if missing).
    """

    def __init__(self, path: Path) -> None:
        self.path = Path(path)
        self._fd: int | None = os.open(self.path, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
        self._size = os.fstat(self._fd).st_size

    def append(self, entry: dict[str, Any], *, lost: str = "") -> dict[str, Any]:
        """Write ``entry`` as one line, durably; returns it as a reader will read it back.

        Args:
            entry: a JSON-able dict (numpy scalars allowed).
            lost: what the :class:`~robosuite_sa.errors.DiskFull` message says was lost.

        Raises:
            DiskFull: if the disk is full; the file is cut back to its records before.
        """
        if self._fd is None:
            raise InvalidConfig(f"{self.path} is closed")
        line = json.dumps(entry, default=_plain, separators=(",", ":"))
        data = (line + "\n").encode("utf-8")
        try:
            written = 0
            while written < len(data):
                written += os.write(self._fd, data[written:])
            os.fsync(self._fd)
        except OSError as exc:
            os.ftruncate(self._fd, self._size)  # no torn line: the record is whole or absent
            if is_no_space(exc):
                why = lost or f"cannot append to {self.path.name}"
                raise disk_full(self.path.parent, why) from None
            raise
        self._size += len(data)
        return json.loads(line)

    def close(self) -> None:
        """Close the file (idempotent)."""
        fd, self._fd = self._fd, None
        if fd is not None:
            os.close(fd)


class StudyJournal:
    """The durable episode record of one output directory, locked while open."""

    def __init__(self, directory: str | Path, run: dict[str, Any], *, resume: bool) -> None:
        """Open (``resume``) or start the record in ``directory``.

        Args:
            directory: the study's output directory (created if missing).
            run: what is run (JSON-able; written to ``run.json``, compared on resume).
            resume: continue the record there; without it, a directory that already holds one
                is refused.

        Raises:
            InvalidConfig: if the directory is unusable, holds a study and ``resume`` is not
                set, holds none and ``resume`` is set, or was written by another run.
            DirectoryLocked: if another process writes it.
        """
        self.directory = Path(directory)
        check_output_dir(self.directory, (JOURNAL_FILE, RUN_FILE))
        self.path = self.directory / JOURNAL_FILE
        self._lock = DirectoryLock(self.directory, "study")
        try:
            self._lock.acquire()
        except PermissionError as exc:
            raise InvalidConfig(f"--out {self.directory} is not writable ({exc})") from exc
        try:
            self._open(run, resume)
        except BaseException:
            self._lock.release()
            raise

    def _open(self, run: dict[str, Any], resume: bool) -> None:
        run_path = self.directory / RUN_FILE
        self.done: dict[str, dict[str, Any]] = {}
        if resume:
            if not run_path.is_file():
                raise InvalidConfig(
                    f"--resume {self.directory}: no {RUN_FILE} there, so no study to finish"
                )
            self.run = read_run(self.directory)
            if run and run != self.run:
                raise InvalidConfig(
                    f"--resume {self.directory}: it holds another run ({self.run}), not {run}"
                )
            self.done = self._load()
        else:
            if self.path.exists() or run_path.exists():
                raise InvalidConfig(
                    f"--out {self.directory} holds a study already ({JOURNAL_FILE}); finish it "
                    f"with --resume {self.directory} or choose another --out"
                )
            self.run = run
            # on a full disk: DiskFull, and no run.json nor a temporary file
            write_json(run_path, run, indent=1, sort_keys=True, trailing_newline=True)
        self._file = DurableLines(self.path)
        fsync_directory(self.directory)  # the entry of a journal file DurableLines created

    def _load(self) -> dict[str, dict[str, Any]]:
        """The records of the journal, each checked (:func:`check_entry`); a last line torn by
        a kill (no newline, not a whole record) is cut off, and that episode runs again.

        Raises:
            InvalidConfig: naming the file, the line and the field of a bad record.
        """
        done: dict[str, dict[str, Any]] = {}
        for number, entry in read_lines(self.path, check_entry):
            key = entry["key"]
            if key in done:
                raise InvalidConfig(f"{self.path}, line {number}: episode {key} is recorded twice")
            done[key] = entry
        return done

    def check(self, key: str, spec: EpisodeSpec) -> None:
        """Refuse a resume whose episode ``key`` was recorded with other seeds.

        Raises:
            InvalidConfig: naming the episode.
        """
        entry = self.done.get(key)
        if entry is not None and entry["seeds"] != [spec.env_seed, spec.operator_seed]:
            raise InvalidConfig(
                f"{self.path}: episode {key} was recorded with seeds {entry['seeds']}, this run "
                f"gives {[spec.env_seed, spec.operator_seed]}: another study wrote it"
            )

    def append(self, key: str, spec: EpisodeSpec, row: dict[str, Any], trace: EpisodeTrace) -> dict:
        """Write one finished episode durably (written, fsync'd) and return its record.

        Raises:
            DiskFull: if the disk is full; the journal is cut back to its records before.
        """
        human = np.array(trace.human) if trace.human else np.zeros((0, 6))
        entry = {
            "key": key,
            "seeds": [spec.env_seed, spec.operator_seed],
            "row": row,
            "magnitude": [round(float(m), 6) for m in input_magnitude_per_step(human)],
        }
        entry = self._file.append(
            entry,
            lost=f"episode {key} could not be recorded; the {len(self.done)} episode(s) "
            f"before it are in {self.path}",
        )  # what a resume would read: the same CSV either way
        self.done[key] = entry
        return entry

    def close(self) -> None:
        """Close the file and release the lock (idempotent)."""
        file = getattr(self, "_file", None)
        if file is not None:
            file.close()
        self._lock.release()


def read_run(directory: str | Path) -> dict[str, Any]:
    """The ``run.json`` of a study directory.

    Raises:
        InvalidConfig: if it is missing or not a JSON object.
    """
    path = Path(directory) / RUN_FILE
    try:
        run = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise InvalidConfig(f"{path} is missing or not JSON: {exc}") from exc
    if not isinstance(run, dict):
        raise InvalidConfig(f"{path} is not a JSON object")
    return run


def trace_from_entry(entry: dict[str, Any]) -> EpisodeTrace:
    """The part of an episode's trace the figures use, read back from its record."""
    return EpisodeTrace(magnitude=list(entry.get("magnitude", [])))
