"""A study's durable record: one line per finished episode, appended and fsync'd as it ends.

``DIR/episodes.jsonl`` holds one JSON object per finished episode (its study label, participant,
condition, mode, seeds, CSV row and per-step input magnitude, for the figures); ``DIR/run.json``
holds what was run (the command's options), so ``--resume DIR`` can finish it. A kill at any
moment leaves every finished episode on disk: the line is written and fsync'd before the next
result is taken, and a line torn by a kill of this process is dropped on resume (that episode
runs again). The directory is locked (:class:`~robosuite_sa.locking.DirectoryLock`) while a
study writes it.
"""

from __future__ import annotations

import json
import logging
import os
from collections.abc import Iterable
from pathlib import Path
from typing import Any

import numpy as np

from robosuite_sa.checks import check_output_dir as _check_output_dir
from robosuite_sa.errors import InvalidConfig
from robosuite_sa.locking import DirectoryLock
from robosuite_sa.study.episode import EpisodeSpec, EpisodeTrace
from robosuite_sa.study.metrics import input_magnitude_per_step

__all__ = [
    "JOURNAL_FILE",
    "RUN_FILE",
    "StudyJournal",
    "check_output_dir",
    "episode_key",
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
            tmp = run_path.with_suffix(".json.tmp")
            with tmp.open("w") as fh:
                fh.write(json.dumps(run, indent=1, sort_keys=True) + "\n")
                fh.flush()
                os.fsync(fh.fileno())
            os.replace(tmp, run_path)
        self._fh = self.path.open("a", encoding="utf-8")
        _fsync_dir(self.directory)

    def _load(self) -> dict[str, dict[str, Any]]:
        if not self.path.exists():
            return {}
        raw = self.path.read_bytes()
        done: dict[str, dict[str, Any]] = {}
        good = 0
        lines = raw.split(b"\n")
        for number, line in enumerate(lines, start=1):
            if not line.strip():
                good += len(line) + 1
                continue
            try:
                entry = json.loads(line)
                key = entry["key"]
                entry["row"], entry["seeds"]
            except (ValueError, KeyError, TypeError) as exc:
                if number == len(lines):  # torn by a kill mid-write: that episode runs again
                    logger.warning("%s: dropping an incomplete last line", self.path)
                    with self.path.open("r+b") as fh:
                        fh.truncate(good)
                    break
                raise InvalidConfig(f"{self.path}: line {number} is not an episode record") from exc
            done[key] = entry
            good += len(line) + 1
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
        """Write one finished episode durably (written, flushed, fsync'd) and return its record."""
        human = np.array(trace.human) if trace.human else np.zeros((0, 6))
        entry = {
            "key": key,
            "seeds": [spec.env_seed, spec.operator_seed],
            "row": row,
            "magnitude": [round(float(m), 6) for m in input_magnitude_per_step(human)],
        }
        line = json.dumps(entry, default=_plain, separators=(",", ":"))
        self._fh.write(line + "\n")
        self._fh.flush()
        os.fsync(self._fh.fileno())
        entry = json.loads(line)  # what a resume would read: the same CSV either way
        self.done[key] = entry
        return entry

    def close(self) -> None:
        """Close the file and release the lock (idempotent)."""
        fh = getattr(self, "_fh", None)
        if fh is not None and not fh.closed:
            fh.close()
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


def _fsync_dir(directory: Path) -> None:
    try:
        fd = os.open(directory, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)
