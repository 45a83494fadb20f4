"""A robosuite ``Device`` for SDL game controllers (Logitech F310/F710 and others).

Default mapping (signs in robosuite's base frame, as its Keyboard uses them: ``-x`` is away
from the default front camera, ``+y`` is to its right, ``+z`` is up):

================================  ==========================================================
control                           command
================================  ==========================================================
left stick up / down              ``-x`` / ``+x``
left stick right / left           ``+y`` / ``-y``
right stick up / down             ``+z`` / ``-z``
right stick right / left          ``+yaw`` / ``-yaw``
LB held, left stick right / left  ``+roll`` / ``-roll`` (no translation while LB is held)
LB held, left stick up / down     ``+pitch`` / ``-pitch``
LB held, right stick right / left ``+yaw`` / ``-yaw``
X / Y / RB                        close / open / toggle the gripper
Start                             reset (``input2action`` returns ``None``)
Back                              end the episode ("stop and save"; also returns ``None``)
d-pad right / left                next / previous arm of the active robot
d-pad up / down                   next / previous robot
B                                 toggle mobile-base mode (mobile robots only)
================================  ==========================================================

roll, pitch and yaw are robosuite's raw device rotation (``raw_drotation``), which
``Device.input2action`` turns into the OSC axis-angle command ``(pitch, roll, -yaw)``.
"""

from __future__ import annotations

import logging
import weakref
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from robosuite_sa.devices import _sdl
from robosuite_sa.devices.config import OUTPUT_AXES, GamepadConfig
from robosuite_sa.devices.profiles import (
    STANDARD_AXES,
    STANDARD_BUTTONS,
    GamepadProfile,
    select_profile,
)
from robosuite_sa.errors import InvalidInput, RobosuiteSAError

_sdl.prepare_headless_environment()
Device = _sdl.import_robosuite_devices_quietly()

import pygame  # noqa: E402  (after the SDL environment defaults above)

__all__ = [
    "Gamepad",
    "GamepadNotFound",
    "GamepadState",
    "map_sticks",
    "radial_deadzone",
]

_LOG = logging.getLogger(__name__)

_AXIS_MAX = 32767.0
_JOYSTICK_STATE_SCALE = 32768.0 / 32767.0
_HAT_BUTTONS = ("dpup", "dpdown", "dpleft", "dpright")
# Rotation-matrix step per unit of raw rotation and control step, for the `rotation` entry
# of get_controller_state (kept for the Device contract; input2action does not read it).
_ORIENTATION_STEP_RAD = 0.05
_EVENT_TYPES = (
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
_REMOVED = (pygame.JOYDEVICEREMOVED, pygame.CONTROLLERDEVICEREMOVED)


class GamepadNotFound(RobosuiteSAError, RuntimeError):
    """No pad at the requested SDL device index; the message lists what SDL sees."""


def radial_deadzone(x: float, y: float, deadzone: float) -> tuple[float, float]:
    """Apply a scaled radial deadzone to one stick.

    With ``r = |(x, y)|``: zero if ``r <= deadzone``; otherwise the direction is kept and the
    magnitude becomes ``min(1, (r - deadzone) / (1 - deadzone))``, continuous at the edge and
    reaching 1 at full deflection.

    Args:
        x: Horizontal deflection in [-1, 1].
        y: Vertical deflection in [-1, 1].
        deadzone: Radius of the deadzone, in [0, 1).

    Returns:
        The processed ``(x, y)``, inside the unit disc.
    """
    r = float(np.hypot(x, y))
    if r <= deadzone or r == 0.0:
        return 0.0, 0.0
    scale = min(1.0, (r - deadzone) / (1.0 - deadzone)) / r
    return x * scale, y * scale


def map_sticks(
    axes: dict[str, float], rotation_mode: bool, config: GamepadConfig
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Turn stick deflections into the translation and rotation commands (the mapping table).

    Args:
        axes: Standard axis name -> deflection in SDL's convention (right and down positive).
        rotation_mode: Whether LB is held (sticks command roll/pitch/yaw).
        config: Deadzone, sensitivities and inversions.

    Returns:
        ``(translation, rotation)``, each of shape (3,), in [-1, 1]: ``(x, y, z)`` and robosuite's
        raw ``(roll, pitch, yaw)``.
    """
    lx, ly = radial_deadzone(axes.get("leftx", 0.0), axes.get("lefty", 0.0), config.deadzone)
    rx, ry = radial_deadzone(axes.get("rightx", 0.0), axes.get("righty", 0.0), config.deadzone)
    if rotation_mode:
        translation = np.zeros(3)
        rotation = np.array([lx, -ly, rx])
    else:
        translation = np.array([ly, lx, -ry])  # stick up is SDL-negative: -x away, +z up
        rotation = np.array([0.0, 0.0, rx])
    translation *= config.pos_sensitivity
    rotation *= config.rot_sensitivity
    for i, name in enumerate(OUTPUT_AXES):
        if name in config.invert:
            if i < 3:
                translation[i] = -translation[i]
            else:
                rotation[i - 3] = -rotation[i - 3]
    return np.clip(translation, -1.0, 1.0), np.clip(rotation, -1.0, 1.0)


def _frozen(values: ArrayLike) -> NDArray[np.float64]:
    array = np.array(values, dtype=np.float64)
    array.setflags(write=False)
    return array


@dataclass(frozen=True, kw_only=True)
class GamepadState:
    """The processed command the pad gives now, for wrappers and metrics.

    Attributes:
        translation: ``(x, y, z)`` command in [-1, 1] (after deadzone, sensitivity, inversion).
        rotation: robosuite's raw ``(roll, pitch, yaw)`` command in [-1, 1].
        gripper: ``+1.0`` closed, ``-1.0`` open (robosuite's gripper convention).
        rotation_mode: Whether LB is held.
        connected: Whether a pad is attached (motion is zero otherwise).
    """

    translation: NDArray[np.float64] = field(default_factory=lambda: _frozen(np.zeros(3)))
    rotation: NDArray[np.float64] = field(default_factory=lambda: _frozen(np.zeros(3)))
    gripper: float = -1.0
    rotation_mode: bool = False
    connected: bool = True

    def __post_init__(self) -> None:
        for name in ("translation", "rotation"):
            value = _frozen(getattr(self, name))
            if value.shape != (3,) or not np.all(np.isfinite(value)):
                raise InvalidInput(f"`{name}` must be 3 finite values, got {value!r}")
            object.__setattr__(self, name, value)
        if self.gripper not in (-1.0, 1.0):
            raise InvalidInput(f"`gripper` must be -1.0 or 1.0, got {self.gripper!r}")

    @property
    def has_input(self) -> bool:
        """Whether the operator commands any motion (a stick outside its deadzone)."""
        return bool(np.any(self.translation) or np.any(self.rotation))


class _Source:
    """One opened pad; subclasses read it through GameController or a raw-joystick profile."""

    backend: Literal["controller", "joystick"]
    instance_id: int
    name: str
    profile: GamepadProfile | None = None

    def attached(self) -> bool:
        raise NotImplementedError

    def read_axis(self, name: str) -> float:
        """Standard axis in [-1, 1], SDL's convention (right and down positive)."""
        raise NotImplementedError

    def read_button(self, name: str) -> bool:
        raise NotImplementedError

    def translate(self, event: pygame.event.Event) -> list[tuple[str, str, float]]:
        """Turn one pygame event of this pad into ``(kind, standard name, value)`` updates."""
        raise NotImplementedError

    def rumble(self, low: float, high: float, duration_ms: int) -> bool:
        raise NotImplementedError

    def close(self) -> None:
        raise NotImplementedError


class _ControllerSource(_Source):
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

    def translate(self, event: pygame.event.Event) -> list[tuple[str, str, float]]:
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
        try:
            self._joystick.quit()
        except pygame.error as exc:  # subsystem already shut down (pygame.quit())
            _LOG.debug("closing pad %r: %s", self.name, exc)


class _JoystickSource(_Source):
    """A raw SDL joystick read through a profile."""

    backend = "joystick"

    def __init__(self, index: int, profile: GamepadProfile | None) -> None:
        self.joystick = pygame.joystick.Joystick(index)
        self.instance_id = self.joystick.get_instance_id()
        self.name = self.joystick.get_name()
        self.profile = profile or select_profile(self.name, self.joystick.get_numaxes())
        self._axis_names = {i: n for n, i in self.profile.axes.items()}
        self._button_names = {i: n for n, i in self.profile.buttons.items()}
        self._check_profile_fits()

    def _check_profile_fits(self) -> None:
        assert self.profile is not None
        counts = (
            self.joystick.get_numaxes(),
            self.joystick.get_numbuttons(),
            self.joystick.get_numhats(),
        )
        needed = (self.profile.num_axes, self.profile.num_buttons, self.profile.num_hats)
        if any(have < need for have, need in zip(counts, needed, strict=True)):
            _LOG.warning(
                "pad %r has %d axes, %d buttons, %d hats; profile %r expects %d, %d, %d "
                "(missing controls read as released)",
                self.name,
                *counts,
                self.profile.name,
                *needed,
            )

    def attached(self) -> bool:
        return bool(self.joystick.get_init()) and self.instance_id in _attached_instance_ids()

    def read_axis(self, name: str) -> float:
        assert self.profile is not None
        index = self.profile.axes.get(name)
        if index is None or index >= self.joystick.get_numaxes():
            return 0.0
        # pygame divides joystick state by 32768 but axis events by 32767; use 32767 for both.
        value = min(1.0, max(-1.0, self.joystick.get_axis(index) * _JOYSTICK_STATE_SCALE))
        return -value if name in self.profile.inverted_axes else value

    def read_button(self, name: str) -> bool:
        assert self.profile is not None
        if name in _HAT_BUTTONS and self.profile.hat is not None:
            if self.profile.hat >= self.joystick.get_numhats():
                return False
            return _hat_pressed(name, self.joystick.get_hat(self.profile.hat))
        index = self.profile.buttons.get(name)
        if index is None or index >= self.joystick.get_numbuttons():
            return False
        return bool(self.joystick.get_button(index))

    def translate(self, event: pygame.event.Event) -> list[tuple[str, str, float]]:
        if getattr(event, "instance_id", None) != self.instance_id:
            return []
        assert self.profile is not None
        if event.type == pygame.JOYAXISMOTION and event.axis in self._axis_names:
            name = self._axis_names[event.axis]
            value = min(1.0, max(-1.0, event.value))
            return [("axis", name, -value if name in self.profile.inverted_axes else value)]
        if event.type in (pygame.JOYBUTTONDOWN, pygame.JOYBUTTONUP):
            if event.button in self._button_names:
                down = float(event.type == pygame.JOYBUTTONDOWN)
                return [("button", self._button_names[event.button], down)]
            return []
        if event.type == pygame.JOYHATMOTION and event.hat == self.profile.hat:
            return [("button", b, float(_hat_pressed(b, event.value))) for b in _HAT_BUTTONS]
        return []

    def rumble(self, low: float, high: float, duration_ms: int) -> bool:
        assert self.profile is not None
        if not self.profile.rumble:
            return False
        return bool(self.joystick.rumble(low, high, duration_ms))

    def close(self) -> None:
        try:
            self.joystick.quit()
        except pygame.error as exc:  # subsystem already shut down (pygame.quit())
            _LOG.debug("closing pad %r: %s", self.name, exc)


def _open_source(index: int, profile: GamepadProfile | None) -> _Source:
    if profile is None and _sdl.sdl_library().SDL_IsGameController(index):
        return _ControllerSource(index)
    return _JoystickSource(index, profile)


def _hat_pressed(button: str, value: tuple[int, int]) -> bool:
    x, y = value
    return {"dpup": y > 0, "dpdown": y < 0, "dpleft": x < 0, "dpright": x > 0}[button]


def _attached_instance_ids() -> set[int]:
    lib = _sdl.sdl_library()
    return {lib.SDL_JoystickGetDeviceInstanceID(i) for i in range(lib.SDL_NumJoysticks())}


def _describe_joysticks() -> str:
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
_OPEN_CONTROLLERS: weakref.WeakSet[_ControllerSource] = weakref.WeakSet()
_controller_subsystem_refs = 0


def _release_sdl_on_pygame_quit() -> None:
    global _controller_subsystem_refs
    for source in list(_OPEN_CONTROLLERS):
        source.close()
    lib = _sdl.sdl_library()
    for _ in range(_controller_subsystem_refs):
        lib.SDL_QuitSubSystem(_sdl.SDL_INIT_GAMECONTROLLER)
    _controller_subsystem_refs = 0


def _init_pygame() -> None:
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


class Gamepad(Device):
    """Teleoperate a robosuite robot with a game controller (mapping: the module docstring).

    Same contract as robosuite's devices: call :meth:`start_control` at the start of an
    episode and :meth:`input2action` every control step; it returns robosuite's action dict,
    or ``None`` once Start (reset) or Back (end episode) was pressed. After a ``None``,
    :attr:`episode_end_requested` tells the two apart: ``True`` means "stop and save"
    (Back), ``False`` means reset/discard (Start). robosuite's own
    ``collect_human_trajectory`` treats both as the end of the trajectory.

    Args:
        env: The robosuite environment (or wrapper) whose robots the pad controls.
        config: Mapping and feedback settings; defaults to ``GamepadConfig()``.

    Raises:
        GamepadNotFound: if SDL has no pad at ``config.index``; the message lists SDL's pads.
    """

    def __init__(self, env: Any, config: GamepadConfig | None = None) -> None:
        super().__init__(env)
        self.config = config if config is not None else GamepadConfig()
        _init_pygame()
        if self.config.index >= pygame.joystick.get_count():
            raise GamepadNotFound(
                f"no gamepad at SDL device index {self.config.index}. {_describe_joysticks()}"
            )
        self._source: _Source | None = None
        self._axes: dict[str, float] = {}
        self._buttons: dict[str, bool] = {}
        self._reset_state = 0
        self._enabled = False
        self._end_requested = False
        self._leader: int | None = None
        self._was_confident = False
        self._belief_size = 0
        self._reset_internal_state()
        self._connect(self.config.index, raise_errors=True)

    # ----------------------------------------------------------------- robosuite contract
    def _reset_internal_state(self) -> None:
        """Reset grasp, arm/robot selection and orientation, but not the reset signal."""
        super()._reset_internal_state()
        self.rotation = np.array([[-1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, -1.0]])

    def start_control(self) -> None:
        """Start an episode: clear the reset and end signals and enable motion.

        Pending events are processed first, so a Start or Back pressed during ``env.reset()``
        does not end the new episode at once.
        """
        self.poll()
        self._reset_internal_state()
        self._reset_state = 0
        self._end_requested = False
        self._enabled = True

    def get_controller_state(self) -> dict[str, Any]:
        """Pump SDL's events and return robosuite's device state dict.

        Returns:
            ``dpos`` (3,), ``rotation`` (3, 3), ``raw_drotation`` (3,), ``grasp`` (0/1),
            ``reset`` (0/1) and ``base_mode`` (0/1), as robosuite's devices return them.
        """
        self.poll()
        state = self.state
        roll, pitch, yaw = state.rotation * _ORIENTATION_STEP_RAD
        if roll or pitch or yaw:
            self.rotation = self.rotation @ _rpy_matrix(roll, pitch, yaw)
        return {
            "dpos": np.array(state.translation),
            "rotation": self.rotation,
            "raw_drotation": np.array(state.rotation),
            "grasp": int(self.grasp),
            "reset": self._reset_state,
            "base_mode": int(self.base_mode),
        }

    def _postprocess_device_outputs(
        self, dpos: NDArray[np.float64], drotation: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        # Sensitivities are applied in `state`; the commands are already normalised.
        return np.clip(dpos, -1.0, 1.0), np.clip(drotation, -1.0, 1.0)

    # ----------------------------------------------------------------- public extras
    @property
    def state(self) -> GamepadState:
        """The processed command as of the last processed event (no event pump)."""
        rotation_mode = self._buttons.get("leftshoulder", False)
        gripper = 1.0 if self.grasp else -1.0
        connected = self._source is not None
        if not (connected and self._enabled):
            return GamepadState(gripper=gripper, rotation_mode=rotation_mode, connected=connected)
        translation, rotation = map_sticks(self._axes, rotation_mode, self.config)
        return GamepadState(
            translation=translation,
            rotation=rotation,
            gripper=gripper,
            rotation_mode=rotation_mode,
            connected=connected,
        )

    @property
    def connected(self) -> bool:
        """Whether a pad is attached and being read."""
        return self._source is not None

    @property
    def pad_name(self) -> str | None:
        """SDL's name of the pad being read, ``None`` while disconnected."""
        return None if self._source is None else self._source.name

    @property
    def backend(self) -> Literal["controller", "joystick"] | None:
        """``"controller"`` (SDL GameController API), ``"joystick"`` (raw + profile) or None."""
        return None if self._source is None else self._source.backend

    @property
    def profile(self) -> GamepadProfile | None:
        """The raw-joystick profile in use (``None`` on the GameController path)."""
        return None if self._source is None else self._source.profile

    @property
    def reset_requested(self) -> bool:
        """Whether Start or Back was pressed since :meth:`start_control`."""
        return bool(self._reset_state)

    @property
    def episode_end_requested(self) -> bool:
        """Whether Back ("stop and save") was pressed since :meth:`start_control`."""
        return self._end_requested

    def poll(self) -> None:
        """Pump SDL's joystick events, process them, then reconcile with the pad's state.

        The reconciliation reads the pad's levels directly, so stick values and held buttons
        stay right even if another part of the program drains pygame's event queue.
        Never raises: a pad that vanishes is treated as unplugged.
        """
        try:
            events = pygame.event.get(_EVENT_TYPES)
        except pygame.error as exc:  # video/joystick subsystem shut down under us
            self._disconnect(f"SDL stopped delivering events ({exc})")
            return
        except (SystemError, KeyError) as exc:
            # pygame 2.6 fails this way on the removal of a pad it never registered; the
            # batch is lost, and the reconciliation below recovers levels and detachment.
            _LOG.debug("pygame.event.get failed: %r", exc)
            events = []
        for event in events:
            self.process_event(event)
        self._reconcile()

    def process_event(self, event: pygame.event.Event) -> None:
        """Update the device from one pygame event (axis, button, hat, device added/removed).

        Events of other pads and of other types are ignored. Never raises on unknown events.
        """
        if event.type in _REMOVED:
            if self._source is not None and event.instance_id == self._source.instance_id:
                self._disconnect("unplugged")
            return
        if event.type == pygame.JOYDEVICEADDED:
            if self._source is None:
                self._connect(event.device_index, raise_errors=False)
            return
        if self._source is None:
            return
        for kind, name, value in self._source.translate(event):
            if kind == "axis":
                self._axes[name] = value
            else:
                self._set_button(name, bool(value))

    def notify_belief(self, belief: Sequence[float] | NDArray[np.floating]) -> bool:
        """Rumble when the most likely goal changes or first becomes confident.

        A goal is the most likely one when it leads the runner-up by ``config.rumble_margin``;
        it is confident when its belief reaches ``config.rumble_threshold`` (re-armed once it
        drops below). A change of the number of goals (a new task phase) restarts tracking
        without a pulse. Does nothing unless ``config.rumble`` is set; pads without rumble
        ignore the pulse.

        Args:
            belief: The belief over the current goals, shape (n,), n >= 1.

        Returns:
            Whether a pulse was sent to the pad and accepted.

        Raises:
            InvalidInput: if ``belief`` is not a non-empty 1-D array of finite values.
        """
        values = np.asarray(belief, dtype=np.float64)
        if values.ndim != 1 or values.size == 0 or not np.all(np.isfinite(values)):
            raise InvalidInput(f"`belief` must be a non-empty 1-D finite array, got {belief!r}")
        if not self.config.rumble:
            return False
        if values.size != self._belief_size:
            self._belief_size = values.size
            self._leader, self._was_confident = None, False
        order = np.argsort(values)[::-1]
        top = float(values[order[0]])
        runner_up = float(values[order[1]]) if values.size > 1 else 0.0
        pulse: tuple[float, float] | None = None
        if top - runner_up > self.config.rumble_margin:
            leader = int(order[0])
            if self._leader is not None and leader != self._leader:
                pulse = (self.config.rumble_strength, 0.0)  # low motor: "I changed my mind"
            self._leader = leader
        confident = top >= self.config.rumble_threshold
        if confident and not self._was_confident:
            strength = self.config.rumble_strength
            pulse = (strength, strength)  # both motors: "I am sure"
        self._was_confident = confident
        if pulse is None or self._source is None:
            return False
        try:
            return self._source.rumble(*pulse, self.config.rumble_duration_ms)
        except pygame.error as exc:
            _LOG.debug("rumble failed on %r: %s", self._source.name, exc)
            return False

    def close(self) -> None:
        """Release the pad (robosuite's devices have no such method; call it when done)."""
        if self._source is not None:
            self._source.close()
            self._source = None

    # ----------------------------------------------------------------- internals
    def _set_button(self, name: str, pressed: bool) -> None:
        was_pressed = self._buttons.get(name, False)
        self._buttons[name] = pressed
        if pressed and not was_pressed:
            self._on_press(name)

    def _on_press(self, name: str) -> None:
        robot, arm = self.active_robot, self.active_arm_index
        if name == "x":
            self.grasp_states[robot][arm] = True
        elif name == "y":
            self.grasp_states[robot][arm] = False
        elif name == "rightshoulder":
            self.grasp_states[robot][arm] = not self.grasp_states[robot][arm]
        elif name in ("start", "back"):
            self._end_requested = self._end_requested or name == "back"
            self._reset_state = 1
            self._enabled = False
            self._reset_internal_state()
        elif name in ("dpright", "dpleft"):
            step = 1 if name == "dpright" else -1
            self.active_arm_index = (arm + step) % len(self.all_robot_arms[robot])
        elif name in ("dpup", "dpdown"):
            step = 1 if name == "dpup" else -1
            self.active_robot = (robot + step) % self.num_robots
        elif name == "b":
            self.base_modes[robot] = not self.base_modes[robot]

    def _reconcile(self) -> None:
        if self._source is None:
            try:
                count = pygame.joystick.get_count()
            except pygame.error:
                return
            if count:
                self._connect(self.config.index if self.config.index < count else 0, False)
            return
        try:
            if not self._source.attached():
                self._disconnect("unplugged")
                return
            for name in STANDARD_AXES:
                self._axes[name] = self._source.read_axis(name)
            for name in STANDARD_BUTTONS:
                self._set_button(name, self._source.read_button(name))
        except pygame.error as exc:
            self._disconnect(f"read failed ({exc})")

    def _connect(self, index: int, raise_errors: bool) -> None:
        try:
            source = _open_source(index, self.config.profile)
            self._axes = {name: source.read_axis(name) for name in STANDARD_AXES}
            # Buttons already held when the pad appears are not presses.
            self._buttons = {name: source.read_button(name) for name in STANDARD_BUTTONS}
        except pygame.error as exc:
            if raise_errors:
                raise GamepadNotFound(
                    f"cannot open gamepad {index}: {exc}. {_describe_joysticks()}"
                ) from exc
            _LOG.debug("cannot open pad %d yet: %s", index, exc)
            return
        self._source = source
        detail = f"profile {source.profile.name!r}" if source.profile else "SDL GameController API"
        _LOG.info("gamepad %r connected (%s)", source.name, detail)

    def _disconnect(self, reason: str) -> None:
        if self._source is None:
            return
        name = self._source.name
        self._source.close()
        self._source = None
        self._axes = {}
        self._buttons = {}
        _LOG.warning("gamepad %r %s: commanding zero motion until a pad is attached", name, reason)


def _rpy_matrix(roll: float, pitch: float, yaw: float) -> NDArray[np.float64]:
    """Rotation ``Rx(-pitch) @ Ry(roll) @ Rz(yaw)``, the composition robosuite's devices use."""

    def axis_rotation(axis: int, angle: float) -> NDArray[np.float64]:
        c, s = np.cos(angle), np.sin(angle)
        i, j = [k for k in range(3) if k != axis]
        matrix = np.eye(3)
        matrix[i, i], matrix[i, j], matrix[j, i], matrix[j, j] = c, -s, s, c
        if axis == 1:  # the y rotation's sine terms have the other sign
            matrix[i, j], matrix[j, i] = s, -s
        return matrix

    return axis_rotation(0, -pitch) @ axis_rotation(1, roll) @ axis_rotation(2, yaw)
