"""Named populations of simulated participants, and the population file that holds one.

A population is a :class:`~robosuite_sa.operators.participant_model.ParticipantDistribution`:
where each simulated participant's parameters come from. Two are named:

- ``default``: the distribution this package was built with, its draws chosen by us
  (:class:`~robosuite_sa.operators.participant_model.ParticipantDistribution`, docs/study.md);
- ``people``: the same model with its draws fitted to the paper's own Study 1 participants
  (``robosuite-sa-fit ../shared/people/paper_study1``, docs/people.md), read from the file
  ``population_files/people.json`` shipped with the package.

A population file (written by ``robosuite-sa-fit`` as ``OUT/population.json``)::

    {"format": "robosuite-sa population", "version": 1,
     "name": "people",
     "ranges": {"effort": [0.93, 1.0], ...},    # U(low, high) per field
     "fixed": {"fine_effort": 1.0, ...},        # one value for everyone
     "notes": {"effort": "how it was fitted"},
     "source": {...}}

Every field not named keeps the default population's draw (or, for a field the default does
not draw, its :class:`~robosuite_sa.operators.participant_model.OperatorParams` default).
"""

from __future__ import annotations

import math
from importlib import resources
from pathlib import Path
from typing import Any

from robosuite_sa.checks import read_json_file
from robosuite_sa.durable import write_json
from robosuite_sa.errors import InvalidConfig, unknown_name
from robosuite_sa.operators.participant_model import ParticipantDistribution

__all__ = [
    "DEFAULT_POPULATION",
    "POPULATIONS",
    "POPULATION_FORMAT",
    "load_population",
    "population",
    "population_document",
    "population_from",
    "write_population",
]

POPULATION_FORMAT = "robosuite-sa population"
_VERSION = 1
POPULATIONS: tuple[str, ...] = ("default", "people")
"""The named populations (module docstring)."""
DEFAULT_POPULATION = "default"
"""The population a study draws from unless told otherwise (docs/people.md says why)."""


def population(name: str) -> ParticipantDistribution:
    """The named population (:data:`POPULATIONS`).

    Raises:
        UnknownName: for a name that is not one of them.
    """
    if not isinstance(name, str) or name.lower() not in POPULATIONS:
        raise unknown_name("population", name, POPULATIONS)
    if name.lower() == "default":
        return ParticipantDistribution()
    path = resources.files("robosuite_sa.operators") / "population_files" / f"{name.lower()}.json"
    with resources.as_file(path) as real:
        return load_population(real)


def population_from(value: str | Path) -> tuple[ParticipantDistribution, Path | None]:
    """A named population (:data:`POPULATIONS`, any case) or a population file, and the
    file's path (None for a name).

    Raises:
        UnknownName: for a value that is neither a name nor a ``.json`` or existing file.
        InvalidConfig: for a file that is not a good population file.
    """
    text = str(value)
    if text.lower() in POPULATIONS:
        return population(text), None
    if not (text.endswith(".json") or Path(text).exists()):
        raise unknown_name("population", text, (*POPULATIONS, "a population file"))
    return load_population(text), Path(text)


def population_document(
    distribution: ParticipantDistribution,
    *,
    name: str,
    notes: dict[str, str] | None = None,
    source: dict[str, Any] | None = None,
) -> dict[str, Any]:
    """The JSON document of a population file for ``distribution``."""
    return {
        "format": POPULATION_FORMAT,
        "version": _VERSION,
        "name": name,
        "ranges": {n: [float(lo), float(hi)] for n, lo, hi in distribution.ranges},
        "fixed": {n: float(v) for n, v in distribution.fixed},
        "notes": dict(notes or {}),
        "source": dict(source or {}),
    }


def write_population(path: str | Path, document: dict[str, Any]) -> Path:
    """Write a population file (checked first, as :func:`load_population` reads it)."""
    _distribution(document, str(path))
    path = Path(path)
    write_json(path, document, indent=1, trailing_newline=True, what=str(path))
    return path


def load_population(path: str | Path) -> ParticipantDistribution:
    """Read and check a population file.

    Raises:
        InvalidConfig: naming the file and what is wrong (not JSON, another format, an unknown
            field, a range that is not two numbers in the field's range, low above high).
    """
    return _distribution(read_json_file(path, "population file"), str(path))


def _distribution(doc: Any, where: str) -> ParticipantDistribution:
    if not isinstance(doc, dict) or doc.get("format") != POPULATION_FORMAT:
        raise InvalidConfig(
            f"{where} is not a population file (its `format` must be {POPULATION_FORMAT!r}; "
            "robosuite-sa-fit writes one as OUT/population.json)"
        )
    if doc.get("version") != _VERSION:
        raise InvalidConfig(f"{where}: version {doc.get('version')!r}, this package reads 1")
    ranges, fixed = doc.get("ranges", {}), doc.get("fixed", {})
    if not isinstance(ranges, dict) or not isinstance(fixed, dict):
        raise InvalidConfig(f"{where}: `ranges` and `fixed` must be objects of field -> value")
    out_ranges = []
    for name, pair in ranges.items():
        if not (isinstance(pair, list) and len(pair) == 2 and all(_finite(v) for v in pair)):
            raise InvalidConfig(
                f"{where}: `ranges.{name}` must be [low, high], two finite numbers; got {pair!r}"
            )
        out_ranges.append((str(name), float(pair[0]), float(pair[1])))
    out_fixed = []
    for name, value in fixed.items():
        if not _finite(value):
            raise InvalidConfig(f"{where}: `fixed.{name}` must be a finite number, got {value!r}")
        out_fixed.append((str(name), float(value)))
    try:
        return ParticipantDistribution(
            fixed=tuple(sorted(out_fixed)), ranges=tuple(sorted(out_ranges))
        )
    except InvalidConfig as exc:
        raise InvalidConfig(f"{where}: {exc}") from None


def _finite(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value)
