"""Gamepad teleoperation for robosuite, and an SDL virtual pad for tests and demos.

Importing this package needs no display: without ``DISPLAY``/``WAYLAND_DISPLAY`` it sets
``PYNPUT_BACKEND=dummy`` (robosuite's device package imports pynput) and
``SDL_VIDEODRIVER=dummy`` (pygame's event queue needs a video driver) as defaults, and keeps
robosuite's printed notice about the missing ``hid`` module out of stdout.
"""

from robosuite_sa.devices import _sdl

_sdl.prepare_headless_environment()

from robosuite_sa.devices.config import OUTPUT_AXES, GamepadConfig  # noqa: E402
from robosuite_sa.devices.gamepad import (  # noqa: E402
    Gamepad,
    GamepadNotFound,
    GamepadState,
    map_sticks,
    radial_deadzone,
)
from robosuite_sa.devices.keyboard import KeyboardInput, device_action_vector  # noqa: E402
from robosuite_sa.devices.profiles import (  # noqa: E402
    BUILTIN_PROFILES,
    PROFILE_NAMES,
    GamepadProfile,
    get_profile,
    load_profile,
    profile_from_mapping,
)
from robosuite_sa.devices.virtual import VirtualPad, VirtualPadError  # noqa: E402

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
