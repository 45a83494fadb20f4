"""The online study's answers: one SQLite database under the study's directory, in WAL mode.

Each answer is committed (``synchronous=FULL``) before the server sends the participant on, so
a killed server loses nothing a participant was shown as done, and restarting ``serve`` on the
same directory goes on from every committed answer. An answer is keyed by ``(participant,
step, item)``: the same answer sent twice (a reload, the back button, a double click) is stored
once (``INSERT OR IGNORE``), and an answer for any step but the participant's current one is
refused by the caller (:mod:`robosuite_sa.online.app`).
"""

from __future__ import annotations

import secrets
import sqlite3
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, fields
from pathlib import Path

__all__ = ["DB_NAME", "Answer", "Participant", "Store"]

DB_NAME = "online.sqlite"
_SCHEMA = """
CREATE TABLE IF NOT EXISTS participants (
    number INTEGER PRIMARY KEY AUTOINCREMENT,
    token TEXT NOT NULL UNIQUE,
    created REAL NOT NULL,
    qualified INTEGER
);
CREATE TABLE IF NOT EXISTS answers (
    participant INTEGER NOT NULL REFERENCES participants(number),
    step INTEGER NOT NULL,
    item TEXT NOT NULL DEFAULT '',
    kind TEXT NOT NULL,
    setting TEXT,
    condition TEXT,
    choice TEXT,
    value INTEGER,
    response_ms REAL,
    created REAL NOT NULL,
    PRIMARY KEY (participant, step, item)
);
"""


@dataclass(frozen=True)
class Participant:
    """A participant: ``number`` (enrolment order, from 1), their link's ``token``, and
    ``qualified`` (None before the qualifying question)."""

    number: int
    token: str
    created: float
    qualified: bool | None


@dataclass(frozen=True)
class Answer:
    """One stored answer (``step``: 0 instructions, 1 the qualifying question, then the
    interactions in the participant's order, then the questionnaire)."""

    participant: int
    step: int
    kind: str
    created: float
    item: str = ""
    """The questionnaire item (``""`` for every other page)."""
    setting: str | None = None
    condition: str | None = None
    choice: str | None = None
    value: int | None = None
    response_ms: float | None = None


_ANSWER_COLUMNS = tuple(f.name for f in fields(Answer))


class Store:
    """The database of a study directory (created on first use)."""

    def __init__(self, directory: str | Path) -> None:
        self.directory = Path(directory)
        self.path = self.directory / DB_NAME
        self.directory.mkdir(parents=True, exist_ok=True)
        with self._connect() as db:
            db.executescript(_SCHEMA)

    @contextmanager
    def _connect(self) -> Iterator[sqlite3.Connection]:
        db = sqlite3.connect(self.path, timeout=30.0, isolation_level=None)
        try:
            db.execute("PRAGMA journal_mode=WAL")
            db.execute("PRAGMA synchronous=FULL")
            db.execute("PRAGMA foreign_keys=ON")
            yield db
        finally:
            db.close()

    def enrol(self) -> Participant:
        """A new participant with a fresh random token (128 bits)."""
        token = secrets.token_urlsafe(16)
        now = time.time()
        with self._connect() as db:
            cur = db.execute(
                "INSERT INTO participants (token, created) VALUES (?, ?)", (token, now)
            )
            number = int(cur.lastrowid or 0)
        return Participant(number, token, now, None)

    def participant(self, token: str) -> Participant | None:
        """The participant of ``token``, or None."""
        with self._connect() as db:
            row = db.execute(
                "SELECT number, token, created, qualified FROM participants WHERE token = ?",
                (token,),
            ).fetchone()
        if row is None:
            return None
        return Participant(row[0], row[1], row[2], None if row[3] is None else bool(row[3]))

    def participants(self) -> list[Participant]:
        """Every participant, in enrolment order."""
        with self._connect() as db:
            rows = db.execute(
                "SELECT number, token, created, qualified FROM participants ORDER BY number"
            ).fetchall()
        return [Participant(r[0], r[1], r[2], None if r[3] is None else bool(r[3])) for r in rows]

    def answered_steps(self, number: int) -> int:
        """How many steps ``number`` has answered (its answers are contiguous from 0)."""
        with self._connect() as db:
            row = db.execute(
                "SELECT COUNT(DISTINCT step) FROM answers WHERE participant = ?", (number,)
            ).fetchone()
        return int(row[0])

    def add(self, answers: list[Answer], *, qualified: bool | None = None) -> bool:
        """Store ``answers`` (one step's) in one transaction; False if that step was stored
        already (nothing changes). ``qualified`` records the qualifying question's outcome."""
        if not answers:
            raise ValueError("no answers to store")
        number, step = answers[0].participant, answers[0].step
        with self._connect() as db:
            db.execute("BEGIN IMMEDIATE")
            try:
                seen = db.execute(
                    "SELECT 1 FROM answers WHERE participant = ? AND step = ? LIMIT 1",
                    (number, step),
                ).fetchone()
                if seen:
                    db.execute("ROLLBACK")
                    return False
                db.executemany(
                    f"INSERT OR IGNORE INTO answers ({', '.join(_ANSWER_COLUMNS)}) VALUES "
                    f"({', '.join('?' * len(_ANSWER_COLUMNS))})",
                    [tuple(getattr(a, c) for c in _ANSWER_COLUMNS) for a in answers],
                )
                if qualified is not None:
                    db.execute(
                        "UPDATE participants SET qualified = ? WHERE number = ?",
                        (int(qualified), number),
                    )
                db.execute("COMMIT")
            except BaseException:
                db.execute("ROLLBACK")
                raise
        return True

    def answers(self, number: int | None = None) -> list[Answer]:
        """Every stored answer (of ``number`` only, if given), by participant and step."""
        query = f"SELECT {', '.join(_ANSWER_COLUMNS)} FROM answers"
        args: tuple[int, ...] = ()
        if number is not None:
            query += " WHERE participant = ?"
            args = (number,)
        with self._connect() as db:
            rows = db.execute(query + " ORDER BY participant, step, item", args).fetchall()
        return [Answer(**dict(zip(_ANSWER_COLUMNS, r, strict=True))) for r in rows]
