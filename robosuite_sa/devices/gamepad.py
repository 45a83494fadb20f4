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

Layers: :mod:`~robosuite_sa.devices.sticks` (stick maths), :mod:`~robosuite_sa.devices.backends`
(reading a pad through SDL, SDL's lifecycle), :mod:`~robosuite_sa.devices.rumble` (when to
rumble); this module is the robosuite ``Device`` that puts them together.
"""

from __future__ import annotations

import logging
from collections.abc import Sequence
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from robosuite_sa.devices import _sdl
from robosuite_sa.devices.backends import (
    EVENT_TYPES,
    REMOVED_EVENTS,
    GamepadNotFound,
    PadBackend,
    describe_joysticks,
    open_backend,
    start_sdl,
)
from robosuite_sa.devices.gamepad_config import GamepadConfig
from robosuite_sa.devices.profiles import STANDARD_AXES, STANDARD_BUTTONS, GamepadProfile
from robosuite_sa.devices.rumble import RumbleTracker, check_belief
from robosuite_sa.devices.sticks import GamepadState, map_sticks

_sdl.prepare_headless_environment()
Device = _sdl.import_robosuite_devices_quietly()

import pygame  # noqa: E402  (after the SDL environment defaults above)

__all__ = ["Gamepad", "GamepadNotFound"]

_LOG = logging.getLogger(__name__)

# Rotation-matrix step per unit of raw rotation and control step, for the `rotation` entry
# of get_controller_state (kept for the Device contract; input2action does not read it).
_ORIENTATION_STEP_RAD = 0.05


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
        start_sdl()
        if self.config.index >= pygame.joystick.get_count():
            raise GamepadNotFound(
                f"no gamepad at SDL device index {self.config.index}. {describe_joysticks()}"
            )
        self._source: PadBackend | None = None
        self._axes: dict[str, float] = {}
        self._buttons: dict[str, bool] = {}
        self._reset_state = 0
        self._enabled = False
        self._end_requested = False
        self._rumble = RumbleTracker(
            threshold=self.config.rumble_threshold,
            margin=self.config.rumble_margin,
            strength=self.config.rumble_strength,
            duration_ms=self.config.rumble_duration_ms,
        )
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
            events = pygame.event.get(EVENT_TYPES)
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
        if event.type in REMOVED_EVENTS:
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
        if not self.config.rumble:
            check_belief(belief)  # refused whether rumble is on or not
            return False
        pulse = self._rumble.update(belief)  # checks the belief itself
        if pulse is None or self._source is None:
            return False
        try:
            return self._source.rumble(pulse.low, pulse.high, pulse.duration_ms)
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
            source = open_backend(index, self.config.profile)
            self._axes = {name: source.read_axis(name) for name in STANDARD_AXES}
            # Buttons already held when the pad appears are not presses.
            self._buttons = {name: source.read_button(name) for name in STANDARD_BUTTONS}
        except pygame.error as exc:
            if raise_errors:
                raise GamepadNotFound(
                    f"cannot open gamepad {index}: {exc}. {describe_joysticks()}"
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
