"""The two ways of reading a pad through SDL, and SDL's process-wide lifecycle.

* :class:`ControllerBackend`: a pad SDL's GameController API knows (named controls).
* :class:`JoystickBackend`: any other joystick, read through a :class:`GamepadProfile`.

Both turn SDL's state and events into standard control names (``leftx``, ``x``, ``dpup``
...; :mod:`robosuite_sa.devices.profiles`). :func:`start_sdl` starts the subsystems once per
process and hooks ``pygame.quit()`` so that what pygame does not know about (controllers
opened through ctypes, our reference on the GameController subsystem) is released with it.
"""

from __future__ import annotations

import abc
import logging
import weakref
from typing import Literal

from robosuite_sa.devices import _sdl
from robosuite_sa.devices.profiles import (
    STANDARD_AXES,
    STANDARD_BUTTONS,
    GamepadProfile,
    select_profile,
)
from robosuite_sa.errors import RobosuiteSAError

_sdl.prepare_headless_environment()

import pygame  # noqa: E402  (after the SDL environment defaults above)

__all__ = [
    "EVENT_TYPES",
    "REMOVED_EVENTS",
    "ControllerBackend",
    "GamepadNotFound",
    "JoystickBackend",
    "PadBackend",
    "Update",
    "describe_joysticks",
    "open_backend",
    "start_sdl",
]

_LOG = logging.getLogger(__name__)

_AXIS_MAX = 32767.0
_JOYSTICK_STATE_SCALE = 32768.0 / 32767.0
_HAT_BUTTONS = ("dpup", "dpdown", "dpleft", "dpright")

EVENT_TYPES: tuple[int, ...] = (
    pygame.JOYAXISMOTION,
    pygame.JOYBUTTONDOWN,
    pygame.JOYBUTTONUP,
    pygame.JOYHATMOTION,
    pygame.JOYDEVICEADDED,
    pygame.JOYDEVICEREMOVED,
    pygame.CONTROLLERAXISMOTION,
    pygame.CONTROLLERBUTTONDOWN,
    pygame.CONTROLLERBUTTONUP,
    pygame.CONTROLLERDEVICEADDED,
    pygame.CONTROLLERDEVICEREMOVED,
)
"""The pygame event types a pad sends (the gamepad pumps only these)."""

REMOVED_EVENTS: tuple[int, ...] = (pygame.JOYDEVICEREMOVED, pygame.CONTROLLERDEVICEREMOVED)

Update = tuple[Literal["axis", "button"], str, float]
"""``(kind, standard control name, value)``: an axis value in [-1, 1] or a button 0/1."""


class GamepadNotFound(RobosuiteSAError, RuntimeError):
    """No pad at the requested SDL device index; the message lists what SDL sees."""


class PadBackend(abc.ABC):
    """One opened pad, read through SDL in standard control names.

    Attributes:
        backend: ``"controller"`` (GameController API) or ``"joystick"`` (raw + profile).
        instance_id: SDL's instance id of the pad (events carry it).
        name: SDL's name of the pad.
        profile: The raw-joystick profile in use (``None`` on the GameController path).
    """

    backend: Literal["controller", "joystick"]
    instance_id: int
    name: str
    profile: GamepadProfile | None = None

    @abc.abstractmethod
    def attached(self) -> bool:
        """Whether the pad is still plugged in."""

    @abc.abstractmethod
    def read_axis(self, name: str) -> float:
        """Standard axis in [-1, 1], SDL's convention (right and down positive)."""

    @abc.abstractmethod
    def read_button(self, name: str) -> bool:
        """Whether the standard button is held now."""

    @abc.abstractmethod
    def translate(self, event: pygame.event.Event) -> list[Update]:
        """Turn one pygame event of this pad into updates (none for other pads' events)."""

    @abc.abstractmethod
    def rumble(self, low: float, high: float, duration_ms: int) -> bool:
        """Pulse the motors (intensities in [0, 1]); whether the pad accepted it."""

    @abc.abstractmethod
    def close(self) -> None:
        """Release the pad; safe after ``pygame.quit()``."""


class ControllerBackend(PadBackend):
    """A pad SDL's GameController API knows, read through SDL directly (ctypes).

    pygame's own ``pygame._sdl2.controller`` is experimental and keeps stale handles across
    ``pygame.quit()``, which made re-opened pads read as detached; SDL's C API has no such
    problem.
    """

    backend = "controller"

    def __init__(self, index: int) -> None:
        self._lib = _sdl.sdl_library()
        handle = self._lib.SDL_GameControllerOpen(index)
        if not handle:
            raise pygame.error(f"SDL_GameControllerOpen({index}): {_sdl.last_error()}")
        self._handle: int | None = handle
        self.instance_id = self._lib.SDL_JoystickInstanceID(
            self._lib.SDL_GameControllerGetJoystick(handle)
        )
        raw_name = self._lib.SDL_GameControllerName(handle)
        self.name = raw_name.decode(errors="replace") if raw_name else f"controller {index}"
        # Opening it through pygame too registers the pad in pygame's joystick map; without
        # that, pygame's event.get() fails on the removal of a pad attached before
        # pygame.display.init() (KeyError inside pygame, raised as SystemError).
        self._joystick = pygame.joystick.Joystick(index)
        _OPEN_CONTROLLERS.add(self)

    def attached(self) -> bool:
        return self._handle is not None and bool(
            self._lib.SDL_GameControllerGetAttached(self._handle)
        )

    def read_axis(self, name: str) -> float:
        if self._handle is None:
            return 0.0
        raw = self._lib.SDL_GameControllerGetAxis(self._handle, STANDARD_AXES.index(name))
        return max(-1.0, raw / _AXIS_MAX)

    def read_button(self, name: str) -> bool:
        if self._handle is None:
            return False
        return bool(
            self._lib.SDL_GameControllerGetButton(self._handle, STANDARD_BUTTONS.index(name))
        )

    def translate(self, event: pygame.event.Event) -> list[Update]:
        if getattr(event, "instance_id", None) != self.instance_id:
            return []
        if event.type == pygame.CONTROLLERAXISMOTION and event.axis < len(STANDARD_AXES):
            return [("axis", STANDARD_AXES[event.axis], max(-1.0, event.value / _AXIS_MAX))]
        if event.type in (pygame.CONTROLLERBUTTONDOWN, pygame.CONTROLLERBUTTONUP):
            if event.button < len(STANDARD_BUTTONS):
                down = float(event.type == pygame.CONTROLLERBUTTONDOWN)
                return [("button", STANDARD_BUTTONS[event.button], down)]
        return []  # the JOY* events SDL also sends for this pad carry the same input

    def rumble(self, low: float, high: float, duration_ms: int) -> bool:
        if self._handle is None:
            return False
        low16, high16 = round(low * 0xFFFF), round(high * 0xFFFF)
        return self._lib.SDL_GameControllerRumble(self._handle, low16, high16, duration_ms) == 0

    def close(self) -> None:
        handle, self._handle = self._handle, None
        _OPEN_CONTROLLERS.discard(self)
        if handle is not None and self._lib.SDL_WasInit(_sdl.SDL_INIT_GAMECONTROLLER):
            self._lib.SDL_GameControllerClose(handle)
        _quit_joystick(self._joystick, self.name)


class JoystickBackend(PadBackend):
    """A raw SDL joystick read through a profile (the one given, else the one its name picks)."""

    backend = "joystick"

    def __init__(self, index: int, profile: GamepadProfile | None) -> None:
        self.joystick = pygame.joystick.Joystick(index)
        self.instance_id = self.joystick.get_instance_id()
        self.name = self.joystick.get_name()
        self._profile = profile or select_profile(self.name, self.joystick.get_numaxes())
        self.profile = self._profile
        self._axis_names = {i: n for n, i in self._profile.axes.items()}
        self._button_names = {i: n for n, i in self._profile.buttons.items()}
        self._check_profile_fits()

    def _check_profile_fits(self) -> None:
        counts = (
            self.joystick.get_numaxes(),
            self.joystick.get_numbuttons(),
            self.joystick.get_numhats(),
        )
        p = self._profile
        needed = (p.num_axes, p.num_buttons, p.num_hats)
        if any(have < need for have, need in zip(counts, needed, strict=True)):
            _LOG.warning(
                "pad %r has %d axes, %d buttons, %d hats; profile %r expects %d, %d, %d "
                "(missing controls read as released)",
                self.name,
                *counts,
                p.name,
                *needed,
            )

    def attached(self) -> bool:
        return bool(self.joystick.get_init()) and self.instance_id in _attached_instance_ids()

    def _signed(self, name: str, value: float) -> float:
        return -value if name in self._profile.inverted_axes else value

    def read_axis(self, name: str) -> float:
        index = self._profile.axes.get(name)
        if index is None or index >= self.joystick.get_numaxes():
            return 0.0
        # pygame divides joystick state by 32768 but axis events by 32767; use 32767 for both.
        value = min(1.0, max(-1.0, self.joystick.get_axis(index) * _JOYSTICK_STATE_SCALE))
        return self._signed(name, value)

    def read_button(self, name: str) -> bool:
        hat = self._profile.hat
        if name in _HAT_BUTTONS and hat is not None:
            if hat >= self.joystick.get_numhats():
                return False
            return _hat_pressed(name, self.joystick.get_hat(hat))
        index = self._profile.buttons.get(name)
        if index is None or index >= self.joystick.get_numbuttons():
            return False
        return bool(self.joystick.get_button(index))

    def translate(self, event: pygame.event.Event) -> list[Update]:
        if getattr(event, "instance_id", None) != self.instance_id:
            return []
        if event.type == pygame.JOYAXISMOTION and event.axis in self._axis_names:
            name = self._axis_names[event.axis]
            return [("axis", name, self._signed(name, min(1.0, max(-1.0, event.value))))]
        if event.type in (pygame.JOYBUTTONDOWN, pygame.JOYBUTTONUP):
            if event.button in self._button_names:
                down = float(event.type == pygame.JOYBUTTONDOWN)
                return [("button", self._button_names[event.button], down)]
            return []
        if event.type == pygame.JOYHATMOTION and event.hat == self._profile.hat:
            return [("button", b, float(_hat_pressed(b, event.value))) for b in _HAT_BUTTONS]
        return []

    def rumble(self, low: float, high: float, duration_ms: int) -> bool:
        if not self._profile.rumble:
            return False
        return bool(self.joystick.rumble(low, high, duration_ms))

    def close(self) -> None:
        _quit_joystick(self.joystick, self.name)


def open_backend(index: int, profile: GamepadProfile | None) -> PadBackend:
    """Open the pad at SDL device ``index``: the GameController API if SDL knows the pad and
    no profile is forced, else the raw joystick through ``profile`` (or the one its name picks).

    Raises:
        pygame.error: if SDL cannot open the pad.
    """
    if profile is None and _sdl.sdl_library().SDL_IsGameController(index):
        return ControllerBackend(index)
    return JoystickBackend(index, profile)


def _quit_joystick(joystick: pygame.joystick.JoystickType, name: str) -> None:
    try:
        joystick.quit()
    except pygame.error as exc:  # subsystem already shut down (pygame.quit())
        _LOG.debug("closing pad %r: %s", name, exc)


def _hat_pressed(button: str, value: tuple[int, int]) -> bool:
    x, y = value
    return {"dpup": y > 0, "dpdown": y < 0, "dpleft": x < 0, "dpright": x > 0}[button]


def _attached_instance_ids() -> set[int]:
    lib = _sdl.sdl_library()
    return {lib.SDL_JoystickGetDeviceInstanceID(i) for i in range(lib.SDL_NumJoysticks())}


def describe_joysticks() -> str:
    """What SDL sees: the joysticks with index, name, GUID and kind, for error messages."""
    count = pygame.joystick.get_count()
    version = ".".join(map(str, pygame.get_sdl_version()))
    if count == 0:
        return (
            f"SDL {version} sees no joysticks (is the pad plugged in and switched on, and can "
            "this user read /dev/input/event*?)"
        )
    lines = [f"SDL {version} sees {count} joystick(s):"]
    for i in range(count):
        kind = "game controller" if _sdl.sdl_library().SDL_IsGameController(i) else "raw joystick"
        joystick = pygame.joystick.Joystick(i)
        lines.append(f"  [{i}] {joystick.get_name()!r} guid={joystick.get_guid()} ({kind})")
    return "\n".join(lines)


# Controllers opened through ctypes, and our references on SDL's GameController subsystem:
# pygame.quit() does not know about either, so a quit hook releases them.
_OPEN_CONTROLLERS: weakref.WeakSet[ControllerBackend] = weakref.WeakSet()
_controller_subsystem_refs = 0


def _release_sdl_on_pygame_quit() -> None:
    global _controller_subsystem_refs
    for source in list(_OPEN_CONTROLLERS):
        source.close()
    lib = _sdl.sdl_library()
    for _ in range(_controller_subsystem_refs):
        lib.SDL_QuitSubSystem(_sdl.SDL_INIT_GAMECONTROLLER)
    _controller_subsystem_refs = 0


def start_sdl() -> None:
    """Start pygame's display (its event queue) and joystick modules and SDL's GameController
    API, once per process or after each ``pygame.quit()``; idempotent.

    Raises:
        GamepadNotFound: if SDL cannot start its GameController API.
    """
    global _controller_subsystem_refs
    if not pygame.display.get_init():
        pygame.display.init()  # pygame's event queue lives in the video subsystem
    pygame.joystick.init()
    if _controller_subsystem_refs == 0:
        lib = _sdl.sdl_library()
        if lib.SDL_InitSubSystem(_sdl.SDL_INIT_GAMECONTROLLER) < 0:
            raise GamepadNotFound(f"SDL cannot start its GameController API: {_sdl.last_error()}")
        _controller_subsystem_refs = 1
        pygame.register_quit(_release_sdl_on_pygame_quit)
    _sdl.allow_background_events()
