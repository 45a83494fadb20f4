"""Gamepad profiles from users' files: JSON or TOML tables with the keys of ``GamepadProfile``.

The format is described in ``docs/gamepad.md``; every malformed entry gives an error naming the
file and the key.
"""

from __future__ import annotations

import json
import sys
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from robosuite_sa.devices.profiles import GamepadProfile, check_index
from robosuite_sa.errors import InvalidConfig

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - exercised on Python 3.10 only
    import tomli as tomllib

__all__ = ["load_profile", "profile_from_mapping"]

_PROFILE_KEYS: tuple[str, ...] = (
    "name",
    "match",
    "axes",
    "buttons",
    "hat",
    "inverted_axes",
    "rumble",
)


def profile_from_mapping(data: Mapping[str, Any], source: str = "<mapping>") -> GamepadProfile:
    """Build a profile from parsed JSON/TOML data, naming the bad key when it is malformed.

    Args:
        data: A mapping with the keys of :class:`GamepadProfile` (``name``, ``axes`` and
            ``buttons`` required; ``match``, ``hat``, ``inverted_axes``, ``rumble`` optional).
        source: Where the data came from, used in error messages.

    Raises:
        InvalidConfig: for an unknown key, a wrong type, an unknown control name, a bad index,
            a missing required control or two controls on one index.
    """
    if not isinstance(data, Mapping):
        raise InvalidConfig(f"{source}: a gamepad profile must be a table/object, got {data!r}")
    for key in data:
        if key not in _PROFILE_KEYS:
            raise InvalidConfig(
                f"{source}: unknown key `{key}`; allowed: {', '.join(_PROFILE_KEYS)}"
            )
    for key in ("name", "axes", "buttons"):
        if key not in data:
            raise InvalidConfig(f"{source}: missing key `{key}`")
    # JSON can say `null`; TOML has no null, so "none" says the same.
    hat = data.get("hat", 0)
    hat = None if hat is None or hat == "none" else check_index("hat", hat, source)
    match = data.get("match", ())
    inverted = data.get("inverted_axes", ())
    for key, value in (("match", match), ("inverted_axes", inverted)):
        if (
            isinstance(value, str)
            or not isinstance(value, list | tuple)
            or not all(isinstance(v, str) for v in value)
        ):
            raise InvalidConfig(f"{source}: `{key}` must be a list of strings, got {value!r}")
    try:
        return GamepadProfile(
            name=data["name"],
            match=tuple(match),
            axes=data["axes"],
            buttons=data["buttons"],
            hat=hat,
            inverted_axes=frozenset(inverted),
            rumble=data.get("rumble", False),
        )
    except InvalidConfig as exc:
        raise InvalidConfig(f"{source}: {exc}") from None


def load_profile(path: str | Path) -> GamepadProfile:
    """Load a user profile from a ``.json`` or ``.toml`` file (format: ``docs/gamepad.md``).

    Raises:
        InvalidConfig: if the file cannot be parsed or the profile is malformed; the message
            names the file and the bad key.
        FileNotFoundError: if the file does not exist.
    """
    path = Path(path)
    suffix = path.suffix.lower()
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError as exc:
        raise InvalidConfig(
            f"{path}: not UTF-8 text (byte {exc.start}); save the profile as UTF-8 JSON or TOML"
        ) from None
    try:
        if suffix == ".json":
            data = json.loads(text)
        elif suffix == ".toml":
            data = tomllib.loads(text)
        else:
            raise InvalidConfig(
                f"{path}: unknown profile file type {suffix!r}; allowed: .json, .toml"
            )
    except (json.JSONDecodeError, tomllib.TOMLDecodeError) as exc:
        raise InvalidConfig(f"{path}: cannot parse {suffix[1:].upper()}: {exc}") from None
    return profile_from_mapping(data, source=str(path))
