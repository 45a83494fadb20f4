"""GamepadConfig validation and the pure stick processing (deadzone, mapping, clipping)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from robosuite_sa.devices import GamepadConfig, get_profile, map_sticks, radial_deadzone
from robosuite_sa.errors import InvalidConfig, UnknownName


@pytest.mark.parametrize(
    ("field", "value", "message"),
    [
        ("deadzone", -0.1, "`deadzone` must be in the range [0.0, 1.0]"),
        ("deadzone", 1.0, "`deadzone` must be in the range [0, 1)"),
        ("deadzone", math.nan, "`deadzone`"),
        ("pos_sensitivity", 0.0, "`pos_sensitivity` must be in the range (0.0, 10.0]"),
        ("rot_sensitivity", 11.0, "`rot_sensitivity` must be in the range (0.0, 10.0]"),
        ("index", -1, "`index`"),
        ("rumble", 1, "`rumble`"),
        ("rumble_threshold", 0.0, "`rumble_threshold`"),
        ("rumble_margin", 1.0, "`rumble_margin`"),
        ("rumble_strength", 1.5, "`rumble_strength`"),
        ("rumble_duration_ms", 0, "`rumble_duration_ms`"),
        ("profile", 3, "`profile`"),
        ("invert", "x", "`invert`"),
    ],
    ids=lambda v: str(v),
)
def test_out_of_range_values_fail_clearly(field: str, value: object, message: str) -> None:
    with pytest.raises(InvalidConfig) as info:
        GamepadConfig(**{field: value})
    assert message in str(info.value)


def test_unknown_invert_axis_lists_axes() -> None:
    with pytest.raises(UnknownName, match="x, y, z, roll, pitch, yaw"):
        GamepadConfig(invert={"w"})


def test_profile_name_resolves() -> None:
    assert GamepadConfig(profile="f310_dinput").profile == get_profile("f310_dinput")


def test_config_is_frozen_and_keyword_only() -> None:
    config = GamepadConfig()
    with pytest.raises(AttributeError):
        config.deadzone = 0.2  # type: ignore[misc]
    with pytest.raises(TypeError):
        GamepadConfig(0)  # type: ignore[misc]


@pytest.mark.parametrize(
    ("x", "y", "expected"),
    [
        (0.05, 0.05, (0.0, 0.0)),  # |v| = 0.07 inside the deadzone
        (0.1, 0.0, (0.0, 0.0)),  # on the edge
        (0.55, 0.0, (0.5, 0.0)),  # (0.55 - 0.1) / 0.9
        (1.0, 0.0, (1.0, 0.0)),
        (0.0, -1.0, (0.0, -1.0)),
        (1.0, 1.0, (math.sqrt(0.5), math.sqrt(0.5))),  # corner: magnitude capped at 1
    ],
)
def test_radial_deadzone(x: float, y: float, expected: tuple[float, float]) -> None:
    assert radial_deadzone(x, y, 0.1) == pytest.approx(expected)


@given(
    st.floats(-1, 1, allow_nan=False),
    st.floats(-1, 1, allow_nan=False),
    st.floats(0, 0.95, allow_nan=False),
)
def test_radial_deadzone_keeps_direction_and_unit_disc(x: float, y: float, dz: float) -> None:
    out_x, out_y = radial_deadzone(x, y, dz)
    assert math.hypot(out_x, out_y) <= 1.0 + 1e-12
    if (out_x, out_y) != (0.0, 0.0):
        assert out_x * y == pytest.approx(out_y * x, abs=1e-9)  # same direction
        assert out_x * x >= 0 and out_y * y >= 0


def test_mapping_translation_mode() -> None:
    axes = {"leftx": 1.0, "lefty": -1.0, "rightx": 0.0, "righty": -1.0}  # SDL: up is negative
    translation, rotation = map_sticks(axes, False, GamepadConfig(deadzone=0.0))
    # Left stick up-right is a diagonal: the radial magnitude is capped at 1.
    np.testing.assert_allclose(translation, [-math.sqrt(0.5), math.sqrt(0.5), 1.0])
    np.testing.assert_allclose(rotation, [0.0, 0.0, 0.0])


def test_mapping_rotation_mode() -> None:
    axes = {"leftx": 1.0, "lefty": 0.0, "rightx": -1.0, "righty": 0.0}
    translation, rotation = map_sticks(axes, True, GamepadConfig(deadzone=0.0))
    np.testing.assert_allclose(translation, [0.0, 0.0, 0.0])
    np.testing.assert_allclose(rotation, [1.0, 0.0, -1.0])


def test_sensitivity_is_clipped_and_inversion_flips() -> None:
    axes = {"leftx": 0.3, "lefty": 0.0, "rightx": 0.3, "righty": 0.0}
    config = GamepadConfig(deadzone=0.0, pos_sensitivity=5.0, rot_sensitivity=2.0, invert={"y"})
    translation, rotation = map_sticks(axes, False, config)
    np.testing.assert_allclose(translation, [0.0, -1.0, 0.0])  # 0.3 * 5 clipped, then inverted
    np.testing.assert_allclose(rotation, [0.0, 0.0, 0.6])
