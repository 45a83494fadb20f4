"""The online study's settings: objects on a table seen from above, and the robot's start.

A settings file is TOML (the paper's five ship as ``settings_files/paper.toml`` beside this
module, the default)::

    name = "paper"
    [motion]
    steps = 36                            # control steps of motion shown, 1-400 (20 Hz)
    [[settings]]
    id = "s1"
    robot_start = [0.0, -0.40]            # metres in the table's plane, each in [-0.5, 0.5]
    objects = [
      { name = "green square", shape = "square", colour = "green", position = [-0.25, 0.25],
        prior = 0.7, goal = true },       # the participant's goal: exactly one per setting
      { name = "red circle", shape = "circle", colour = "red", position = [0.05, 0.3],
        prior = 0.3 },
    ]

``prior`` is the robot's belief in each object when the motion begins (positive, summing to 1
within 0.01); ``shape`` one of :data:`SHAPES`, ``colour`` one of :data:`COLOURS`. Every field
is checked, and a bad one fails naming the file, the setting, the object and the field
(:class:`SettingsError`).
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

from robosuite_sa.checks import check_int, check_number
from robosuite_sa.errors import InvalidConfig

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

__all__ = [
    "COLOURS",
    "SHAPES",
    "OnlineObject",
    "OnlineSetting",
    "SettingsError",
    "StudySettings",
    "default_settings",
    "load_settings",
]

SHAPES: tuple[str, ...] = ("square", "circle", "triangle", "diamond")
#: The colours an object may have, and how the page draws them.
COLOURS: dict[str, str] = {
    "green": "#2ca02c",
    "red": "#d62728",
    "blue": "#1f77b4",
    "orange": "#ff7f0e",
    "purple": "#9467bd",
    "grey": "#7f7f7f",
}
#: Half the side of the table (m): every position lies in [-HALF, HALF] on both axes.
HALF = 0.5
MAX_OBJECTS = 6
MAX_STEPS = 400


class SettingsError(InvalidConfig):
    """A settings file that cannot be used; the message names the file, place and field."""


@dataclass(frozen=True)
class OnlineObject:
    """One object of a setting (positions in metres in the table's plane)."""

    name: str
    shape: str
    colour: str
    position: tuple[float, float]
    prior: float
    goal: bool


@dataclass(frozen=True)
class OnlineSetting:
    """One setting: its objects (exactly one the goal) and where the robot starts."""

    id: str
    robot_start: tuple[float, float]
    objects: tuple[OnlineObject, ...]

    @property
    def goal(self) -> OnlineObject:
        """The participant's goal."""
        return next(o for o in self.objects if o.goal)


@dataclass(frozen=True)
class StudySettings:
    """Every setting of a study and the motion shown."""

    name: str
    steps: int
    settings: tuple[OnlineSetting, ...]
    source: str

    def setting(self, setting_id: str) -> OnlineSetting:
        """The setting of id ``setting_id``."""
        for s in self.settings:
            if s.id == setting_id:
                return s
        raise SettingsError(f"{self.source}: no setting {setting_id!r}")


def _refuse_unknown(data: dict[str, Any], allowed: tuple[str, ...], where: str) -> None:
    extra = sorted(set(data) - set(allowed))
    if extra:
        raise SettingsError(
            f"{where}: unknown field(s) {', '.join(extra)}; allowed: {', '.join(allowed)}"
        )


def _checked(check: Any, where: str, *args: Any) -> Any:
    """``check(*args, error=SettingsError)`` (:mod:`robosuite_sa.checks`), its message led by
    ``where`` (the file, the setting, the object)."""
    try:
        return check(*args, error=SettingsError)
    except SettingsError as err:
        raise SettingsError(f"{where}: {err}") from None


def _point(value: Any, where: str, name: str) -> tuple[float, float]:
    if not isinstance(value, list) or len(value) != 2:
        raise SettingsError(
            f"{where}: `{name}` must be a list of two numbers [x, y] (m), got {value!r}"
        )
    x, y = (
        _checked(check_number, where, f"{name}[{i}]", v, -HALF, HALF) for i, v in enumerate(value)
    )
    return x, y


def _text(data: dict[str, Any], key: str, where: str) -> str:
    if key not in data:
        raise SettingsError(f"{where}: missing field `{key}`")
    value = data[key]
    if not isinstance(value, str) or not value.strip() or len(value) > 40:
        raise SettingsError(f"{where}: `{key}` must be a non-empty string of at most 40 characters")
    return value


def _object(data: Any, where: str) -> OnlineObject:
    if not isinstance(data, dict):
        raise SettingsError(f"{where} must be a table of fields, got {data!r}")
    _refuse_unknown(data, ("name", "shape", "colour", "position", "prior", "goal"), where)
    name = _text(data, "name", where)
    shape = _text(data, "shape", where)
    if shape not in SHAPES:
        raise SettingsError(f"{where}: `shape` {shape!r}; allowed: {', '.join(SHAPES)}")
    colour = _text(data, "colour", where)
    if colour not in COLOURS:
        raise SettingsError(f"{where}: `colour` {colour!r}; allowed: {', '.join(COLOURS)}")
    for key in ("position", "prior"):
        if key not in data:
            raise SettingsError(f"{where}: missing field `{key}`")
    goal = data.get("goal", False)
    if not isinstance(goal, bool):
        raise SettingsError(f"{where}: `goal` must be true or false, got {goal!r}")
    return OnlineObject(
        name,
        shape,
        colour,
        _point(data["position"], where, "position"),
        _checked(check_number, where, "prior", data["prior"], 1e-6, 1.0),
        goal,
    )


def _setting(data: Any, where: str) -> OnlineSetting:
    if not isinstance(data, dict):
        raise SettingsError(f"{where} must be a table of fields")
    _refuse_unknown(data, ("id", "robot_start", "objects"), where)
    sid = _text(data, "id", where)
    where = f"{where} ({sid!r})"
    if "robot_start" not in data:
        raise SettingsError(f"{where}: missing field `robot_start`")
    start = _point(data["robot_start"], where, "robot_start")
    objects = data.get("objects")
    if not isinstance(objects, list) or not 2 <= len(objects) <= MAX_OBJECTS:
        raise SettingsError(f"{where}: `objects` must be a list of 2 to {MAX_OBJECTS} objects")
    parsed = tuple(_object(o, f"{where}, object {i + 1}") for i, o in enumerate(objects))
    names = [o.name for o in parsed]
    if len(set(names)) != len(names):
        raise SettingsError(f"{where}: two objects share a name ({', '.join(names)})")
    goals = [o.name for o in parsed if o.goal]
    if len(goals) != 1:
        raise SettingsError(f"{where}: exactly one object must have `goal = true`, got {goals}")
    total = sum(o.prior for o in parsed)
    if abs(total - 1.0) > 0.01:
        raise SettingsError(f"{where}: the objects' `prior` must sum to 1, got {total:.3f}")
    for o in parsed:
        if math.dist(o.position, start) < 0.05:
            raise SettingsError(f"{where}: {o.name!r} lies within 5 cm of `robot_start`")
    return OnlineSetting(sid, start, parsed)


def load_settings(path: str | Path | None = None) -> StudySettings:
    """The settings of ``path`` (TOML), or the paper's five (None); checked field by field.

    Raises:
        SettingsError: naming the file, the setting, the object and the field.
    """
    if path is None:
        ref = resources.files("robosuite_sa.online").joinpath("settings_files/paper.toml")
        text, source = ref.read_text(encoding="utf-8"), "the paper's settings"
    else:
        p = Path(path)
        source = str(p)
        try:
            text = p.read_bytes().decode("utf-8")
        except FileNotFoundError:
            raise SettingsError(f"{source}: no such settings file") from None
        except (OSError, UnicodeDecodeError) as err:
            raise SettingsError(f"{source}: cannot read it as UTF-8 text ({err})") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise SettingsError(f"{source}: not valid TOML ({err})") from None
    _refuse_unknown(data, ("name", "motion", "settings"), source)
    name = data.get("name", Path(source).stem)
    if not isinstance(name, str):
        raise SettingsError(f"{source}: `name` must be a string")
    motion = data.get("motion", {})
    if not isinstance(motion, dict):
        raise SettingsError(f"{source}: `motion` must be a table")
    _refuse_unknown(motion, ("steps",), f"{source}: [motion]")
    steps = _checked(
        check_int, f"{source}: [motion]", "steps", motion.get("steps", 36), 1, MAX_STEPS
    )
    raw = data.get("settings")
    if not isinstance(raw, list) or not raw:
        raise SettingsError(f"{source}: needs at least one [[settings]] table")
    settings = tuple(_setting(s, f"{source}: setting {i + 1}") for i, s in enumerate(raw))
    ids = [s.id for s in settings]
    if len(set(ids)) != len(ids):
        raise SettingsError(f"{source}: two settings share an id ({', '.join(ids)})")
    return StudySettings(name, steps, settings, source)


def default_settings() -> StudySettings:
    """The paper's five settings (``settings_files/paper.toml``)."""
    return load_settings(None)
