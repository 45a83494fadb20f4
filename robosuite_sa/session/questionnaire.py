"""The questionnaire of a session: Likert items from a TOML file, and a simulated participant's
answers.

The package ships the paper's sets (``questionnaires/study1.toml`` and ``study2.toml`` beside
this module); ``--questionnaire FILE`` replaces them. The format (docs/sessions.md)::

    name = "study2"
    intro = "Please answer a few questions about the robot you just used."   # optional
    [scale]
    points = 7                      # 2 to 11
    low = "Strongly disagree"       # the anchors under the first and the last point
    high = "Strongly agree"
    labels = ["...", ...]           # optional: one per point
    [[items]]
    id = "control"                  # a name for the files and the report
    text = "I could easily control the robot."
    when = "condition"              # after each condition, or "session": once at the end
    modes = ["learning", "aligned"] # optional: only after conditions in these modes

A file with a missing field, an unknown one, a scale outside 2-11 points or two items of one
id fails naming the file, the item and the field (:class:`QuestionnaireError`).
"""

from __future__ import annotations

import json
import re
import sys
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

from robosuite_sa.assist.config import MODES
from robosuite_sa.errors import InvalidConfig

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

__all__ = [
    "MAX_POINTS",
    "MIN_POINTS",
    "WHEN",
    "AnswerSheet",
    "Item",
    "Questionnaire",
    "QuestionnaireError",
    "Scale",
    "default_questionnaire",
]

MIN_POINTS, MAX_POINTS = 2, 11
WHEN = ("condition", "session")
"""When an item is asked: after each condition, or once at the end of the session."""
_ID = re.compile(r"^[A-Za-z][A-Za-z0-9_-]*$")


class QuestionnaireError(InvalidConfig):
    """A questionnaire or answers file that cannot be used; the message names what is wrong."""


@dataclass(frozen=True)
class Scale:
    """A Likert scale: ``points`` answers, 1 to ``points``, with its two anchors."""

    points: int
    low: str
    high: str
    labels: tuple[str, ...] = ()
    """One label per point (empty: the points show their numbers only)."""

    @property
    def midpoint(self) -> int:
        """The middle answer (the lower of the two middles for an even scale)."""
        return (self.points + 1) // 2

    def label(self, value: int) -> str:
        """What answer ``value`` says: its label, else its number with the anchor at an end."""
        if self.labels:
            return self.labels[value - 1]
        anchor = {1: self.low, self.points: self.high}.get(value)
        return f"{value} ({anchor})" if anchor else str(value)


@dataclass(frozen=True)
class Item:
    """One question."""

    id: str
    text: str
    when: str
    modes: tuple[str, ...] = ()
    """The modes after whose conditions it is asked (empty: every mode)."""

    def asked_after(self, mode: str) -> bool:
        """Whether the item is asked after a condition in ``mode``."""
        return self.when == "condition" and (not self.modes or mode in self.modes)


@dataclass(frozen=True)
class Questionnaire:
    """The items, their scale and when they are asked."""

    name: str
    scale: Scale
    items: tuple[Item, ...]
    intro: str = ""
    source: str = ""
    """Where it was read from (a file, or the package's set)."""

    def after_condition(self, mode: str) -> list[Item]:
        """The items asked after a condition in ``mode``, in the file's order."""
        return [i for i in self.items if i.asked_after(mode)]

    def at_end(self) -> list[Item]:
        """The items asked once, at the end of the session."""
        return [i for i in self.items if i.when == "session"]

    def item(self, item_id: str) -> Item:
        """The item named ``item_id``."""
        for i in self.items:
            if i.id == item_id:
                return i
        raise KeyError(item_id)

    def to_dict(self) -> dict[str, Any]:
        """The questionnaire as the TOML file gives it (``session.json`` keeps it)."""
        scale: dict[str, Any] = {"points": self.scale.points, "low": self.scale.low}
        scale["high"] = self.scale.high
        if self.scale.labels:
            scale["labels"] = list(self.scale.labels)
        items = []
        for i in self.items:
            entry: dict[str, Any] = {"id": i.id, "text": i.text, "when": i.when}
            if i.modes:
                entry["modes"] = list(i.modes)
            items.append(entry)
        return {"name": self.name, "intro": self.intro, "scale": scale, "items": items}

    @classmethod
    def from_dict(cls, data: Any, where: str) -> Questionnaire:
        """The questionnaire of ``data`` (a parsed TOML file), checked.

        Raises:
            QuestionnaireError: naming ``where``, the item and the field that is wrong.
        """
        if not isinstance(data, Mapping):
            raise QuestionnaireError(f"{where}: a questionnaire is a table, got {data!r}")
        _refuse_unknown(data, ("name", "intro", "scale", "items"), where)
        for key in ("scale", "items"):
            if key not in data:
                raise QuestionnaireError(f"{where}: `{key}` is missing")
        scale = _scale(data["scale"], where)
        raw_items = data["items"]
        if not isinstance(raw_items, list) or not raw_items:
            raise QuestionnaireError(
                f"{where}: `items` must be a list of one or more [[items]] tables"
            )
        items = tuple(_item(raw, n, where) for n, raw in enumerate(raw_items, start=1))
        seen: set[str] = set()
        for item in items:
            if item.id in seen:
                raise QuestionnaireError(f"{where}: two items have the id {item.id!r}")
            seen.add(item.id)
        return cls(
            name=_text(data, "name", where, default="questionnaire"),
            scale=scale,
            items=items,
            intro=_text(data, "intro", where, default=""),
            source=where,
        )

    @classmethod
    def from_file(cls, path: str | Path) -> Questionnaire:
        """Read and check a questionnaire TOML file.

        Raises:
            QuestionnaireError: for a missing, unreadable or bad file, naming it.
        """
        path = Path(path)
        try:
            text = path.read_text(encoding="utf-8")
        except OSError as exc:
            raise QuestionnaireError(
                f"--questionnaire {path}: cannot read it ({exc.strerror})"
            ) from None
        except UnicodeDecodeError as exc:
            raise QuestionnaireError(
                f"--questionnaire {path}: not UTF-8 text (byte {exc.start}); save it as UTF-8"
            ) from None
        try:
            data = tomllib.loads(text)
        except tomllib.TOMLDecodeError as exc:
            raise QuestionnaireError(f"{path}: not a TOML file: {exc}") from None
        return cls.from_dict(data, str(path))


def default_questionnaire(study: str) -> Questionnaire:
    """The package's questionnaire of ``study`` (``study1`` or ``study2``)."""
    name = f"{study}.toml"
    text = resources.files("robosuite_sa.session").joinpath("questionnaires", name).read_text()
    return Questionnaire.from_dict(
        tomllib.loads(text), f"robosuite_sa/session/questionnaires/{name}"
    )


def _refuse_unknown(data: Mapping[str, Any], allowed: Sequence[str], where: str) -> None:
    unknown = [k for k in data if k not in allowed]
    if unknown:
        raise QuestionnaireError(
            f"{where}: unknown field(s) {', '.join(map(repr, unknown))}; allowed: "
            + ", ".join(allowed)
        )


def _text(data: Mapping[str, Any], key: str, where: str, *, default: str | None = None) -> str:
    if key not in data:
        if default is None:
            raise QuestionnaireError(f"{where}: `{key}` is missing")
        return default
    value = data[key]
    if not isinstance(value, str) or (default is None and not value.strip()):
        raise QuestionnaireError(f"{where}: `{key}` must be a non-empty string, got {value!r}")
    return value.strip()


def _scale(data: Any, where: str) -> Scale:
    here = f"{where}, [scale]"
    if not isinstance(data, Mapping):
        raise QuestionnaireError(f"{here}: must be a table (points, low, high), got {data!r}")
    _refuse_unknown(data, ("points", "low", "high", "labels"), here)
    if "points" not in data:
        raise QuestionnaireError(f"{here}: `points` is missing")
    points = data["points"]
    if isinstance(points, bool) or not isinstance(points, int):
        raise QuestionnaireError(f"{here}: `points` must be an integer, got {points!r}")
    if not MIN_POINTS <= points <= MAX_POINTS:
        raise QuestionnaireError(
            f"{here}: `points` must be {MIN_POINTS} to {MAX_POINTS} (a scale of 2-11 points), "
            f"got {points}"
        )
    labels = data.get("labels", [])
    if not isinstance(labels, list) or not all(isinstance(s, str) and s for s in labels):
        raise QuestionnaireError(f"{here}: `labels` must be a list of strings, got {labels!r}")
    if labels and len(labels) != points:
        raise QuestionnaireError(
            f"{here}: `labels` gives {len(labels)} labels for a scale of {points} points"
        )
    return Scale(points, _text(data, "low", here), _text(data, "high", here), tuple(labels))


def _item(data: Any, number: int, where: str) -> Item:
    name = data.get("id") if isinstance(data, Mapping) else None
    here = f"{where}, item {number}" + (f" ({name!r})" if isinstance(name, str) else "")
    if not isinstance(data, Mapping):
        raise QuestionnaireError(f"{here}: must be a table (id, text, when), got {data!r}")
    _refuse_unknown(data, ("id", "text", "when", "modes"), here)
    item_id = _text(data, "id", here)
    if not _ID.match(item_id):
        raise QuestionnaireError(
            f"{here}: `id` must be a name of letters, digits, _ and - (starting with a "
            f"letter), got {item_id!r}"
        )
    when = _text(data, "when", here)
    if when not in WHEN:
        raise QuestionnaireError(f"{here}: `when` must be one of {', '.join(WHEN)}, got {when!r}")
    modes = data.get("modes", [])
    if not isinstance(modes, list) or not all(m in MODES for m in modes):
        raise QuestionnaireError(
            f"{here}: `modes` must be a list of modes ({', '.join(MODES)}), got {modes!r}"
        )
    if modes and when != "condition":
        raise QuestionnaireError(f"{here}: `modes` is for items asked after each condition")
    return Item(item_id, _text(data, "text", here), when, tuple(modes))


class AnswerSheet:
    """What a simulated participant answers (``--device sim``).

    The file (TOML or JSON) maps an item's id to an answer, or to a table of answers by mode::

        control = 5
        assistance = { learning = 4, communication = 5, aligned = 6 }

    An item or mode it leaves out gets the default answer: the scale's midpoint (4 of 7).

    Raises:
        QuestionnaireError: for an unknown item or mode, or an answer outside the scale.
    """

    def __init__(
        self,
        questionnaire: Questionnaire,
        answers: Mapping[str, Any] | None = None,
        *,
        where: str = "--answers",
    ) -> None:
        self.questionnaire = questionnaire
        self._answers: dict[str, Any] = {}
        points = questionnaire.scale.points
        ids = [i.id for i in questionnaire.items]
        for key, value in (answers or {}).items():
            if key not in ids:
                raise QuestionnaireError(
                    f"{where}: no item {key!r} in the questionnaire; its items: {', '.join(ids)}"
                )
            by_mode = value if isinstance(value, Mapping) else {None: value}
            for mode, v in by_mode.items():
                if mode is not None and mode not in MODES:
                    raise QuestionnaireError(
                        f"{where}: `{key}` gives mode {mode!r}; modes: {', '.join(MODES)}"
                    )
                if isinstance(v, bool) or not isinstance(v, int) or not 1 <= v <= points:
                    raise QuestionnaireError(
                        f"{where}: `{key}` must be an answer 1 to {points}, got {v!r}"
                    )
            self._answers[key] = dict(by_mode)

    @classmethod
    def from_file(cls, questionnaire: Questionnaire, path: str | Path) -> AnswerSheet:
        """Read an answers file (``.toml`` or ``.json``)."""
        path = Path(path)
        try:
            text = path.read_text(encoding="utf-8")
        except OSError as exc:
            raise QuestionnaireError(f"--answers {path}: cannot read it ({exc.strerror})") from None
        except UnicodeDecodeError as exc:
            raise QuestionnaireError(
                f"--answers {path}: not UTF-8 text (byte {exc.start}); save it as UTF-8"
            ) from None
        try:
            data = json.loads(text) if path.suffix == ".json" else tomllib.loads(text)
        except (ValueError, tomllib.TOMLDecodeError) as exc:
            kind = "JSON" if path.suffix == ".json" else "TOML"
            raise QuestionnaireError(f"--answers {path}: not a {kind} file: {exc}") from None
        if not isinstance(data, dict):
            raise QuestionnaireError(f"--answers {path}: must map item ids to answers")
        return cls(questionnaire, data, where=f"--answers {path}")

    def answer(self, item_id: str, mode: str | None) -> int:
        """The answer to ``item_id`` after a condition in ``mode`` (None: at the end)."""
        given = self._answers.get(item_id, {})
        value = given.get(mode, given.get(None))
        return int(value) if value is not None else self.questionnaire.scale.midpoint
