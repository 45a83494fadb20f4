"""Headless setup and a ctypes handle on the SDL2 library that pygame itself loaded.

pygame does not expose SDL's virtual-joystick or hint functions, so this module opens the very
same shared library through ctypes. The dynamic loader returns the already-loaded instance for
the same file, so joysticks attached here are the ones pygame sees.
"""

from __future__ import annotations

import contextlib
import ctypes
import ctypes.util
import functools
import glob
import io
import logging
import os
import sys
from pathlib import Path

from robosuite_sa.checks import has_display

__all__ = [
    "SDL_INIT_GAMECONTROLLER",
    "SDL_INIT_JOYSTICK",
    "VirtualJoystickDesc",
    "allow_background_events",
    "import_robosuite_devices_quietly",
    "last_error",
    "prepare_headless_environment",
    "sdl_library",
]

_LOG = logging.getLogger(__name__)

SDL_INIT_JOYSTICK = 0x00000200
SDL_INIT_GAMECONTROLLER = 0x00002000
SDL_VIRTUAL_JOYSTICK_DESC_VERSION = 1

RumbleCallback = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.c_void_p, ctypes.c_uint16, ctypes.c_uint16)
_VoidCallback = ctypes.CFUNCTYPE(None, ctypes.c_void_p)
_PlayerIndexCallback = ctypes.CFUNCTYPE(None, ctypes.c_void_p, ctypes.c_int)
_LedCallback = ctypes.CFUNCTYPE(
    ctypes.c_int, ctypes.c_void_p, ctypes.c_uint8, ctypes.c_uint8, ctypes.c_uint8
)
_EffectCallback = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.c_void_p, ctypes.c_void_p, ctypes.c_int)


class VirtualJoystickDesc(ctypes.Structure):
    """``SDL_VirtualJoystickDesc`` as declared in SDL 2.24-2.30 (version 1 of the struct)."""

    _fields_ = (
        ("version", ctypes.c_uint16),
        ("type", ctypes.c_uint16),
        ("naxes", ctypes.c_uint16),
        ("nbuttons", ctypes.c_uint16),
        ("nhats", ctypes.c_uint16),
        ("vendor_id", ctypes.c_uint16),
        ("product_id", ctypes.c_uint16),
        ("padding", ctypes.c_uint16),
        ("button_mask", ctypes.c_uint32),
        ("axis_mask", ctypes.c_uint32),
        ("name", ctypes.c_char_p),
        ("userdata", ctypes.c_void_p),
        ("Update", _VoidCallback),
        ("SetPlayerIndex", _PlayerIndexCallback),
        ("Rumble", RumbleCallback),
        ("RumbleTriggers", RumbleCallback),
        ("SetLED", _LedCallback),
        ("SendEffect", _EffectCallback),
    )


def prepare_headless_environment() -> None:
    """Set environment defaults that let robosuite's devices and pygame load without a display.

    Only defaults are set (``os.environ.setdefault``), and only where they cannot break a
    desktop session: without ``DISPLAY``/``WAYLAND_DISPLAY`` on Linux there is no window to
    open anyway.
    """
    os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
    # SDL drops joystick updates while it has windows none of which has focus; the operator
    # looks at robosuite's viewer (not an SDL window), so background events must be allowed.
    os.environ.setdefault("SDL_JOYSTICK_ALLOW_BACKGROUND_EVENTS", "1")
    if sys.platform.startswith("linux") and not has_display():
        # robosuite.devices imports pynput, whose X backend fails to import without X.
        os.environ.setdefault("PYNPUT_BACKEND", "dummy")
        # pygame's event queue needs the video subsystem; SDL's dummy driver needs no display.
        os.environ.setdefault("SDL_VIDEODRIVER", "dummy")


def import_robosuite_devices_quietly() -> type:
    """Import ``robosuite.devices.Device`` without robosuite's stdout noise about ``hid``.

    ``robosuite/devices/__init__.py`` prints two paragraphs when the optional ``hid`` module
    (SpaceMouse, DualSense) is missing; the text is kept at debug level instead.

    Returns:
        robosuite's ``Device`` base class.
    """
    prepare_headless_environment()
    captured = io.StringIO()
    with contextlib.redirect_stdout(captured):
        from robosuite.devices.device import Device
    if captured.getvalue().strip():
        _LOG.debug("robosuite.devices import said: %s", captured.getvalue().strip())
    return Device


def _candidate_paths() -> list[str]:
    import pygame

    package_dir = Path(pygame.__file__).resolve().parent
    patterns = [
        str(package_dir.parent / "pygame.libs" / "libSDL2-2*"),  # manylinux wheels (auditwheel)
        str(package_dir / "libSDL2-2*"),
        str(package_dir / "SDL2.dll"),  # Windows wheels
        str(package_dir / ".dylibs" / "libSDL2*"),  # macOS wheels (delocate)
    ]
    found = [path for pattern in patterns for path in sorted(glob.glob(pattern))]
    system = ctypes.util.find_library("SDL2")
    if system:
        found.append(system)
    return found


def _declare(lib: ctypes.CDLL) -> None:
    c_int, c_void_p = ctypes.c_int, ctypes.c_void_p
    signatures: dict[str, tuple[list[type], type | None]] = {
        "SDL_GetError": ([], ctypes.c_char_p),
        "SDL_SetHint": ([ctypes.c_char_p, ctypes.c_char_p], c_int),
        "SDL_WasInit": ([ctypes.c_uint32], ctypes.c_uint32),
        "SDL_NumJoysticks": ([], c_int),
        "SDL_JoystickAttachVirtual": ([c_int, c_int, c_int, c_int], c_int),
        "SDL_JoystickAttachVirtualEx": ([ctypes.POINTER(VirtualJoystickDesc)], c_int),
        "SDL_JoystickDetachVirtual": ([c_int], c_int),
        "SDL_JoystickGetDeviceInstanceID": ([c_int], ctypes.c_int32),
        "SDL_JoystickOpen": ([c_int], c_void_p),
        "SDL_JoystickClose": ([c_void_p], None),
        "SDL_JoystickFromInstanceID": ([ctypes.c_int32], c_void_p),
        "SDL_JoystickSetVirtualAxis": ([c_void_p, c_int, ctypes.c_int16], c_int),
        "SDL_JoystickSetVirtualButton": ([c_void_p, c_int, ctypes.c_uint8], c_int),
        "SDL_JoystickSetVirtualHat": ([c_void_p, c_int, ctypes.c_uint8], c_int),
        "SDL_InitSubSystem": ([ctypes.c_uint32], c_int),
        "SDL_QuitSubSystem": ([ctypes.c_uint32], None),
        "SDL_JoystickInstanceID": ([c_void_p], ctypes.c_int32),
        "SDL_IsGameController": ([c_int], c_int),
        "SDL_GameControllerOpen": ([c_int], c_void_p),
        "SDL_GameControllerClose": ([c_void_p], None),
        "SDL_GameControllerName": ([c_void_p], ctypes.c_char_p),
        "SDL_GameControllerGetAttached": ([c_void_p], c_int),
        "SDL_GameControllerGetJoystick": ([c_void_p], c_void_p),
        "SDL_GameControllerGetAxis": ([c_void_p, c_int], ctypes.c_int16),
        "SDL_GameControllerGetButton": ([c_void_p, c_int], ctypes.c_uint8),
        "SDL_GameControllerRumble": (
            [c_void_p, ctypes.c_uint16, ctypes.c_uint16, ctypes.c_uint32],
            c_int,
        ),
    }
    for name, (argtypes, restype) in signatures.items():
        function = getattr(lib, name)
        function.argtypes = argtypes
        function.restype = restype


@functools.cache
def sdl_library() -> ctypes.CDLL:
    """Return the SDL2 library pygame uses, with the signatures this package calls declared.

    Raises:
        OSError: if no SDL2 library with the virtual-joystick API (SDL >= 2.24) is found next
            to pygame or on the system.
    """
    errors = []
    for path in _candidate_paths():
        try:
            lib = ctypes.CDLL(path)
            _declare(lib)
        except (OSError, AttributeError) as exc:
            errors.append(f"{path}: {exc}")
            continue
        return lib
    raise OSError(
        "no SDL2 library with SDL_JoystickAttachVirtualEx (SDL >= 2.24) found next to pygame; "
        f"tried: {errors or 'nothing matched'}"
    )


def last_error() -> str:
    """Return SDL's last error message (empty when none)."""
    message = sdl_library().SDL_GetError()
    return message.decode(errors="replace") if message else ""


def allow_background_events() -> None:
    """Tell an already-initialised SDL to keep delivering joystick input without focus."""
    try:
        sdl_library().SDL_SetHint(b"SDL_JOYSTICK_ALLOW_BACKGROUND_EVENTS", b"1")
    except OSError as exc:  # pygame built against an SDL we cannot reach; the env var applies
        _LOG.debug("could not set SDL hint through ctypes: %s", exc)
