"""The pure stick maths (robosuite_sa.devices.sticks): no SDL, no simulator."""

from __future__ import annotations

import inspect
import math
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from robosuite_sa.devices.gamepad_config import GamepadConfig
from robosuite_sa.devices.sticks import (
    DEFAULT_DEADZONE,
    GamepadState,
    map_sticks,
    radial_deadzone,
    saturate,
    scaled_deadzone,
)
from robosuite_sa.errors import InvalidInput
from robosuite_sa.operators.simulated import SimulatedOperator

unit = st.floats(-1, 1, allow_nan=False)


@given(unit, unit, st.floats(0, 0.95, allow_nan=False))
def test_the_vector_deadzone_is_the_pads_deadzone_on_one_stick(x: float, y: float, dz: float):
    np.testing.assert_allclose(scaled_deadzone([x, y], dz), radial_deadzone(x, y, dz), atol=1e-12)


@pytest.mark.parametrize("dz", [0.0, 0.1, 0.4])
def test_the_deadzone_rises_continuously_from_its_edge_to_full_deflection(dz: float) -> None:
    direction = np.array([0.6, 0.0, -0.8])
    magnitude = [float(np.linalg.norm(scaled_deadzone(r * direction, dz))) for r in (dz, 1.0)]
    assert magnitude == pytest.approx([0.0, 1.0])
    just_out = scaled_deadzone((dz + 1e-6) * direction, dz)
    assert 0.0 < float(np.linalg.norm(just_out)) < 1e-5
    np.testing.assert_allclose(just_out / np.linalg.norm(just_out), direction)


@given(st.lists(st.floats(-5, 5, allow_nan=False), min_size=3, max_size=3))
def test_the_gate_keeps_pushes_in_the_unit_ball_and_leaves_small_ones(push: list[float]):
    out = saturate(push)
    norm = float(np.linalg.norm(push))
    assert float(np.linalg.norm(out)) <= 1.0 + 1e-12
    if norm <= 1.0:
        np.testing.assert_array_equal(out, push)
    else:
        np.testing.assert_allclose(out * norm, push, atol=1e-9)  # same direction


@pytest.mark.parametrize(
    ("axes", "rotation_mode", "translation", "rotation"),
    [
        ({"lefty": -1.0}, False, [-1, 0, 0], [0, 0, 0]),  # left stick up: -x (away)
        ({"leftx": 1.0}, False, [0, 1, 0], [0, 0, 0]),  # left stick right: +y
        ({"righty": -1.0}, False, [0, 0, 1], [0, 0, 0]),  # right stick up: +z
        ({"rightx": 1.0}, False, [0, 0, 0], [0, 0, 1]),  # right stick right: +yaw
        ({"leftx": 1.0}, True, [0, 0, 0], [1, 0, 0]),  # LB: left stick right: +roll
        ({"lefty": -1.0}, True, [0, 0, 0], [0, 1, 0]),  # LB: left stick up: +pitch
        ({"rightx": -1.0}, True, [0, 0, 0], [0, 0, -1]),  # LB: right stick left: -yaw
    ],
    ids=["left-up", "left-right", "right-up", "right-right", "lb-roll", "lb-pitch", "lb-yaw"],
)
def test_the_mapping_table(
    axes: dict[str, float], rotation_mode: bool, translation: list[int], rotation: list[int]
) -> None:
    t, r = map_sticks(axes, rotation_mode, GamepadConfig())
    np.testing.assert_allclose(t, translation, atol=1e-12)
    np.testing.assert_allclose(r, rotation, atol=1e-12)


def test_every_axis_can_be_inverted() -> None:
    axes = {"leftx": 0.5, "lefty": -0.5, "rightx": 0.5, "righty": -0.5}
    plain = np.concatenate(map_sticks(axes, False, GamepadConfig()))
    every = frozenset({"x", "y", "z", "roll", "pitch", "yaw"})
    inverted = np.concatenate(map_sticks(axes, False, GamepadConfig(invert=every)))
    np.testing.assert_array_equal(inverted, -plain)


def test_one_deadzone_for_the_pad_and_the_simulated_operator() -> None:
    # The arm speed the operators and the assistance assume is measured on the arm itself:
    # test_gamepad_device.py, test_full_stick_moves_the_arm_at_the_speed_everything_assumes.
    assert GamepadConfig().deadzone == DEFAULT_DEADZONE
    default = inspect.signature(SimulatedOperator).parameters["deadzone"].default
    assert default == DEFAULT_DEADZONE


def test_the_stick_maths_and_the_operators_import_no_pygame() -> None:
    code = (
        "import sys\n"
        "import robosuite_sa.devices.sticks, robosuite_sa.devices.rumble\n"
        "pure = [m for m in ('pygame', 'robosuite', 'mujoco') if m in sys.modules]\n"
        "import robosuite_sa.operators\n"
        "print(pure, 'pygame' in sys.modules)\n"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=120
    ).stdout
    assert out.strip().splitlines()[-1] == "[] False"


def test_a_pad_state_keeps_read_only_copies_and_refuses_bad_commands() -> None:
    given_translation = np.array([0.5, 0.0, -0.5])
    state = GamepadState(translation=given_translation)
    given_translation[0] = 0.0
    assert state.translation.tolist() == [0.5, 0.0, -0.5]
    assert not state.translation.flags.writeable
    with pytest.raises(InvalidInput, match=r"`translation` must have shape \(3,\), got shape"):
        GamepadState(translation=[0.0, 0.0])
    with pytest.raises(InvalidInput, match=r"`rotation` must be finite .* at index 2"):
        GamepadState(rotation=[0.0, 0.0, math.nan])
