"""An SDL virtual joystick: drive the real SDL/pygame input path without hardware.

SDL (>= 2.24) can attach virtual joysticks that the rest of SDL, and so pygame, treats as
plugged-in pads: they appear in the device list, send ``JOYDEVICEADDED`` and axis/button
events, and vanish with ``JOYDEVICEREMOVED`` when detached. This module reaches those
functions through ctypes on the SDL library bundled with pygame.

Two kinds of pad:

* ``VirtualPad()``: an SDL *game controller* (``SDL_JOYSTICK_TYPE_GAMECONTROLLER``). SDL
  builds a GameController mapping for it by itself (buttons and axes in the order of
  ``SDL_GameControllerButton``/``Axis``), so no ``SDL_GameControllerAddMapping`` is needed
  and the gamepad takes the GameController path.
* ``VirtualPad(profile="f310_xinput")``: a plain joystick (``SDL_JOYSTICK_TYPE_UNKNOWN``)
  whose raw axes, buttons and hat are laid out as the profile says and whose name selects
  the profile, so the gamepad takes the raw-joystick path.
"""

from __future__ import annotations

import ctypes
import logging
from types import TracebackType
from typing import Literal

import pygame

from robosuite_sa.checks import check_number
from robosuite_sa.devices import _sdl
from robosuite_sa.devices.profiles import (
    STANDARD_AXES,
    STANDARD_BUTTONS,
    GamepadProfile,
    get_profile,
)
from robosuite_sa.errors import InvalidInput, RobosuiteSAError, unknown_name

__all__ = ["VirtualPad", "VirtualPadError"]

_LOG = logging.getLogger(__name__)

_TYPE_UNKNOWN = 0
_TYPE_GAMECONTROLLER = 1
_HAT_BITS = {"dpup": 0x01, "dpright": 0x02, "dpdown": 0x04, "dpleft": 0x08}
_STICKS = {"left": ("leftx", "lefty"), "right": ("rightx", "righty")}
_TRIGGERS = {"left": "lefttrigger", "right": "righttrigger"}


class VirtualPadError(RobosuiteSAError, RuntimeError):
    """SDL refused to attach the virtual pad, or the pad is no longer attached."""


def _to_int16(value: float) -> int:
    return max(-32768, min(32767, round(value * 32767.0)))


class VirtualPad:
    """A virtual pad attached to SDL; usable as a context manager (detaches on exit).

    Stick values are given as a person reads them: ``x`` right-positive and ``y``
    *up*-positive, each in [-1, 1]. (SDL itself reports up as negative; the pad converts.)

    Args:
        profile: ``None`` for an SDL game controller; a built-in profile name or a
            :class:`GamepadProfile` for a raw joystick with that layout.
        name: SDL's name for the pad; defaults to "Virtual Controller" or to the profile's
            first ``match`` pattern (so that the gamepad picks the profile by name).
        rumble: Whether the pad accepts rumble; accepted requests are recorded in
            :attr:`rumble_requests`.

    Raises:
        VirtualPadError: if SDL refuses to attach the pad.
    """

    def __init__(
        self,
        profile: str | GamepadProfile | None = None,
        *,
        name: str | None = None,
        rumble: bool = False,
    ) -> None:
        self._lib = _sdl.sdl_library()
        pygame.joystick.init()  # the joystick subsystem must be up to attach a device
        self.profile: GamepadProfile | None = (
            get_profile(profile) if isinstance(profile, str) else profile
        )
        if self.profile is None:
            counts = (len(STANDARD_AXES), len(STANDARD_BUTTONS), 0)
            joystick_type = _TYPE_GAMECONTROLLER
            default_name = "Virtual Controller"
        else:
            counts = (self.profile.num_axes, self.profile.num_buttons, self.profile.num_hats)
            joystick_type = _TYPE_UNKNOWN
            default_name = self.profile.match[0] if self.profile.match else "Virtual Joystick"
        self.name = name if name is not None else default_name
        self.rumble_requests: list[tuple[int, int]] = []
        self._buttons: dict[str, bool] = {}
        self._hat = 0

        # Keep the callback and name alive as long as SDL may call or read them.
        self._rumble_callback = _sdl.RumbleCallback(self._on_rumble)
        self._name_bytes = self.name.encode()
        desc = _sdl.VirtualJoystickDesc()
        desc.version = _sdl.SDL_VIRTUAL_JOYSTICK_DESC_VERSION
        desc.type = joystick_type
        desc.naxes, desc.nbuttons, desc.nhats = counts
        if self.profile is None:
            desc.button_mask = (1 << len(STANDARD_BUTTONS)) - 1
            desc.axis_mask = (1 << len(STANDARD_AXES)) - 1
        desc.name = self._name_bytes
        if rumble:
            desc.Rumble = self._rumble_callback
        self._desc = desc

        device_index = self._lib.SDL_JoystickAttachVirtualEx(ctypes.byref(desc))
        if device_index < 0:
            raise VirtualPadError(f"SDL_JoystickAttachVirtualEx failed: {_sdl.last_error()}")
        self.instance_id: int = self._lib.SDL_JoystickGetDeviceInstanceID(device_index)
        self._handle = self._lib.SDL_JoystickOpen(device_index)
        if not self._handle:
            self._lib.SDL_JoystickDetachVirtual(device_index)
            raise VirtualPadError(
                f"SDL_JoystickOpen on the virtual pad failed: {_sdl.last_error()}"
            )
        for trigger in _TRIGGERS.values():
            if self._has_axis(trigger):
                self._write_axis(trigger, -1.0)  # triggers rest at the bottom of their range
        _LOG.debug("attached virtual pad %r (instance %d)", self.name, self.instance_id)

    # ----------------------------------------------------------------- state
    @property
    def attached(self) -> bool:
        """Whether SDL still has this pad (false after :meth:`detach` or ``pygame.quit()``)."""
        if self._handle is None or not self._lib.SDL_WasInit(_sdl.SDL_INIT_JOYSTICK):
            return False
        return self._lib.SDL_JoystickFromInstanceID(self.instance_id) == self._handle

    @property
    def device_index(self) -> int | None:
        """SDL's current device index of the pad, ``None`` when it is not attached."""
        if not self.attached:
            return None
        for index in range(self._lib.SDL_NumJoysticks()):
            if self._lib.SDL_JoystickGetDeviceInstanceID(index) == self.instance_id:
                return index
        return None

    # ----------------------------------------------------------------- controls
    def set_stick(self, stick: Literal["left", "right"], x: float, y: float) -> None:
        """Deflect a stick: ``x`` right-positive, ``y`` up-positive, each in [-1, 1]."""
        if stick not in _STICKS:
            raise unknown_name("stick", stick, tuple(_STICKS))
        x_axis, y_axis = _STICKS[stick]
        self.set_axis(x_axis, check_number("x", x, -1.0, 1.0, error=InvalidInput))
        self.set_axis(y_axis, -check_number("y", y, -1.0, 1.0, error=InvalidInput))

    def set_trigger(self, trigger: Literal["left", "right"], value: float) -> None:
        """Pull a trigger, ``value`` in [0, 1] (a digital trigger counts as pressed above 0.5)."""
        if trigger not in _TRIGGERS:
            raise unknown_name("trigger", trigger, tuple(_TRIGGERS))
        name = _TRIGGERS[trigger]
        value = check_number("value", value, 0.0, 1.0, error=InvalidInput)
        if self.profile is not None and name not in self.profile.axes:
            if name in self.profile.buttons:
                self.set_button(name, value > 0.5)
            return
        self.set_axis(name, 2.0 * value - 1.0)

    def set_axis(self, axis: str, value: float) -> None:
        """Set a standard axis to ``value`` in [-1, 1], in SDL's convention (down positive)."""
        if axis not in STANDARD_AXES:
            raise unknown_name("axis", axis, STANDARD_AXES)
        value = check_number("value", value, -1.0, 1.0, error=InvalidInput)
        if not self._has_axis(axis):
            return
        if self.profile is not None and axis in self.profile.inverted_axes:
            value = -value
        self._write_axis(axis, value)

    def press(self, button: str) -> None:
        """Hold a standard button down (``"a"``, ``"x"``, ``"leftshoulder"``, ``"dpup"``...)."""
        self.set_button(button, True)

    def release(self, button: str) -> None:
        """Let a standard button go."""
        self.set_button(button, False)

    def set_button(self, button: str, pressed: bool) -> None:
        """Set a standard button's state."""
        allowed = (*STANDARD_BUTTONS, "lefttrigger", "righttrigger")
        if button not in allowed:
            raise unknown_name("button", button, allowed)
        self._require_attached()
        if self.profile is not None and self.profile.hat is not None and button in _HAT_BITS:
            bit = _HAT_BITS[button]
            self._hat = self._hat | bit if pressed else self._hat & ~bit
            self._lib.SDL_JoystickSetVirtualHat(self._handle, self.profile.hat, self._hat)
            return
        index = self._button_index(button)
        if index is not None:
            self._lib.SDL_JoystickSetVirtualButton(self._handle, index, int(pressed))

    def set_hat(self, x: int, y: int) -> None:
        """Set the d-pad: ``x`` and ``y`` each in {-1, 0, 1}, right and up positive."""
        if x not in (-1, 0, 1) or y not in (-1, 0, 1):
            raise InvalidInput(f"`x` and `y` must each be -1, 0 or 1, got {(x, y)!r}")
        self.set_button("dpright", x > 0)
        self.set_button("dpleft", x < 0)
        self.set_button("dpup", y > 0)
        self.set_button("dpdown", y < 0)

    def center(self) -> None:
        """Release every control: sticks centred, triggers up, buttons and d-pad released."""
        for stick in _STICKS:
            self.set_stick(stick, 0.0, 0.0)  # type: ignore[arg-type]
        for trigger in _TRIGGERS:
            self.set_trigger(trigger, 0.0)  # type: ignore[arg-type]
        for button in STANDARD_BUTTONS:
            self.release(button)

    def detach(self) -> None:
        """Unplug the pad (idempotent; safe after ``pygame.quit()``)."""
        handle, self._handle = self._handle, None
        if handle is None or not self._lib.SDL_WasInit(_sdl.SDL_INIT_JOYSTICK):
            return
        if self._lib.SDL_JoystickFromInstanceID(self.instance_id) != handle:
            return
        index = None
        for i in range(self._lib.SDL_NumJoysticks()):
            if self._lib.SDL_JoystickGetDeviceInstanceID(i) == self.instance_id:
                index = i
        self._lib.SDL_JoystickClose(handle)
        if index is not None and self._lib.SDL_JoystickDetachVirtual(index) < 0:
            _LOG.warning("SDL_JoystickDetachVirtual failed: %s", _sdl.last_error())

    def __enter__(self) -> VirtualPad:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        traceback: TracebackType | None,
    ) -> None:
        self.detach()

    def __repr__(self) -> str:
        layout = "game controller" if self.profile is None else f"profile {self.profile.name!r}"
        return f"VirtualPad({self.name!r}, {layout}, attached={self.attached})"

    # ----------------------------------------------------------------- internals
    def _on_rumble(self, _userdata: int | None, low: int, high: int) -> int:
        self.rumble_requests.append((int(low), int(high)))
        return 0

    def _require_attached(self) -> None:
        if not self.attached:
            raise VirtualPadError(f"virtual pad {self.name!r} is not attached")

    def _has_axis(self, axis: str) -> bool:
        return self.profile is None or axis in self.profile.axes

    def _axis_index(self, axis: str) -> int:
        if self.profile is None:
            return STANDARD_AXES.index(axis)
        return self.profile.axes[axis]

    def _button_index(self, button: str) -> int | None:
        if self.profile is None:
            return STANDARD_BUTTONS.index(button) if button in STANDARD_BUTTONS else None
        return self.profile.buttons.get(button)

    def _write_axis(self, axis: str, value: float) -> None:
        self._require_attached()
        self._lib.SDL_JoystickSetVirtualAxis(self._handle, self._axis_index(axis), _to_int16(value))
