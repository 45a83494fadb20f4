"""Stick maths: from stick deflections to the 6-D motion command (deadzone, gate, sensitivity).

Pure numpy: imports neither pygame, robosuite nor mujoco (only the pure assistance core's
measured arm speed), so the simulated operators (:mod:`robosuite_sa.operators`) use the very
functions and constants the pad does instead of copies of them.

Conventions: a stick reads in SDL's convention (right and down positive), each axis in
[-1, 1]; the command is robosuite's ``(x, y, z)`` translation and raw ``(roll, pitch, yaw)``
rotation (:data:`OUTPUT_AXES`), each in [-1, 1].
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from robosuite_sa.assist.config import PANDA_K_20HZ
from robosuite_sa.checks import check_array
from robosuite_sa.errors import InvalidInput

if TYPE_CHECKING:  # config imports this module; the type is only needed for annotations
    from robosuite_sa.devices.gamepad_config import GamepadConfig

__all__ = [
    "DEFAULT_DEADZONE",
    "OUTPUT_AXES",
    "PANDA_SPEED",
    "GamepadState",
    "map_sticks",
    "radial_deadzone",
    "saturate",
    "scaled_deadzone",
]

OUTPUT_AXES: tuple[str, ...] = ("x", "y", "z", "roll", "pitch", "yaw")
"""Names of the six commanded axes, the keys of ``GamepadConfig.invert``."""

DEFAULT_DEADZONE = 0.1
"""The pad's radial deadzone by default (``GamepadConfig.deadzone``), a fraction of full
deflection."""

PANDA_SPEED = PANDA_K_20HZ * 20.0
"""m/s of steady end-effector speed per unit of stick (0.256): robosuite's Panda with its
default OSC_POSE controller (output_max 0.05 m per step) at 20 Hz, measured (docs/design.md). The
one measurement is the assistance's ``k`` (:data:`robosuite_sa.assist.config.PANDA_K_20HZ`,
m per control step) times the 20 Hz control rate."""

FloatArray = NDArray[np.float64]


def _deadzone_scale(r: float, deadzone: float) -> float:
    """The factor a deflection of magnitude ``r`` is multiplied by: 0 inside the deadzone."""
    if r <= deadzone or r == 0.0:
        return 0.0
    return min(1.0, (r - deadzone) / (1.0 - deadzone)) / r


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
    scale = _deadzone_scale(float(np.hypot(x, y)), deadzone)
    if scale == 0.0:
        return 0.0, 0.0
    return x * scale, y * scale


def scaled_deadzone(stick: ArrayLike, deadzone: float) -> FloatArray:
    """:func:`radial_deadzone` on a deflection vector of any length (``r = |stick|``).

    The simulated operator applies it to its 3-D translation push as a whole.

    Args:
        stick: Deflection vector, shape (n,).
        deadzone: Radius of the deadzone, in [0, 1).

    Returns:
        The processed vector, same shape, norm at most 1.
    """
    x = np.asarray(stick, dtype=np.float64)
    scale = _deadzone_scale(float(np.linalg.norm(x)), deadzone)
    if scale == 0.0:
        return np.zeros_like(x)
    return x * scale


def saturate(stick: ArrayLike) -> FloatArray:
    """The stick's gate: the deflection's norm is at most 1, and each axis within [-1, 1].

    Args:
        stick: Deflection vector as the thumb pushes it, shape (n,), any magnitude.

    Returns:
        ``stick / max(1, |stick|)``, clipped per axis to [-1, 1].
    """
    s = np.asarray(stick, dtype=np.float64)
    n = float(np.linalg.norm(s))
    if n > 1.0:
        s = s / n
    return np.clip(s, -1.0, 1.0)


def map_sticks(
    axes: Mapping[str, float], rotation_mode: bool, config: GamepadConfig
) -> tuple[FloatArray, FloatArray]:
    """Turn stick deflections into the translation and rotation commands (the mapping table).

    Each stick goes through :func:`radial_deadzone`; then (``lx, ly`` left stick, ``rx, ry``
    right stick) translation ``= (ly, lx, -ry)`` and rotation ``= (0, 0, rx)``, or with LB held
    translation ``= 0`` and rotation ``= (lx, -ly, rx)``; both are scaled by the config's
    sensitivities, the axes in ``config.invert`` change sign, and the result is clipped to
    [-1, 1].

    Args:
        axes: Standard axis name -> deflection in SDL's convention (right and down positive);
            missing axes read 0.
        rotation_mode: Whether LB is held (sticks command roll/pitch/yaw).
        config: Deadzone, sensitivities and inversions (a ``GamepadConfig``).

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


def _frozen(values: ArrayLike) -> FloatArray:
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

    translation: FloatArray = field(default_factory=lambda: _frozen(np.zeros(3)))
    rotation: FloatArray = field(default_factory=lambda: _frozen(np.zeros(3)))
    gripper: float = -1.0
    rotation_mode: bool = False
    connected: bool = True

    def __post_init__(self) -> None:
        for name in ("translation", "rotation"):
            value = check_array(getattr(self, name), name, shape=(3,), copy=True)
            value.setflags(write=False)  # our own copy, frozen as the dataclass is
            object.__setattr__(self, name, value)
        if self.gripper not in (-1.0, 1.0):
            raise InvalidInput(f"`gripper` must be -1.0 or 1.0, got {self.gripper!r}")

    @property
    def has_input(self) -> bool:
        """Whether the operator commands any motion (a stick outside its deadzone)."""
        return bool(np.any(self.translation) or np.any(self.rotation))
