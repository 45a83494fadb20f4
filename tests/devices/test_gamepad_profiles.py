"""Profiles: built-ins, automatic selection, user files and their error messages."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from robosuite_sa.devices import PROFILE_NAMES, GamepadProfile, get_profile, load_profile
from robosuite_sa.devices.profiles import GENERIC, select_profile
from robosuite_sa.errors import InvalidConfig, UnknownName

VALID = {
    "name": "my_pad",
    "match": ["My Pad"],
    "axes": {"leftx": 0, "lefty": 1, "rightx": 3, "righty": 4},
    "buttons": {"x": 2, "y": 3, "leftshoulder": 4, "rightshoulder": 5, "back": 6, "start": 7},
    "hat": 0,
    "inverted_axes": ["righty"],
    "rumble": True,
}

VALID_TOML = """
name = "my_pad"
match = ["My Pad"]
inverted_axes = ["righty"]
rumble = true
hat = 0

[axes]
leftx = 0
lefty = 1
rightx = 3
righty = 4

[buttons]
x = 2
y = 3
leftshoulder = 4
rightshoulder = 5
back = 6
start = 7
"""


def test_builtin_names() -> None:
    assert PROFILE_NAMES == ("f310_xinput", "f710_xinput", "f310_dinput", "generic")
    for name in PROFILE_NAMES:
        assert get_profile(name).name == name


def test_unknown_profile_lists_names() -> None:
    with pytest.raises(UnknownName, match="f310_xinput, f710_xinput, f310_dinput, generic"):
        get_profile("f510")


@pytest.mark.parametrize(
    ("joystick_name", "num_axes", "expected"),
    [
        ("Logitech Gamepad F310", 6, "f310_xinput"),
        ("Logitech Gamepad F710", 6, "f710_xinput"),
        ("Logitech Logitech Dual Action", 4, "f310_dinput"),
        ("Some Pad Nobody Knows", 4, "generic"),
        ("Logitech Gamepad F310", 3, "generic"),  # too few axes for the XInput layout
    ],
    ids=["f310-x", "f710-x", "f310-d", "unknown", "too-few-axes"],
)
def test_select_profile(joystick_name: str, num_axes: int, expected: str) -> None:
    assert select_profile(joystick_name, num_axes).name == expected


@pytest.mark.parametrize("suffix", [".json", ".toml"])
def test_user_profile_loads(tmp_path: Path, suffix: str) -> None:
    path = tmp_path / f"pad{suffix}"
    path.write_text(json.dumps(VALID) if suffix == ".json" else VALID_TOML)
    profile = load_profile(path)
    assert isinstance(profile, GamepadProfile)
    assert profile.name == "my_pad"
    assert profile.axes["righty"] == 4
    assert profile.buttons["start"] == 7
    assert profile.inverted_axes == frozenset({"righty"})
    assert profile.rumble is True
    assert profile.matches("the my pad deluxe")


def _with(**changes: object) -> dict:
    data = json.loads(json.dumps(VALID))
    for dotted, value in changes.items():
        keys = dotted.split("__")
        target = data
        for key in keys[:-1]:
            target = target[key]
        if value is KeyError:
            del target[keys[-1]]
        else:
            target[keys[-1]] = value
    return data


@pytest.mark.parametrize(
    ("data", "bad_key"),
    [
        (_with(axis={"leftx": 0}), "`axis`"),
        (_with(axes__leftz=2), "unknown axis `axes.leftz`; allowed: leftx, lefty, rightx"),
        (_with(buttons__start="7"), "`buttons.start`"),
        (_with(buttons__start=-1), "`buttons.start`"),
        (_with(buttons__x=True), "`buttons.x`"),
        (_with(axes__righty=KeyError), "`axes.righty`"),
        (_with(buttons__back=KeyError), "`buttons.back`"),
        (_with(buttons__y=2), "`buttons.y` and `buttons.x` share index 2"),
        (_with(hat="up"), "`hat`"),
        (_with(inverted_axes=["lefttrigger"]), "`inverted_axes`"),
        (_with(match="My Pad"), "`match`"),
        (_with(rumble="yes"), "`rumble`"),
        (_with(name=KeyError), "`name`"),
    ],
    ids=[
        "unknown-top-level-key",
        "unknown-axis-name",
        "index-is-string",
        "negative-index",
        "index-is-bool",
        "missing-required-axis",
        "missing-required-button",
        "two-buttons-one-index",
        "bad-hat",
        "inverted-unmapped-axis",
        "match-not-a-list",
        "rumble-not-bool",
        "missing-name",
    ],
)
def test_malformed_profile_names_bad_key(tmp_path: Path, data: dict, bad_key: str) -> None:
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(data))
    with pytest.raises(InvalidConfig) as info:
        load_profile(path)
    assert bad_key in str(info.value)
    assert str(path) in str(info.value)


def test_unparsable_toml_names_file(tmp_path: Path) -> None:
    path = tmp_path / "bad.toml"
    path.write_text("[axes\nleftx = 0\n")
    with pytest.raises(InvalidConfig, match="cannot parse TOML"):
        load_profile(path)


def test_unknown_suffix(tmp_path: Path) -> None:
    path = tmp_path / "pad.yaml"
    path.write_text("name: x\n")
    with pytest.raises(InvalidConfig, match=r"allowed: \.json, \.toml"):
        load_profile(path)


def test_generic_is_the_fallback() -> None:
    assert GENERIC.match == ()
    assert GENERIC.num_axes == 6
