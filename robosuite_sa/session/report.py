"""``robosuite-sa-study report DIR... --out REPORT``: the simulated study's report, from the
session directories of people (or of ``--device sim`` dry runs).

The directories are merged (made on any machines; each holds one participant), and the rows
that count are kept: not practice, not an attempt the researcher marked invalid. Only
participants with a row for every condition of the design are analysed, as the paired tests
need; the report says who was dropped and why. The tables, the paired tests and the two
figures are then computed by :func:`robosuite_sa.study.report.write_outputs`, the code of a
simulated study's report, and the questionnaire is added: per item and mode the mean and SEM
of the answers (a participant's answers to an item in one mode averaged over its task
variants first), paired t-tests and Wilcoxon tests between modes
(:func:`~robosuite_sa.study.stats.paired_tests`) and a figure like the paper's Fig. 5 right
(``likert.png``).
"""

from __future__ import annotations

import errno
import json
import logging
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from robosuite_sa.errors import InvalidConfig
from robosuite_sa.locking import DirectoryLock, DirectoryLocked
from robosuite_sa.session.record import (
    ANSWERS_FILE,
    INVALID_FILE,
    SESSION_FILE,
    SESSION_KIND,
    read_run_file,
)
from robosuite_sa.study.journal import JOURNAL_FILE, check_entry, read_lines, trace_from_entry

__all__ = [
    "SessionData",
    "analysed_rows",
    "likert_summary",
    "read_session",
    "write_report",
]

logger = logging.getLogger(__name__)

#: The order of modes in the tests (the paper's method first, teleop last), as a study's.
PREFERRED = ("aligned", "communication", "learning", "teleop")


@dataclass
class SessionData:
    """One session directory, read."""

    directory: Path
    session: dict[str, Any]
    entries: list[dict[str, Any]]
    """Every trial record of ``episodes.jsonl``."""
    invalid: set[tuple[str, int]]
    answers: list[dict[str, Any]]
    """The last answer given to each item after each condition (a changed answer replaces
    the one before)."""
    participant: int = 0
    cells: list[tuple[str, str]] = field(default_factory=list)

    @property
    def counted(self) -> list[dict[str, Any]]:
        """The records that count: not practice, not marked invalid."""
        return [
            e
            for e in self.entries
            if not e["row"]["practice"]
            and (e["row"]["trial_id"], int(e["row"]["attempt"])) not in self.invalid
        ]

    def missing(self) -> list[tuple[str, str]]:
        """The conditions of the design with no counted row."""
        have = {(e["row"]["condition"], e["row"]["mode"]) for e in self.counted}
        return [c for c in self.cells if c not in have]


def read_session(directory: str | Path) -> SessionData:
    """Read one session directory, under its lock (a torn last line is repaired).

    Raises:
        InvalidConfig: for a directory that is no session's, or a bad record (named).
        DirectoryLocked: while a session writes it.
    """
    directory = Path(directory)
    if not directory.is_dir():
        raise InvalidConfig(f"{directory}: no such session directory")
    run = read_run_file(directory)
    if run is None and (directory / SESSION_FILE).exists():
        raise InvalidConfig(
            f"{directory} is a session's directory without its run.json; the session's "
            "record is damaged (robosuite-sa-session writes run.json first)"
        )
    if run is None or run.get("kind") != SESSION_KIND:
        what = "a simulated study's" if (directory / JOURNAL_FILE).exists() else "no session's"
        raise InvalidConfig(
            f"{directory} is {what} directory (its run.json does not say "
            f"{SESSION_KIND!r}); give the directories robosuite-sa-session --out wrote"
        )
    try:
        with DirectoryLock(directory, "report"):
            session, entries, invalid, raw_answers = _read_parts(directory)
    except DirectoryLocked as exc:
        raise DirectoryLocked(f"{exc}: a session is running there; report when it ends") from None
    except OSError as exc:
        if exc.errno not in (errno.EROFS, errno.EACCES, errno.EPERM):
            raise InvalidConfig(f"{directory}: cannot read it ({exc.strerror})") from None
        # a read-only directory (an archive, a copy): no session can be writing it, and
        # reading needs no lock
        session, entries, invalid, raw_answers = _read_parts(directory)
    last: dict[tuple[str, str], dict[str, Any]] = {}
    for answer in raw_answers:
        last[(answer["trial_id"], answer["item"])] = answer
    design = session["design"]
    return SessionData(
        directory=directory,
        session=session,
        entries=entries,
        invalid=invalid,
        answers=list(last.values()),
        participant=int(design["participant"]),
        cells=[tuple(c) for c in design["cells"]],
    )


def _read_parts(
    directory: Path,
) -> tuple[dict[str, Any], list[dict[str, Any]], set[tuple[str, int]], list[dict[str, Any]]]:
    """session.json, the journal, the invalid marks and the answers, each checked, a bad one
    named with its file and line."""
    path = directory / SESSION_FILE
    try:
        session = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise InvalidConfig(f"{path} is missing; is {directory} a session's directory?") from None
    except (OSError, ValueError) as exc:
        raise InvalidConfig(f"{path} is not readable JSON: {exc}") from None
    if not isinstance(session, dict) or not isinstance(session.get("design"), dict):
        raise InvalidConfig(f"{path} has no `design`; the session's record is damaged")
    participant = session["design"].get("participant")
    if isinstance(participant, bool) or not isinstance(participant, int) or participant < 1:
        raise InvalidConfig(
            f"{path}: `design.participant` must be a positive integer, got {participant!r:.40}"
        )
    questionnaire = session.get("questionnaire")
    if not isinstance(questionnaire, dict):
        raise InvalidConfig(f"{path} has no `questionnaire`; the session's record is damaged")
    entries = [e for _, e in read_lines(directory / JOURNAL_FILE, _check_session_entry)]
    invalid = {
        (e["trial_id"], e["attempt"])
        for _, e in _checked_lines(directory / INVALID_FILE, _check_invalid)
    }
    answers = [
        e
        for _, e in _checked_lines(
            directory / ANSWERS_FILE, lambda e: _check_answer(e, questionnaire)
        )
    ]
    return session, entries, invalid, answers


#: What a session's trial row has beside a simulated study's (:data:`ROW_FIELDS`).
SESSION_ROW_FIELDS: dict[str, type | tuple[type, ...]] = {
    "practice": bool,
    "trial_id": str,
    "attempt": int,
    "wall_s": (int, float),
}


def _check_session_entry(entry: Any) -> str:
    """A session's journal line: a study's (:func:`check_entry`) and the session's own fields
    (ValueError naming the field; the journal reader adds the file and the line)."""
    key = check_entry(entry)
    row = entry["row"]
    for name, kind in SESSION_ROW_FIELDS.items():
        value = row.get(name)
        if name not in row:
            raise ValueError(f"`row.{name}` is missing")
        if (isinstance(value, bool) and kind is not bool) or not isinstance(value, kind):
            raise ValueError(f"`row.{name}` has the wrong kind: {value!r:.40}")
    return key


def _checked_lines(path: Path, check: Any) -> list[tuple[int, dict[str, Any]]]:
    """The lines of ``path`` (torn last line repaired), each checked: a bad one raises
    InvalidConfig naming the file, the line and the field."""
    lines = read_lines(path)
    for number, entry in lines:
        try:
            check(entry)
        except (KeyError, TypeError, ValueError) as exc:
            raise InvalidConfig(f"{path}: line {number}: {exc}") from None
    return lines


def _check_invalid(entry: dict[str, Any]) -> None:
    if not isinstance(entry.get("trial_id"), str):
        raise ValueError("`trial_id` must be a string")
    attempt = entry.get("attempt")
    if isinstance(attempt, bool) or not isinstance(attempt, int):
        raise ValueError(f"`attempt` must be an integer, got {attempt!r}")


def _check_answer(entry: dict[str, Any], questionnaire: dict[str, Any]) -> None:
    """An answer line: its trial, an item of the session's questionnaire, a known mode (or
    none, for an item asked once), and an integer on the scale."""
    from robosuite_sa.assist.config import MODES

    if not isinstance(entry.get("trial_id"), str):
        raise ValueError("`trial_id` must be a string")
    items = [i.get("id") for i in questionnaire.get("items", []) if isinstance(i, dict)]
    if entry.get("item") not in items:
        raise ValueError(
            f"`item` {entry.get('item')!r} is not one of the session's questionnaire "
            f"({', '.join(map(str, items))})"
        )
    mode = entry.get("mode")
    if mode is not None and mode not in MODES:
        raise ValueError(f"`mode` {mode!r}; allowed: {', '.join(MODES)} or null")
    points = int(questionnaire.get("scale", {}).get("points", 0))
    answer = entry.get("answer")
    if isinstance(answer, bool) or not isinstance(answer, int) or not 1 <= answer <= points:
        raise ValueError(f"`answer` must be an integer from 1 to {points}, got {answer!r:.40}")


def _check_same_study(sessions: Sequence[SessionData]) -> None:
    first = sessions[0].session["design"]
    seen: dict[int, Path] = {}
    for s in sessions:
        design = s.session["design"]
        for key in ("study", "cells", "horizon", "preset", "seed"):
            if design[key] != first[key]:
                raise InvalidConfig(
                    f"{s.directory} ran another design ({key} {design[key]!r}) than "
                    f"{sessions[0].directory} ({first[key]!r}); report each design on its own"
                )
        if s.session["questionnaire"] != sessions[0].session["questionnaire"]:
            mine = [i.get("id") for i in s.session["questionnaire"].get("items", [])]
            theirs = [i.get("id") for i in sessions[0].session["questionnaire"].get("items", [])]
            raise InvalidConfig(
                f"{s.directory} asked another questionnaire (items {', '.join(map(str, mine))}) "
                f"than {sessions[0].directory} ({', '.join(map(str, theirs))}); report the "
                "sessions of each questionnaire on their own"
            )
        if s.participant in seen:
            raise InvalidConfig(
                f"{s.directory} and {seen[s.participant]} both hold participant "
                f"{s.participant}; give each participant's directory once"
            )
        seen[s.participant] = s.directory


def analysed_rows(
    sessions: Sequence[SessionData],
) -> tuple[list[SessionData], list[tuple[SessionData, str]]]:
    """The complete participants' sessions, and the others with why they are dropped."""
    complete, dropped = [], []
    for s in sessions:
        missing = s.missing()
        if missing:
            shown = ", ".join(f"{c}/{m}" for c, m in missing[:4]) + (
                ", ..." if len(missing) > 4 else ""
            )
            dropped.append((s, f"{len(missing)} of {len(s.cells)} conditions not done ({shown})"))
        else:
            complete.append(s)
    return complete, dropped


def likert_summary(
    sessions: Sequence[SessionData], questionnaire: dict[str, Any], modes: Sequence[str]
) -> tuple[list[dict[str, Any]], list[dict[str, Any]], list[dict[str, Any]]]:
    """The questionnaire's numbers: ``(rows, summary, tests)``.

    ``rows``: one per participant, item and mode (``mode`` is ``session`` for an item asked
    once), the participant's mean answer over that mode's task variants; ``summary``: per item
    and mode, n, mean and SEM; ``tests``: paired tests between modes per item.
    """
    from robosuite_sa.study.report import _mean_sem
    from robosuite_sa.study.stats import paired_tests

    cell: dict[tuple[int, str, str], list[float]] = {}
    for s in sessions:
        for a in s.answers:
            mode = a["mode"] if a["mode"] is not None else "session"
            cell.setdefault((s.participant, a["item"], mode), []).append(float(a["answer"]))
    items = [i["id"] for i in questionnaire["items"]]
    order = [*modes, "session"]
    rows = [
        {"participant": p, "item": item, "mode": mode, "answer": float(np.mean(v))}
        for (p, item, mode), v in sorted(  # in the questionnaire's order of items and modes
            cell.items(), key=lambda kv: (items.index(kv[0][1]), order.index(kv[0][2]), kv[0][0])
        )
    ]
    order = [m for m in order if any(r["mode"] == m for r in rows)]
    summary = []
    for item in items:
        for mode in order:
            values = [r["answer"] for r in rows if r["item"] == item and r["mode"] == mode]
            if values:
                summary.append({"item": item, "mode": mode, "n": len(values), **_mean_sem(values)})
    preferred = [m for m in PREFERRED if m in modes]
    by_mode = [r for r in rows if r["mode"] != "session"]
    tests = paired_tests(by_mode, metric="answer", group="item", modes=preferred) if by_mode else []
    return rows, summary, tests


def write_report(directories: Sequence[str | Path], out: str | Path) -> dict[str, Path]:
    """The report of the session directories ``directories`` in ``out``.

    Raises:
        InvalidConfig: for a directory that is no session's, sessions of different designs,
            a participant given twice, or no complete participant.
    """
    from robosuite_sa.study.plots import plot_inputs
    from robosuite_sa.study.report import write_outputs
    from robosuite_sa.study.runner import StudyResult, study_preset

    if not directories:
        raise InvalidConfig("give one or more session directories")
    sessions = sorted((read_session(d) for d in directories), key=lambda s: s.participant)
    _check_same_study(sessions)
    complete, dropped = analysed_rows(sessions)
    if not complete:
        reasons = "; ".join(f"{s.directory}: {why}" for s, why in dropped)
        raise InvalidConfig(f"no participant completed every condition ({reasons})")
    first = sessions[0].session
    design, options = first["design"], first["options"]
    spec = study_preset(
        design["study"],
        participants=len(complete),
        tasks=options.get("tasks"),
        modes=options.get("modes"),
        horizon=design["horizon"],
        preset=design["preset"],
        seed=design["seed"],
    )
    labels, modes = [c.label for c in spec.conditions], list(spec.modes)
    records = sorted(
        (e for s in complete for e in s.counted),
        key=lambda e: (
            e["row"]["participant"],
            labels.index(e["row"]["condition"]),
            modes.index(e["row"]["mode"]),
        ),
    )
    rows = [e["row"] for e in records]
    result = StudyResult(
        spec=spec,
        rows=rows,
        traces=[trace_from_entry(e) for e in records],
        participants=[],
        wall_time_s=float(sum(r["wall_s"] for r in rows)),
        workers=1,
        executor="session",
    )
    questionnaire = first["questionnaire"]
    l_rows, l_summary, l_tests = likert_summary(complete, questionnaire, modes)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    extra_paths: dict[str, Path] = {}
    if l_rows:
        items = [
            i["id"] for i in questionnaire["items"] if any(r["item"] == i["id"] for r in l_rows)
        ]
        points = int(questionnaire["scale"]["points"])
        extra_paths["likert_png"] = plot_inputs(
            l_rows,
            out / "likert.png",
            groups=items,
            modes=[m for m in (*modes, "session") if any(r["mode"] == m for r in l_rows)],
            group="item",
            metric="answer",
            ylabel=f"answer (1-{points})",
            ylim=(0, points + 0.5),
        )
    timing = _timing(rows)
    paths = write_outputs(
        result,
        out,
        setup=_setup(sessions, complete, dropped, spec, rows, timing),
        extra=_likert_lines(questionnaire, l_summary, l_tests),
        extra_summary={
            "sessions": [str(s.directory) for s in sessions],
            "participants_analysed": [s.participant for s in complete],
            "participants_dropped": [
                {"participant": s.participant, "directory": str(s.directory), "why": why}
                for s, why in dropped
            ],
            "timing": timing,
            "questionnaire": questionnaire,
            "likert": l_summary,
            "likert_tests": l_tests,
        },
    )
    return {**paths, **extra_paths}


def _timing(rows: Sequence[dict[str, Any]]) -> dict[str, Any]:
    rates = [float(r["achieved_hz"]) for r in rows if r["steps_recorded"]]
    late = sum(int(r["late_steps"]) for r in rows)
    steps = sum(int(r["steps_recorded"]) for r in rows)
    return {
        "control_hz": float(rows[0]["control_hz"]) if rows else math.nan,
        "achieved_hz_mean": float(np.mean(rates)) if rates else math.nan,
        "achieved_hz_min": float(np.min(rates)) if rates else math.nan,
        "late_steps": late,
        "steps": steps,
    }


def _setup(
    sessions: Sequence[SessionData],
    complete: Sequence[SessionData],
    dropped: Sequence[tuple[SessionData, str]],
    spec: Any,
    rows: Sequence[dict[str, Any]],
    timing: dict[str, Any],
) -> list[str]:
    devices = sorted({r["device"] for r in rows})
    versions = sorted({str(s.session.get("robosuite_sa")) for s in sessions})
    people = "simulated participants (--device sim)" if devices == ["sim"] else "participants"
    lines = [
        f"# {spec.name}: {people} at the gamepad",
        "",
        f"{len(complete)} participant(s) ({', '.join(str(s.participant) for s in complete)}) x "
        f"{len(spec.conditions)} task variant(s) x {len(spec.modes)} modes "
        f"({', '.join(spec.modes)}), paired, the order counterbalanced by a balanced Latin "
        f"square; horizon {spec.horizon} steps, preset `{spec.preset}`, seed {spec.seed}. "
        f"{len(rows)} trials analysed from {len(sessions)} session director"
        f"{'y' if len(sessions) == 1 else 'ies'} (practice and trials marked invalid left "
        f"out), device(s): {', '.join(devices)}; robosuite-sa {', '.join(versions)}.",
        "",
        f"The control loop ran at {timing['achieved_hz_mean']:.1f} steps/s on average (the "
        f"slowest trial {timing['achieved_hz_min']:.1f}) of {timing['control_hz']:.0f} Hz; "
        f"{timing['late_steps']} of {timing['steps']} steps started more than 5 ms late.",
    ]
    if dropped:
        lines += ["", f"Dropped ({len(dropped)}, the paired tests need every condition):"]
        lines += [f"- participant {s.participant} ({s.directory}): {why}" for s, why in dropped]
    else:
        lines += ["", "No participant was dropped: every one completed every condition."]
    return lines


def _likert_lines(
    questionnaire: dict[str, Any],
    summary: Sequence[dict[str, Any]],
    tests: Sequence[dict[str, Any]],
) -> list[str]:
    from robosuite_sa.study.report_md import tests_table

    scale = questionnaire["scale"]
    texts = {i["id"]: i["text"] for i in questionnaire["items"]}
    lines = [
        "",
        f"## Questionnaire ({scale['points']}-point scale: 1 = {scale['low']}, "
        f"{scale['points']} = {scale['high']})",
        "",
    ]
    if not summary:
        return [*lines, "No answers were recorded."]
    lines += [
        "A participant's answers to an item in one mode are averaged over its task variants "
        "first; mean +- SEM over participants. Figure: `likert.png` (like the paper's Fig. 5 "
        "right).",
        "",
        "| item | statement | mode | n | mean | SEM |",
        "|---|---|---|---|---|---|",
    ]
    for e in summary:
        lines.append(
            f"| {e['item']} | {texts.get(e['item'], '')} | {e['mode']} | {e['n']} | "
            f"{e['mean']:.2f} | {e['sem']:.2f} |"
        )
    if tests:
        lines += [
            "",
            "### Paired tests on the answers (t > 0: a higher answer with the first mode)",
            "",
            *tests_table(tests, "item", decimals=2),
        ]
    return lines
