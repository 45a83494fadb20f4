"""Profiles: built-ins, automatic selection, user files and their error messages."""

from __future__ import annotations

import ctypes
import json
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pygame
import pytest

from robosuite_sa.devices import (
    Gamepad,
    GamepadConfig,
    GamepadProfile,
    VirtualPad,
    _sdl,
    get_profile,
    load_profile,
)
from robosuite_sa.devices.backends import open_backend, start_sdl
from robosuite_sa.devices.profiles import GENERIC, STANDARD_BUTTONS, select_profile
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


class _Guid(ctypes.Structure):
    """``SDL_JoystickGUID``: 16 bytes, passed by value."""

    _fields_ = (("data", ctypes.c_uint8 * 16),)


def sdl_database_layout(guid: str) -> GamepadProfile:
    """The raw layout SDL's own game controller database gives the pad with ``guid``.

    The built-in profiles say they are taken from it (docs/gamepad.md); this reads the
    database of the SDL that pygame bundles, independently of the profiles.
    """
    start_sdl()  # SDL loads its database with the GameController API
    lib = ctypes.CDLL(_sdl.sdl_library()._name)  # own function objects, own declarations
    lib.SDL_JoystickGetGUIDFromString.argtypes = [ctypes.c_char_p]
    lib.SDL_JoystickGetGUIDFromString.restype = _Guid
    lib.SDL_GameControllerMappingForGUID.argtypes = [_Guid]
    lib.SDL_GameControllerMappingForGUID.restype = ctypes.c_void_p
    lib.SDL_free.argtypes = [ctypes.c_void_p]
    raw = lib.SDL_GameControllerMappingForGUID(lib.SDL_JoystickGetGUIDFromString(guid.encode()))
    assert raw, f"SDL {pygame.get_sdl_version()} has no database entry for {guid}"
    try:
        entry = ctypes.string_at(raw).decode()
    finally:
        lib.SDL_free(raw)
    axes: dict[str, int] = {}
    buttons: dict[str, int] = {}
    hats = set()
    for binding in entry.split(",")[2:]:  # after the GUID and the pad's name
        if not binding or binding.startswith("platform:"):
            continue
        control, source = binding.split(":")
        kind, index = source[0], source[1:]
        if kind == "a":
            axes[control] = int(index)  # a half axis (+a, -a) or an inverted one fails here
        elif kind == "b":
            buttons[control] = int(index)
        else:
            assert kind == "h" and control.startswith("dp"), binding
            hats.add(int(index.split(".")[0]))
    assert len(hats) <= 1, entry
    return GamepadProfile(
        name="sdl-database", axes=axes, buttons=buttons, hat=hats.pop() if hats else None
    )


#: The pads the built-in profiles are for, as the Linux drivers name them and as SDL's game
#: controller database knows them (bus 03 USB, vendor 046d Logitech, product, version).
PADS = [
    pytest.param(
        "f310_xinput", "Logitech Gamepad F310", "030000006d0400001dc2000014400000", id="f310-x"
    ),
    pytest.param(
        "f710_xinput", "Logitech Gamepad F710", "030000006d0400001fc2000005030000", id="f710-x"
    ),
    pytest.param(
        "f310_dinput",
        "Logitech Logitech Dual Action",
        "030000006d04000016c2000010010000",
        id="f310-d",
    ),
]


@pytest.mark.parametrize(("profile_name", "pad_name", "guid"), PADS)
def test_each_builtin_profile_reads_its_pad_where_sdls_database_puts_every_control(
    profile_name: str, pad_name: str, guid: str
) -> None:
    layout = sdl_database_layout(guid)
    dpad = ("dpup", "dpdown", "dpleft", "dpright") if layout.hat is not None else ()
    readable = (*STANDARD_BUTTONS, "lefttrigger", "righttrigger")
    with VirtualPad(layout, name=pad_name) as pad:  # a raw joystick wired as the real pad is
        backend = open_backend(pad.device_index, None)
        try:
            # The pad's name picks the profile a user would name in GamepadConfig(profile=...).
            assert backend.profile is GamepadConfig(profile=profile_name).profile
            pygame.event.get()  # drop the device-added events
            for button in (*layout.buttons, *dpad):
                pad.press(button)
                updates = [u for e in pygame.event.get() for u in backend.translate(e)]
                assert {b for b in readable if backend.read_button(b)} == {button}
                assert ("button", button, 1.0) in updates
                pad.release(button)
            pygame.event.get()
            for axis in layout.axes:
                before = {a: backend.read_axis(a) for a in layout.axes}
                pad.set_axis(axis, 0.5)
                updates = [u for e in pygame.event.get() for u in backend.translate(e)]
                after = {a: backend.read_axis(a) for a in layout.axes}
                assert after[axis] == pytest.approx(0.5, abs=1e-4)
                assert {a for a in layout.axes if after[a] != before[a]} == {axis}
                moved = {name: value for kind, name, value in updates if kind == "axis"}
                assert moved.keys() == {axis} and moved[axis] == pytest.approx(0.5, abs=1e-4)
                pad.set_axis(axis, before[axis])
                pygame.event.get()  # SDL takes the pad's new state in as events are pumped
        finally:
            backend.close()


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


#: A pad nobody described, laid out as most cheap USB pads are: the sticks on the first four
#: axes and no analog triggers (fewer axes than the generic layout reads), the buttons in
#: XInput's order, the d-pad on a hat.
UNKNOWN_PAD = GamepadProfile(
    name="acme",
    axes={"leftx": 0, "lefty": 1, "rightx": 2, "righty": 3},
    buttons={
        "a": 0,
        "b": 1,
        "x": 2,
        "y": 3,
        "leftshoulder": 4,
        "rightshoulder": 5,
        "back": 6,
        "start": 7,
    },
    hat=0,
)

#: What robosuite's Device reads of an env: its robots' arms (the pad needs no simulator).
ONE_ARM = SimpleNamespace(robots=[SimpleNamespace(arms=["right"])])


def test_a_pad_no_profile_describes_falls_back_to_one_that_still_drives_the_arm() -> None:
    with VirtualPad(UNKNOWN_PAD, name="Acme Pad") as pad:
        gamepad = Gamepad(ONE_ARM)
        gamepad.start_control()
        assert gamepad.backend == "joystick" and gamepad.profile is GENERIC
        pad.set_stick("left", 0.0, 1.0)  # up: -x, away
        pad.set_stick("right", 0.0, 1.0)  # up: +z
        gamepad.poll()
        np.testing.assert_allclose(gamepad.state.translation, [-1.0, 0.0, 1.0], atol=1e-4)
        pad.press("leftshoulder")  # LB: the left stick turns
        pad.set_stick("left", 1.0, 0.0)
        gamepad.poll()
        np.testing.assert_allclose(gamepad.state.translation, np.zeros(3), atol=1e-9)
        np.testing.assert_allclose(gamepad.state.rotation, [1.0, 0.0, 0.0], atol=1e-4)
        pad.press("x")
        gamepad.poll()
        assert gamepad.state.gripper == 1.0  # X closes the gripper
        pad.press("start")
        gamepad.poll()
        assert gamepad.reset_requested
        gamepad.close()
