"""Raw-joystick profiles: which SDL joystick axis, button and hat is which standard control.

SDL's GameController API already names the controls of pads it knows. For the others the
gamepad reads the raw joystick, and a profile says, in SDL's own standard names (the names of
``SDL_GameControllerButton`` / ``SDL_GameControllerAxis`` and of SDL mapping strings), which raw
index each control has. Axis signs follow SDL: stick right and stick *down* are positive;
``inverted_axes`` lists the axes of a pad that report the opposite sign.

Built-in layouts are those of the Linux drivers (``xpad`` for XInput mode, ``hid-generic`` for
DirectInput mode), taken from SDL's game controller database. Reading a profile from a user's
JSON or TOML file: :mod:`robosuite_sa.devices.profile_files`.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

from robosuite_sa.errors import InvalidConfig, unknown_name

__all__ = [
    "BUILTIN_PROFILES",
    "F310_DINPUT",
    "F310_XINPUT",
    "F710_XINPUT",
    "GENERIC",
    "PROFILE_NAMES",
    "REQUIRED_AXES",
    "REQUIRED_BUTTONS",
    "STANDARD_AXES",
    "STANDARD_BUTTONS",
    "GamepadProfile",
    "check_index",
    "get_profile",
    "select_profile",
]

STANDARD_AXES: tuple[str, ...] = (
    "leftx",
    "lefty",
    "rightx",
    "righty",
    "lefttrigger",
    "righttrigger",
)
"""Axis names in the order of SDL's ``SDL_GameControllerAxis`` enum."""

STANDARD_BUTTONS: tuple[str, ...] = (
    "a",
    "b",
    "x",
    "y",
    "back",
    "guide",
    "start",
    "leftstick",
    "rightstick",
    "leftshoulder",
    "rightshoulder",
    "dpup",
    "dpdown",
    "dpleft",
    "dpright",
)
"""Button names in the order of SDL's ``SDL_GameControllerButton`` enum (first 15 entries)."""

# DirectInput pads report their triggers as buttons.
_PROFILE_BUTTONS: tuple[str, ...] = (*STANDARD_BUTTONS, "lefttrigger", "righttrigger")

REQUIRED_AXES: tuple[str, ...] = ("leftx", "lefty", "rightx", "righty")
"""Axes the default mapping reads: a profile must give all of them."""

REQUIRED_BUTTONS: tuple[str, ...] = ("x", "y", "leftshoulder", "rightshoulder", "back", "start")
"""Buttons the default mapping reads: a profile must give all of them."""

_MAX_INDEX = 255
_SINGULAR = {"axes": "axis", "buttons": "button"}


def check_index(key: str, value: object, where: str) -> int:
    """``value`` if it is a raw control index in [0, 255], else InvalidConfig naming ``key``."""
    # bool is an int subclass; `true` for an index is a typo, not button 1.
    if isinstance(value, bool) or not isinstance(value, int) or not 0 <= value <= _MAX_INDEX:
        raise InvalidConfig(
            f"{where}: `{key}` must be an integer index in [0, {_MAX_INDEX}], got {value!r}"
        )
    return value


def _check_controls(
    kind: str, controls: object, allowed: tuple[str, ...], required: tuple[str, ...], where: str
) -> MappingProxyType[str, int]:
    if not isinstance(controls, Mapping):
        raise InvalidConfig(f"{where}: `{kind}` must be a table of name = index, got {controls!r}")
    checked: dict[str, int] = {}
    for name, index in controls.items():
        if name not in allowed:
            raise InvalidConfig(
                f"{where}: unknown {_SINGULAR[kind]} `{kind}.{name}`; allowed: {', '.join(allowed)}"
            )
        checked[name] = check_index(f"{kind}.{name}", index, where)
    missing = [name for name in required if name not in checked]
    if missing:
        raise InvalidConfig(
            f"{where}: `{kind}` is missing {', '.join(f'`{kind}.{m}`' for m in missing)} "
            f"(required: {', '.join(required)})"
        )
    by_index: dict[int, str] = {}
    for name, index in checked.items():
        if index in by_index:
            raise InvalidConfig(
                f"{where}: `{kind}.{name}` and `{kind}.{by_index[index]}` share index {index}"
            )
        by_index[index] = name
    return MappingProxyType(checked)


@dataclass(frozen=True, kw_only=True)
class GamepadProfile:
    """The raw-joystick layout of one kind of pad.

    Attributes:
        name: Short identifier, e.g. ``"f310_xinput"``.
        match: Case-insensitive substrings of SDL's joystick name that select this profile
            automatically when SDL's GameController API does not know the pad.
        axes: Standard axis name -> raw SDL joystick axis index.
        buttons: Standard button name -> raw SDL joystick button index.
        hat: Raw hat index of the d-pad, or ``None`` when the d-pad (if any) is buttons.
        inverted_axes: Axes that report the opposite sign of SDL's convention (right and down
            positive); their values are negated when read.
        rumble: Whether the pad has rumble motors; rumble is not attempted otherwise.
    """

    name: str
    match: tuple[str, ...] = ()
    axes: Mapping[str, int]
    buttons: Mapping[str, int]
    hat: int | None = 0
    inverted_axes: frozenset[str] = field(default_factory=frozenset)
    rumble: bool = False

    def __post_init__(self) -> None:
        where = f"gamepad profile {self.name!r}"
        if not isinstance(self.name, str) or not self.name.strip():
            raise InvalidConfig(
                f"gamepad profile: `name` must be a non-empty string, got {self.name!r}"
            )
        if isinstance(self.match, str) or not all(isinstance(m, str) and m for m in self.match):
            raise InvalidConfig(f"{where}: `match` must be a list of non-empty strings")
        object.__setattr__(self, "match", tuple(self.match))
        axes = _check_controls("axes", self.axes, STANDARD_AXES, REQUIRED_AXES, where)
        buttons = _check_controls(
            "buttons", self.buttons, _PROFILE_BUTTONS, REQUIRED_BUTTONS, where
        )
        object.__setattr__(self, "axes", axes)
        object.__setattr__(self, "buttons", buttons)
        if self.hat is not None:
            check_index("hat", self.hat, where)
        if isinstance(self.inverted_axes, str):
            raise InvalidConfig(f"{where}: `inverted_axes` must be a list of axis names")
        for axis in self.inverted_axes:
            if not isinstance(axis, str):
                raise InvalidConfig(
                    f"{where}: `inverted_axes` must be axis names (strings), got {axis!r}; "
                    f"allowed: {', '.join(axes)}"
                )
        inverted = frozenset(self.inverted_axes)
        for axis in sorted(inverted):
            if axis not in axes:
                raise InvalidConfig(
                    f"{where}: `inverted_axes` names {axis!r}, which is not in `axes`; "
                    f"allowed: {', '.join(axes)}"
                )
        object.__setattr__(self, "inverted_axes", inverted)
        if not isinstance(self.rumble, bool):
            raise InvalidConfig(f"{where}: `rumble` must be true or false, got {self.rumble!r}")

    @property
    def num_axes(self) -> int:
        """Number of raw axes a pad with this layout has at least."""
        return max(self.axes.values()) + 1

    @property
    def num_buttons(self) -> int:
        """Number of raw buttons a pad with this layout has at least."""
        return max(self.buttons.values()) + 1

    @property
    def num_hats(self) -> int:
        """Number of raw hats a pad with this layout has at least."""
        return 0 if self.hat is None else self.hat + 1

    def matches(self, joystick_name: str) -> bool:
        """Whether SDL's name of a joystick selects this profile."""
        lowered = joystick_name.lower()
        return any(pattern.lower() in lowered for pattern in self.match)


_XPAD_AXES = {"leftx": 0, "lefty": 1, "lefttrigger": 2, "rightx": 3, "righty": 4, "righttrigger": 5}
_STICK_AXES = {"leftx": 0, "lefty": 1, "rightx": 2, "righty": 3}
# Face buttons, shoulders, Back and Start: the order XInput pads report them in.
_XINPUT_BUTTONS = {
    "a": 0,
    "b": 1,
    "x": 2,
    "y": 3,
    "leftshoulder": 4,
    "rightshoulder": 5,
    "back": 6,
    "start": 7,
}
_XPAD_BUTTONS = {**_XINPUT_BUTTONS, "guide": 8, "leftstick": 9, "rightstick": 10}


def _xpad_profile(model: str, *, rumble: bool) -> GamepadProfile:
    """A Logitech pad in XInput mode: the ``xpad`` layout, picked by SDL's name of the pad."""
    return GamepadProfile(
        name=f"{model.lower()}_xinput",
        match=(f"Gamepad {model}",),
        axes=_XPAD_AXES,
        buttons=_XPAD_BUTTONS,
        hat=0,
        rumble=rumble,
    )


F310_XINPUT = _xpad_profile("F310", rumble=False)  # the F310 has no motors
"""Logitech F310, switch on X (XInput, Linux ``xpad``: "Logitech Gamepad F310", 046d:c21d)."""

F710_XINPUT = _xpad_profile("F710", rumble=True)
"""Logitech F710, switch on X (XInput, Linux ``xpad``: "Logitech Gamepad F710", 046d:c21f)."""

F310_DINPUT = GamepadProfile(
    name="f310_dinput",
    match=("Dual Action", "F310 Gamepad (DInput)"),
    axes=_STICK_AXES,
    buttons={
        "x": 0,
        "a": 1,
        "b": 2,
        "y": 3,
        "leftshoulder": 4,
        "rightshoulder": 5,
        "lefttrigger": 6,
        "righttrigger": 7,
        "back": 8,
        "start": 9,
        "leftstick": 10,
        "rightstick": 11,
    },
    hat=0,
    rumble=False,
)
"""Logitech F310, switch on D (DirectInput, "Logitech Dual Action", 046d:c216): digital triggers."""

GENERIC = GamepadProfile(
    name="generic",
    match=(),
    axes={**_STICK_AXES, "lefttrigger": 4, "righttrigger": 5},
    buttons={**_XINPUT_BUTTONS, "leftstick": 8, "rightstick": 9, "guide": 10},
    hat=0,
    rumble=True,
)
"""Fallback for pads nobody described: sticks on axes 0-3, XInput-like button order."""

BUILTIN_PROFILES: Mapping[str, GamepadProfile] = MappingProxyType(
    {p.name: p for p in (F310_XINPUT, F710_XINPUT, F310_DINPUT, GENERIC)}
)
PROFILE_NAMES: tuple[str, ...] = tuple(BUILTIN_PROFILES)


def get_profile(name: str) -> GamepadProfile:
    """Return the built-in profile called ``name``.

    Raises:
        UnknownName: if no built-in profile has that name; the message lists the names.
    """
    try:
        return BUILTIN_PROFILES[name]
    except KeyError:
        raise unknown_name("gamepad profile", name, PROFILE_NAMES) from None


def select_profile(joystick_name: str, num_axes: int) -> GamepadProfile:
    """Pick the built-in profile for a raw joystick SDL's GameController API does not know.

    The first profile whose ``match`` is a substring of the name and whose axes the pad has
    wins; otherwise :data:`GENERIC`.
    """
    for profile in BUILTIN_PROFILES.values():
        if (
            profile.matches(joystick_name)
            and max(profile.axes[a] for a in REQUIRED_AXES) < num_axes
        ):
            return profile
    return GENERIC
