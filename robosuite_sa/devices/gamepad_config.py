"""Configuration of the gamepad device."""

from __future__ import annotations

from dataclasses import dataclass, field

from robosuite_sa.checks import check_number
from robosuite_sa.devices.profiles import GamepadProfile, get_profile
from robosuite_sa.devices.sticks import DEFAULT_DEADZONE, OUTPUT_AXES
from robosuite_sa.errors import InvalidConfig, unknown_name

__all__ = ["OUTPUT_AXES", "GamepadConfig"]


@dataclass(frozen=True, kw_only=True)
class GamepadConfig:
    """Settings of :class:`~robosuite_sa.devices.Gamepad`.

    Attributes:
        index: SDL device index of the pad to open (0 is the first pad SDL lists).
        profile: ``None`` to use SDL's GameController API when SDL knows the pad and otherwise
            the built-in profile whose name matches the pad; a built-in profile name
            (``"f310_xinput"``, ``"f710_xinput"``, ``"f310_dinput"``, ``"generic"``) or a
            :class:`GamepadProfile` (e.g. from ``load_profile``) to read the raw joystick
            through that profile.
        deadzone: Radial deadzone of each stick, as a fraction of full deflection, in [0, 1).
            Inside it the stick reads zero; outside, the magnitude is rescaled so the output
            rises continuously from 0 at the deadzone edge to 1 at full deflection.
        pos_sensitivity: Scale of the translation command, in (0, 10]; outputs stay clipped to
            [-1, 1].
        rot_sensitivity: Scale of the rotation command, in (0, 10]; outputs stay clipped.
        invert: Commanded axes whose sign is flipped, a subset of ``x, y, z, roll, pitch, yaw``.
        rumble: Rumble when the most likely goal changes or becomes confident (see
            ``Gamepad.notify_belief``). Off by default; pads without rumble ignore it.
        rumble_threshold: Belief of the most likely goal at which it counts as confident, in
            (0, 1].
        rumble_margin: Lead over the runner-up a goal needs to count as the most likely one, in
            [0, 1); avoids buzzing while two goals are nearly tied.
        rumble_strength: Motor intensity of a pulse, in [0, 1].
        rumble_duration_ms: Length of a pulse in milliseconds, in [1, 5000].
    """

    index: int = 0
    profile: str | GamepadProfile | None = None
    deadzone: float = DEFAULT_DEADZONE
    pos_sensitivity: float = 1.0
    rot_sensitivity: float = 1.0
    invert: frozenset[str] = field(default_factory=frozenset)
    rumble: bool = False
    rumble_threshold: float = 0.8
    rumble_margin: float = 0.05
    rumble_strength: float = 0.7
    rumble_duration_ms: int = 200

    def __post_init__(self) -> None:
        if isinstance(self.index, bool) or not isinstance(self.index, int) or self.index < 0:
            raise InvalidConfig(f"`index` must be a non-negative integer, got {self.index!r}")
        if isinstance(self.profile, str):
            object.__setattr__(self, "profile", get_profile(self.profile))
        elif self.profile is not None and not isinstance(self.profile, GamepadProfile):
            raise InvalidConfig(
                f"`profile` must be None, a profile name or a GamepadProfile, got {self.profile!r}"
            )
        check_number("deadzone", self.deadzone, 0.0, 1.0, lo_open=False)
        if self.deadzone >= 1.0:
            raise InvalidConfig(f"`deadzone` must be in the range [0, 1), got {self.deadzone!r}")
        check_number("pos_sensitivity", self.pos_sensitivity, 0.0, 10.0, lo_open=True)
        check_number("rot_sensitivity", self.rot_sensitivity, 0.0, 10.0, lo_open=True)
        if isinstance(self.invert, str):
            raise InvalidConfig(f"`invert` must be a set of axis names, got {self.invert!r}")
        invert = frozenset(self.invert)
        for axis in sorted(invert):
            if axis not in OUTPUT_AXES:
                raise unknown_name("axis in `invert`", axis, OUTPUT_AXES)
        object.__setattr__(self, "invert", invert)
        if not isinstance(self.rumble, bool):
            raise InvalidConfig(f"`rumble` must be True or False, got {self.rumble!r}")
        check_number("rumble_threshold", self.rumble_threshold, 0.0, 1.0, lo_open=True)
        check_number("rumble_margin", self.rumble_margin, 0.0, 1.0, lo_open=False)
        if self.rumble_margin >= 1.0:
            raise InvalidConfig(
                f"`rumble_margin` must be in the range [0, 1), got {self.rumble_margin!r}"
            )
        check_number("rumble_strength", self.rumble_strength, 0.0, 1.0, lo_open=False)
        duration = self.rumble_duration_ms
        if isinstance(duration, bool) or not isinstance(duration, int) or not 1 <= duration <= 5000:
            raise InvalidConfig(
                f"`rumble_duration_ms` must be an integer in the range [1, 5000], got {duration!r}"
            )
