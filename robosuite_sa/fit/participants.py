"""``participants.json``: fitted participants that the study runner runs instead of draws.

The file (written by ``robosuite-sa-fit``, read by ``robosuite-sa-study --participants-from``)::

    {
      "format": "robosuite-sa participants",
      "version": 1,
      "participants": [
        {"id": "p03",                        # where the data came from
         "fitted": {"release_threshold": 0.62, "reaction_delay_s": 0.25, ...},
         "drawn": ["slow_radius", ...],      # left at ParticipantDistribution, with
         "notes": {"slow_radius": "why"},    # why each was not fitted
         "data": {"episodes": 12, "steps": 4100}},
        ...
      ]
    }

Participant ``p`` of the study is entry ``p``: its ``fitted`` fields are pinned, and every other
:class:`~robosuite_sa.operators.OperatorParams` field is drawn from the study's
:class:`~robosuite_sa.operators.ParticipantDistribution` exactly as it would be for participant
``p`` (:func:`robosuite_sa.study.runner.participant_params`). A file whose ``fitted`` holds every
field describes its participants completely (the truth of a recovery study).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any

from robosuite_sa.checks import read_json_file
from robosuite_sa.durable import write_json
from robosuite_sa.errors import InvalidConfig
from robosuite_sa.operators.participant_model import OperatorParams

__all__ = [
    "PARTICIPANTS_FORMAT",
    "FittedParticipant",
    "load_participants",
    "write_participants",
]

PARTICIPANTS_FORMAT = "robosuite-sa participants"
_VERSION = 1
_FIELDS = tuple(f.name for f in fields(OperatorParams))


@dataclass(frozen=True)
class FittedParticipant:
    """One participant of a ``participants.json``.

    Attributes:
        id: where its data came from (a participant's label in the data).
        fitted: the OperatorParams fields fitted (pinned in a study).
        notes: per field, how it was fitted or why it was not.
        data: how many episodes and steps the fit rests on (free-form counts).
    """

    id: str
    fitted: dict[str, float]
    notes: dict[str, str] = field(default_factory=dict)
    data: dict[str, Any] = field(default_factory=dict)

    @property
    def drawn(self) -> list[str]:
        """The fields left to the study's distribution."""
        return [name for name in _FIELDS if name not in self.fitted]

    def pinned(self) -> tuple[tuple[str, float], ...]:
        """``fitted`` as the study runner's ``participants_fixed`` entry."""
        return tuple(sorted((k, float(v)) for k, v in self.fitted.items()))

    def to_dict(self) -> dict[str, Any]:
        """The participant's JSON object."""
        return {
            "id": self.id,
            "fitted": {k: float(v) for k, v in self.fitted.items()},
            "drawn": self.drawn,
            "notes": dict(self.notes),
            "data": dict(self.data),
        }


def write_participants(
    path: str | Path, participants: list[FittedParticipant], source: dict[str, Any] | None = None
) -> Path:
    """Write ``participants`` to ``path`` (checked first, as :func:`load_participants` would)."""
    for p in participants:
        _check_fitted(p.fitted, f"participant {p.id!r}")
    doc = {
        "format": PARTICIPANTS_FORMAT,
        "version": _VERSION,
        "source": source or {},
        "participants": [p.to_dict() for p in participants],
    }
    path = Path(path)
    write_json(path, doc, indent=1, trailing_newline=True, what=str(path))
    return path


def load_participants(path: str | Path) -> list[FittedParticipant]:
    """Read and check a ``participants.json``.

    Raises:
        InvalidConfig: naming the file and what is wrong: not JSON, another format, no
            participants, an unknown field, a value that is not a number or outside the
            field's range.
    """
    path = Path(path)
    doc = read_json_file(path, "participants file")
    if not isinstance(doc, dict) or doc.get("format") != PARTICIPANTS_FORMAT:
        raise InvalidConfig(
            f"{path} is not a participants file (its `format` must be {PARTICIPANTS_FORMAT!r}; "
            "robosuite-sa-fit writes one as OUT/participants.json)"
        )
    if doc.get("version") != _VERSION:
        raise InvalidConfig(
            f"{path}: version {doc.get('version')!r}, this package reads {_VERSION}"
        )
    entries = doc.get("participants")
    if not isinstance(entries, list) or not entries:
        raise InvalidConfig(f"{path}: `participants` must be a non-empty list")
    out = []
    for i, entry in enumerate(entries):
        where = f"{path}: participants[{i}]"
        if not isinstance(entry, dict) or not isinstance(entry.get("fitted"), dict):
            raise InvalidConfig(f"{where} must be an object with a `fitted` object")
        fitted = entry["fitted"]
        _check_fitted(fitted, where)
        out.append(
            FittedParticipant(
                id=str(entry.get("id", i)),
                fitted={k: float(v) for k, v in fitted.items()},
                notes={str(k): str(v) for k, v in (entry.get("notes") or {}).items()},
                data=dict(entry.get("data") or {}),
            )
        )
    return out


def _check_fitted(fitted: dict[str, Any], where: str) -> None:
    unknown = sorted(set(fitted) - set(_FIELDS))
    if unknown:
        raise InvalidConfig(
            f"{where}: unknown OperatorParams field(s) {', '.join(unknown)}; "
            f"allowed: {', '.join(_FIELDS)}"
        )
    for name, value in fitted.items():
        if (
            isinstance(value, bool)
            or not isinstance(value, int | float)
            or not math.isfinite(value)
        ):
            raise InvalidConfig(f"{where}: `{name}` must be a finite number, got {value!r}")
        try:
            OperatorParams().replace(**{name: float(value)})
        except InvalidConfig as exc:
            raise InvalidConfig(f"{where}: {exc}") from None
