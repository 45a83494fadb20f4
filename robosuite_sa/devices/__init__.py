"""Gamepad teleoperation for robosuite, and an SDL virtual pad for tests and demos.

Importing this package needs no display: without ``DISPLAY``/``WAYLAND_DISPLAY`` it sets
``PYNPUT_BACKEND=dummy`` (robosuite's device package imports pynput) and
``SDL_VIDEODRIVER=dummy`` (pygame's event queue needs a video driver) as defaults, and keeps
robosuite's printed notice about the missing ``hid`` module out of stdout.

The pure parts (stick maths, config, profiles, rumble rule) load with the package; the names
that need pygame or robosuite (``Gamepad``, ``GamepadNotFound``, ``VirtualPad``,
``VirtualPadError``, ``KeyboardInput``, ``device_action_vector``) load on first use, so that
``robosuite_sa.devices.sticks`` can be imported (by the simulated operators) without pygame.
"""

import importlib
from typing import TYPE_CHECKING, Any

from robosuite_sa.devices import _sdl

_sdl.prepare_headless_environment()

from robosuite_sa.devices.gamepad_config import OUTPUT_AXES, GamepadConfig  # noqa: E402
from robosuite_sa.devices.profile_files import load_profile, profile_from_mapping  # noqa: E402
from robosuite_sa.devices.profiles import (  # noqa: E402
    BUILTIN_PROFILES,
    PROFILE_NAMES,
    GamepadProfile,
    get_profile,
)
from robosuite_sa.devices.sticks import GamepadState, map_sticks, radial_deadzone  # noqa: E402

if TYPE_CHECKING:
    from robosuite_sa.devices.gamepad import Gamepad, GamepadNotFound
    from robosuite_sa.devices.keyboard import KeyboardInput, device_action_vector
    from robosuite_sa.devices.virtual import VirtualPad, VirtualPadError

# Public name -> module that defines it, imported on first access (PEP 562).
_LAZY = {
    "Gamepad": "robosuite_sa.devices.gamepad",
    "GamepadNotFound": "robosuite_sa.devices.gamepad",
    "KeyboardInput": "robosuite_sa.devices.keyboard",
    "device_action_vector": "robosuite_sa.devices.keyboard",
    "VirtualPad": "robosuite_sa.devices.virtual",
    "VirtualPadError": "robosuite_sa.devices.virtual",
}

__all__ = [
    "BUILTIN_PROFILES",
    "OUTPUT_AXES",
    "PROFILE_NAMES",
    "Gamepad",
    "GamepadConfig",
    "GamepadNotFound",
    "GamepadProfile",
    "GamepadState",
    "KeyboardInput",
    "VirtualPad",
    "VirtualPadError",
    "device_action_vector",
    "get_profile",
    "load_profile",
    "map_sticks",
    "profile_from_mapping",
    "radial_deadzone",
]


def __getattr__(name: str) -> Any:
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value  # later accesses skip this hook
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY))
