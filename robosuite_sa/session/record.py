"""A session's directory: what is in it, written durably as each trial or answer ends.

::

    OUT/run.json         what was asked for: participant and options (the study journal's
                         run file, with "kind": "robosuite-sa session")
    OUT/session.json     the design, the order, the trials with their seeds, the questionnaire,
                         the package's and the machine's versions, the options
    OUT/episodes.jsonl   one line per finished trial, in the simulated study's journal format
                         ({"key", "seeds", "row", "magnitude"}); the row has the simulated
                         study's fields plus the session's (docs/sessions.md)
    OUT/answers.jsonl    one line per answer given
    OUT/invalid.jsonl    one line per trial the researcher marked invalid
    OUT/demos/<condition>/episodes/ep_TTTTAA.hdf5  the trial's demonstration (trial TTTT,
                         attempt AA), collection's episode file; demos/<condition>/demo.hdf5
                         gathers them for playback and export
    OUT/.lock            held while a session writes the directory

The episodes go through :class:`~robosuite_sa.study.journal.StudyJournal` (its lock, its
fsync'd appends, its torn-line recovery); the answers and invalid marks through the journal's
own :class:`~robosuite_sa.study.journal.DurableLines` and
:func:`~robosuite_sa.study.journal.read_lines`. A ``kill -9`` loses at
most the trial in progress: every line is whole and fsync'd before the next step of the
session, and a last line torn by a kill is dropped when the directory is read again.
"""

from __future__ import annotations

import json
import logging
from collections.abc import Iterable
from pathlib import Path
from typing import Any

from robosuite_sa.collection.schema import DEMO_FILE, EPISODES_DIR
from robosuite_sa.collection.settings import MANIFEST
from robosuite_sa.durable import write_json
from robosuite_sa.errors import InvalidConfig
from robosuite_sa.locking import DirectoryLocked
from robosuite_sa.study.journal import (
    JOURNAL_FILE,
    RUN_FILE,
    DurableLines,
    StudyJournal,
    check_entry,
    read_lines,
)

__all__ = [
    "ANSWERS_FILE",
    "DEMOS_DIR",
    "INVALID_FILE",
    "SESSION_FILE",
    "SESSION_KIND",
    "SessionRecord",
    "check_new_directory",
    "read_episode_entries",
    "read_run_file",
]

logger = logging.getLogger(__name__)

SESSION_KIND = "robosuite-sa session"
"""``run.json``'s ``kind`` in a session directory."""
SESSION_FILE = "session.json"
ANSWERS_FILE = "answers.jsonl"
INVALID_FILE = "invalid.jsonl"
DEMOS_DIR = "demos"
_OURS = {RUN_FILE, SESSION_FILE, JOURNAL_FILE, ANSWERS_FILE, INVALID_FILE, DEMOS_DIR, ".lock"}


class _Lines:
    """A record file of the session: what it held (repaired after a kill), and appends."""

    def __init__(self, path: Path) -> None:
        self.entries = [entry for _, entry in read_lines(path)]
        self._file = DurableLines(path)

    def append(self, entry: dict[str, Any]) -> dict[str, Any]:
        entry = self._file.append(entry)
        self.entries.append(entry)
        return entry

    def close(self) -> None:
        self._file.close()


def read_run_file(directory: Path) -> dict[str, Any] | None:
    """``run.json`` of ``directory`` as a dict (None when there is none, or it is no JSON
    object)."""
    try:
        data = json.loads((directory / RUN_FILE).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    return data if isinstance(data, dict) else None


def check_new_directory(out: Path, participant: int) -> None:
    """Refuse an ``--out`` that a new session of ``participant`` cannot start in.

    Raises:
        InvalidConfig: naming what the directory holds and what to do instead.
    """
    if out.exists() and not out.is_dir():
        raise InvalidConfig(f"--out {out} is a file; give a directory")
    if not out.is_dir():
        return
    run = read_run_file(out)
    if run is not None and run.get("kind") == SESSION_KIND:
        other = run.get("participant")
        if other == participant:
            raise InvalidConfig(
                f"--out {out} holds participant {participant}'s session already; continue it "
                f"with `robosuite-sa-session --resume {out}` or give another --out"
            )
        raise InvalidConfig(
            f"--out {out} holds participant {other}'s session, not participant "
            f"{participant}'s; give each participant a directory of their own"
        )
    if (out / RUN_FILE).exists() or (out / JOURNAL_FILE).exists():
        raise InvalidConfig(
            f"--out {out} holds a simulated study (run.json, episodes.jsonl), not a session; "
            "give another --out"
        )
    if (out / MANIFEST).exists() or (out / EPISODES_DIR).exists() or (out / DEMO_FILE).exists():
        raise InvalidConfig(
            f"--out {out} holds a collection (collection.json, episodes/ or demo.hdf5), not a "
            "session; give another --out"
        )
    found = sorted(p.name for p in out.iterdir() if p.name != ".lock")
    if found:
        shown = ", ".join(found[:5]) + (", ..." if len(found) > 5 else "")
        raise InvalidConfig(
            f"--out {out} is not empty ({shown}); a new session needs a new or empty directory"
        )


def read_episode_entries(directory: Path) -> list[dict[str, Any]]:
    """The trial records of a session directory's ``episodes.jsonl``, each checked as the
    study journal checks its lines (a torn last line left out).

    Raises:
        InvalidConfig: naming the file, the line and the field of a bad record.
    """
    path = Path(directory) / JOURNAL_FILE
    return [entry for _, entry in read_lines(path, check_entry)]


class SessionRecord:
    """The durable record of one session directory, locked while open.

    Args:
        out: the session directory (created if missing).
        run: ``run.json``'s content (``kind``, ``participant``, ``options``); ignored on resume.
        resume: continue the session there.

    Raises:
        InvalidConfig: for a directory that holds no session (resume) or cannot be used.
        DirectoryLocked: while another process writes it.
    """

    def __init__(self, out: Path, run: dict[str, Any], *, resume: bool) -> None:
        self.out = Path(out)
        try:
            self.journal = StudyJournal(self.out, {} if resume else run, resume=resume)
        except DirectoryLocked as exc:
            raise DirectoryLocked(f"{exc} (another session, or a report, is using it)") from None
        try:
            self.run = self.journal.run
            if self.run.get("kind") != SESSION_KIND:
                raise InvalidConfig(f"--resume {self.out}: {RUN_FILE} is not a session's")
            self.answers = _Lines(self.out / ANSWERS_FILE)
            self.invalid = _Lines(self.out / INVALID_FILE)
        except BaseException:
            self.journal.close()
            raise

    @property
    def session_path(self) -> Path:
        return self.out / SESSION_FILE

    def read_session(self) -> dict[str, Any] | None:
        """``session.json``, or None before it was written."""
        try:
            data = json.loads(self.session_path.read_text(encoding="utf-8"))
        except FileNotFoundError:
            return None
        except (OSError, ValueError) as exc:
            raise InvalidConfig(f"{self.session_path} is not JSON: {exc}") from None
        if not isinstance(data, dict):
            raise InvalidConfig(f"{self.session_path} is not a JSON object")
        return data

    def write_session(self, data: dict[str, Any]) -> None:
        """``session.json``, durably (temporary name, fsync, rename)."""
        write_json(self.session_path, data)

    def entries(self) -> Iterable[dict[str, Any]]:
        """The trial records, in the order they were written."""
        return self.journal.done.values()

    def close(self) -> None:
        """Close the files and release the lock (idempotent)."""
        for part in ("answers", "invalid"):
            if hasattr(self, part):
                getattr(self, part).close()
        self.journal.close()
