"""The Gamepad through the real SDL path, driven by SDL virtual pads (pygame is not mocked)."""

from __future__ import annotations

import logging
import os
import subprocess
import sys
from collections.abc import Iterator
from typing import Any

import numpy as np
import pygame
import pytest

from robosuite_sa.assist import AssistConfig
from robosuite_sa.devices import (
    Gamepad,
    GamepadConfig,
    GamepadNotFound,
    GamepadState,
    VirtualPad,
    device_action_vector,
    get_profile,
)
from robosuite_sa.devices.sticks import PANDA_SPEED
from robosuite_sa.errors import InvalidInput

# None: SDL's GameController API; the names: raw joystick read through that profile.
LAYOUTS = [None, "f310_xinput", "f710_xinput", "f310_dinput", "generic"]
LAYOUT_IDS = ["controller", "f310_xinput", "f710_xinput", "f310_dinput", "generic"]


@pytest.fixture(params=LAYOUTS, ids=LAYOUT_IDS)
def pad(request: pytest.FixtureRequest) -> Iterator[VirtualPad]:
    # The generic layout is named so that no other profile matches it.
    name = "Acme Pad" if request.param == "generic" else None
    with VirtualPad(request.param, name=name) as virtual:
        yield virtual


def make_gamepad(env: Any, **config: Any) -> Gamepad:
    gamepad = Gamepad(env, GamepadConfig(**config))
    gamepad.start_control()
    return gamepad


def motion(action: dict[str, np.ndarray]) -> np.ndarray:
    """The 6 OSC_POSE delta values robosuite's Panda takes: 3 position, 3 axis-angle."""
    return action["right_delta"]


def test_backend_and_profile_are_chosen_per_layout(lift_env: Any, pad: VirtualPad) -> None:
    gamepad = make_gamepad(lift_env)
    if pad.profile is None:
        assert gamepad.backend == "controller"
        assert gamepad.profile is None
    else:
        assert gamepad.backend == "joystick"
        assert gamepad.profile == pad.profile


@pytest.mark.parametrize(
    ("stick", "x", "y", "index", "expected"),
    [
        ("left", 0.0, 1.0, 0, -1.0),  # up: -x, away from the front camera
        ("left", 0.0, -1.0, 0, 1.0),
        ("left", 1.0, 0.0, 1, 1.0),  # right: +y
        ("left", -1.0, 0.0, 1, -1.0),
        ("right", 0.0, 1.0, 2, 1.0),  # up: +z
        ("right", 0.0, -1.0, 2, -1.0),
        ("right", 1.0, 0.0, 5, -1.0),  # right: raw +yaw, which robosuite sends as -z axis-angle
    ],
    ids=[
        "left-up",
        "left-down",
        "left-right",
        "left-left",
        "right-up",
        "right-down",
        "right-right",
    ],
)
def test_sticks_map_to_action_entries(
    lift_env: Any, pad: VirtualPad, stick: str, x: float, y: float, index: int, expected: float
) -> None:
    gamepad = make_gamepad(lift_env)
    pad.set_stick(stick, x, y)  # type: ignore[arg-type]
    action = gamepad.input2action()
    assert action is not None
    wanted = np.zeros(6)
    wanted[index] = expected
    np.testing.assert_allclose(motion(action), wanted, atol=1e-4)
    assert action["right_gripper"].tolist() == [-1]


#: Control steps a full push takes to reach its steady speed, then the steps it is read over.
SETTLE_STEPS, SPEED_STEPS = 10, 10


@pytest.mark.parametrize(
    ("stick", "x", "y"),
    [("left", 0.0, -1.0), ("left", -1.0, 0.0), ("right", 0.0, 1.0)],
    ids=["+x", "-y", "+z"],
)
def test_full_stick_moves_the_arm_at_the_speed_everything_assumes(
    lift_env: Any, stick: str, x: float, y: float
) -> None:
    # One measurement stands behind the assistance's k (AssistConfig.k, m per control step
    # per unit of action) and the simulated operators' and the fit's PANDA_SPEED (m/s per unit
    # of stick): how fast a full stick moves robosuite's Panda at the tasks' 20 Hz. It was
    # taken as benchmarks/bench_robots.py --k takes it, along these three directions.
    positions = []
    hard_reset, lift_env.hard_reset = lift_env.hard_reset, False  # rest again, no rebuild
    try:
        lift_env.reset()
        with VirtualPad() as pad:
            gamepad = make_gamepad(lift_env)
            pad.set_stick(stick, x, y)  # type: ignore[arg-type]
            for _ in range(SETTLE_STEPS + SPEED_STEPS):
                action = gamepad.input2action()
                assert action is not None
                obs, *_ = lift_env.step(device_action_vector(lift_env, action))
                positions.append(obs["robot0_eef_pos"].copy())
    finally:
        lift_env.reset()  # the other tests find the arm at rest where it started
        lift_env.hard_reset = hard_reset
    per_step = float(np.linalg.norm(positions[-1] - positions[-1 - SPEED_STEPS])) / SPEED_STEPS
    assert per_step == pytest.approx(AssistConfig.paper().k, rel=0.05)
    assert per_step * lift_env.control_freq == pytest.approx(PANDA_SPEED, rel=0.05)


def test_rotation_mode_while_lb_held(lift_env: Any, pad: VirtualPad) -> None:
    gamepad = make_gamepad(lift_env)
    pad.press("leftshoulder")
    pad.set_stick("left", 1.0, 0.0)  # roll
    action = gamepad.input2action()
    assert gamepad.state.rotation_mode
    # robosuite sends raw (roll, pitch, yaw) as axis-angle (pitch, roll, -yaw).
    np.testing.assert_allclose(motion(action), [0, 0, 0, 0, 1, 0], atol=1e-4)
    pad.set_stick("left", 0.0, 1.0)  # pitch
    np.testing.assert_allclose(motion(gamepad.input2action()), [0, 0, 0, 1, 0, 0], atol=1e-4)
    pad.release("leftshoulder")  # back to translation with the same stick
    np.testing.assert_allclose(motion(gamepad.input2action()), [-1, 0, 0, 0, 0, 0], atol=1e-4)
    assert not gamepad.state.rotation_mode


def test_deadzone_and_scaling(lift_env: Any, pad: VirtualPad) -> None:
    gamepad = make_gamepad(lift_env, deadzone=0.2)
    pad.set_stick("left", 0.15, 0.0)
    np.testing.assert_allclose(motion(gamepad.input2action()), np.zeros(6), atol=1e-9)
    assert not gamepad.state.has_input
    pad.set_stick("left", 0.6, 0.0)  # (0.6 - 0.2) / 0.8
    assert motion(gamepad.input2action())[1] == pytest.approx(0.5, abs=1e-3)
    assert gamepad.state.has_input


def test_outputs_are_clipped(lift_env: Any, pad: VirtualPad) -> None:
    gamepad = make_gamepad(lift_env, pos_sensitivity=4.0, rot_sensitivity=4.0)
    pad.set_stick("left", 0.8, 0.0)
    pad.set_stick("right", -0.8, 0.0)
    action = motion(gamepad.input2action())
    assert action[1] == 1.0
    assert action[5] == 1.0
    assert np.all(np.abs(action) <= 1.0)


def test_inversion(lift_env: Any, pad: VirtualPad) -> None:
    gamepad = make_gamepad(lift_env, invert={"x", "z"})
    pad.set_stick("left", 0.0, 1.0)
    pad.set_stick("right", 0.0, 1.0)
    np.testing.assert_allclose(motion(gamepad.input2action())[:3], [1, 0, -1], atol=1e-4)


def test_gripper_close_open_toggle(lift_env: Any, pad: VirtualPad) -> None:
    gamepad = make_gamepad(lift_env)

    def gripper() -> int:
        action = gamepad.input2action()
        assert action is not None
        return int(action["right_gripper"][0])

    assert gripper() == -1
    pad.press("x")
    assert gripper() == 1
    pad.release("x")
    assert gripper() == 1
    pad.press("x")  # closing a closed gripper keeps it closed
    assert gripper() == 1
    pad.release("x")
    pad.press("y")
    assert gripper() == -1
    pad.release("y")
    assert gripper() == -1
    pad.press("rightshoulder")
    assert gripper() == 1
    assert gamepad.state.gripper == 1.0
    pad.release("rightshoulder")
    assert gripper() == 1  # a release is not a toggle
    pad.press("rightshoulder")
    assert gripper() == -1


def test_start_resets_like_robosuite(lift_env: Any, pad: VirtualPad) -> None:
    gamepad = make_gamepad(lift_env)
    pad.press("x")
    assert gamepad.input2action() is not None
    pad.press("start")
    assert gamepad.input2action() is None
    assert gamepad.input2action() is None  # stays reset until the next episode starts
    assert gamepad.reset_requested
    assert not gamepad.episode_end_requested
    pad.release("start")
    gamepad.start_control()
    action = gamepad.input2action()
    assert action is not None
    assert action["right_gripper"].tolist() == [-1]  # internal state reset, as robosuite does
    assert not gamepad.reset_requested


def test_back_requests_episode_end(lift_env: Any, pad: VirtualPad) -> None:
    gamepad = make_gamepad(lift_env)
    assert gamepad.input2action() is not None
    pad.press("back")
    assert gamepad.input2action() is None
    assert gamepad.episode_end_requested
    gamepad.start_control()
    assert not gamepad.episode_end_requested
    assert gamepad.input2action() is not None  # a held Back is not a new press


def test_start_pressed_during_reset_does_not_end_next_episode(lift_env: Any) -> None:
    with VirtualPad() as pad:
        gamepad = make_gamepad(lift_env)
        pad.press("start")
        pygame.event.pump()  # SDL samples the virtual pad when events are pumped
        pad.release("start")
        pygame.event.pump()
        assert pygame.event.peek(pygame.CONTROLLERBUTTONDOWN)
        gamepad.start_control()  # the queued press belongs to the previous episode
        assert gamepad.input2action() is not None


def test_motion_is_zero_before_start_control(lift_env: Any) -> None:
    with VirtualPad() as pad:
        gamepad = Gamepad(lift_env)
        pad.set_stick("left", 1.0, 0.0)
        gamepad.poll()
        assert not gamepad.state.has_input
        gamepad.start_control()
        assert gamepad.state.has_input


def test_state_is_typed_and_frozen(lift_env: Any) -> None:
    with VirtualPad() as pad:
        gamepad = make_gamepad(lift_env)
        pad.set_stick("left", 0.0, 1.0)
        gamepad.poll()
        state = gamepad.state
        assert isinstance(state, GamepadState)
        assert state.translation.shape == (3,)
        assert state.translation[0] == pytest.approx(-1.0, abs=1e-4)
        assert state.connected and not state.rotation_mode
        with pytest.raises(ValueError):
            state.translation[0] = 0.0
        with pytest.raises(AttributeError):
            state.gripper = 1.0  # type: ignore[misc]


def test_dpad_switches_arm_and_robot(lift_env: Any, pad: VirtualPad) -> None:
    gamepad = make_gamepad(lift_env)
    pad.set_hat(1, 0)
    gamepad.poll()
    assert gamepad.active_arm_index == 0  # one arm: next arm wraps around to itself
    pad.set_hat(0, 1)
    gamepad.poll()
    assert gamepad.active_robot == 0


def test_unplug_and_replug(lift_env: Any, caplog: pytest.LogCaptureFixture) -> None:
    first = VirtualPad()
    gamepad = make_gamepad(lift_env)
    first.set_stick("left", 0.0, 1.0)
    assert motion(gamepad.input2action())[0] == pytest.approx(-1.0, abs=1e-4)

    caplog.set_level(logging.INFO, logger="robosuite_sa")
    first.detach()
    for _ in range(5):  # the control loop keeps running, with zero motion and no exception
        action = gamepad.input2action()
        assert action is not None
        np.testing.assert_array_equal(motion(action), np.zeros(6))
        assert not gamepad.state.connected
    warnings = [r for r in caplog.records if r.levelno == logging.WARNING]
    assert len(warnings) == 1
    assert "zero motion" in warnings[0].getMessage()

    with VirtualPad("f310_xinput") as second:  # any pad resumes control
        second.set_stick("left", 1.0, 0.0)
        assert motion(gamepad.input2action())[1] == pytest.approx(1.0, abs=1e-4)
        assert gamepad.connected and gamepad.backend == "joystick"
    np.testing.assert_array_equal(motion(gamepad.input2action()), np.zeros(6))
    assert len([r for r in caplog.records if r.levelno == logging.WARNING]) == 2  # 2nd unplug


def test_process_event_without_pump(lift_env: Any, caplog: pytest.LogCaptureFixture) -> None:
    with VirtualPad("f310_xinput") as pad:
        gamepad = make_gamepad(lift_env)
        Event = pygame.event.Event
        profile = get_profile("f310_xinput")
        gamepad.process_event(
            Event(pygame.JOYAXISMOTION, instance_id=pad.instance_id, axis=1, value=-1.0)
        )
        assert gamepad.state.translation[0] == -1.0
        # Another pad's events are not ours.
        gamepad.process_event(
            Event(pygame.JOYAXISMOTION, instance_id=pad.instance_id + 99, axis=0, value=1.0)
        )
        assert gamepad.state.translation[1] == 0.0
        x_button = profile.buttons["x"]
        gamepad.process_event(
            Event(pygame.JOYBUTTONDOWN, instance_id=pad.instance_id, button=x_button)
        )
        assert gamepad.grasp
        gamepad.process_event(
            Event(pygame.JOYHATMOTION, instance_id=pad.instance_id, hat=0, value=(0, 0))
        )
        gamepad.process_event(Event(pygame.USEREVENT, code=1))  # unrelated events are ignored
        caplog.set_level(logging.WARNING, logger="robosuite_sa")
        gamepad.process_event(Event(pygame.JOYDEVICEREMOVED, instance_id=pad.instance_id))
        assert not gamepad.connected
        assert not gamepad.state.has_input
        assert len(caplog.records) == 1
        gamepad.process_event(Event(pygame.JOYDEVICEADDED, device_index=pad.device_index))
        assert gamepad.connected


def test_no_pad_lists_what_sdl_sees(lift_env: Any) -> None:
    with pytest.raises(GamepadNotFound, match="sees no joysticks"):
        Gamepad(lift_env)
    with VirtualPad(), pytest.raises(GamepadNotFound) as info:
        Gamepad(lift_env, GamepadConfig(index=1))
    assert "sees 1 joystick(s)" in str(info.value)
    assert "'Virtual Controller'" in str(info.value)
    assert "game controller" in str(info.value)


def nonzero(requests: list[tuple[int, int]]) -> list[tuple[int, int]]:
    return [r for r in requests if r != (0, 0)]  # SDL sends (0, 0) when a pulse expires


@pytest.mark.parametrize("layout", [None, "f710_xinput"], ids=["controller", "f710_xinput"])
def test_rumble_on_goal_change_and_confidence(lift_env: Any, layout: str | None) -> None:
    with VirtualPad(layout, rumble=True) as pad:
        gamepad = make_gamepad(lift_env, rumble=True, rumble_threshold=0.8)
        assert not gamepad.notify_belief([1 / 3, 1 / 3, 1 / 3])  # no leader yet
        assert not gamepad.notify_belief([0.5, 0.3, 0.2])  # first leader: no change to report
        assert not gamepad.notify_belief(np.array([0.52, 0.3, 0.18]))
        assert gamepad.notify_belief([0.2, 0.6, 0.2])  # leader changed
        assert not gamepad.notify_belief([0.2, 0.62, 0.18])
        assert gamepad.notify_belief([0.05, 0.9, 0.05])  # became confident
        assert not gamepad.notify_belief([0.05, 0.92, 0.03])  # still confident: no new pulse
        assert not gamepad.notify_belief([0.5, 0.5])  # new goal set: tracking restarts
        assert len(nonzero(pad.rumble_requests)) == 2


def test_rumble_off_by_default_and_ignored_without_motors(lift_env: Any) -> None:
    with VirtualPad(rumble=True) as pad:
        gamepad = make_gamepad(lift_env)
        assert not gamepad.notify_belief([0.1, 0.9])
        assert pad.rumble_requests == []
    with VirtualPad(rumble=False):  # SDL reports rumble as unsupported: silently ignored
        gamepad = make_gamepad(lift_env, rumble=True)
        gamepad.notify_belief([0.5, 0.3, 0.2])
        assert not gamepad.notify_belief([0.05, 0.9, 0.05])
    with VirtualPad("f310_xinput", rumble=True) as pad:  # profile says: no motors
        gamepad = make_gamepad(lift_env, rumble=True)
        assert not gamepad.notify_belief([0.05, 0.9, 0.05])
        assert pad.rumble_requests == []


@pytest.mark.parametrize(
    "belief", [[], [[0.5, 0.5]], [0.5, float("nan")]], ids=["empty", "2d", "nan"]
)
@pytest.mark.parametrize("rumble", [False, True], ids=["rumble-off", "rumble-on"])
def test_notify_belief_rejects_bad_input(lift_env: Any, belief: Any, rumble: bool) -> None:
    with VirtualPad():
        gamepad = make_gamepad(lift_env, rumble=rumble)
        with pytest.raises(InvalidInput):
            gamepad.notify_belief(belief)


def test_virtual_pad_validates_and_detaches_once() -> None:
    pad = VirtualPad()
    with pytest.raises(InvalidInput):
        pad.set_stick("left", 1.5, 0.0)
    with pytest.raises(ValueError, match="allowed: left, right"):
        pad.set_stick("middle", 0.0, 0.0)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="allowed: a, b, x"):
        pad.press("turbo")
    assert pad.attached
    pad.press("a")
    pad.set_trigger("left", 1.0)
    pad.center()
    assert pad.attached
    pad.detach()
    pad.detach()
    assert not pad.attached
    assert pygame.joystick.get_count() == 0


@pytest.mark.parametrize("layout", LAYOUTS, ids=LAYOUT_IDS)
def test_virtual_pad_center_releases_everything(lift_env: Any, layout: str | None) -> None:
    with VirtualPad(layout) as pad:
        gamepad = make_gamepad(lift_env)
        pad.set_stick("left", 1.0, 0.0)
        pad.press("leftshoulder")
        pad.set_trigger("right", 1.0)
        pad.set_hat(1, 1)
        gamepad.poll()
        assert gamepad.state.has_input and gamepad.state.rotation_mode
        pad.center()
        gamepad.poll()
        assert not gamepad.state.has_input and not gamepad.state.rotation_mode


def test_virtual_pad_survives_pygame_quit() -> None:
    pad = VirtualPad()
    pygame.quit()
    assert not pad.attached
    pad.detach()  # no crash on a handle SDL already freed


def test_headless_import_needs_no_display_and_prints_nothing() -> None:
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    for key in ("PYNPUT_BACKEND", "SDL_VIDEODRIVER", "PYGAME_HIDE_SUPPORT_PROMPT"):
        env.pop(key, None)
    code = "import robosuite_sa.devices as d; print(d.Gamepad.__name__)"
    result = subprocess.run(
        [sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=120
    )
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip().splitlines()[-1] == "Gamepad"
    assert "hid" not in result.stdout
    assert "pygame" not in result.stdout.lower()


def test_levels_survive_another_consumer_draining_the_queue(lift_env: Any) -> None:
    with VirtualPad("f310_xinput") as pad:
        gamepad = make_gamepad(lift_env)
        pad.press("leftshoulder")
        pad.set_stick("right", 1.0, 0.0)
        pygame.event.pump()
        pygame.event.get()  # e.g. a viewer's own event loop takes every event, ours included
        assert not pygame.event.peek(pygame.JOYAXISMOTION)
        action = gamepad.input2action()
        assert gamepad.state.rotation_mode  # a held LB is read from the pad's state
        np.testing.assert_allclose(motion(action), [0, 0, 0, 0, 0, -1], atol=1e-4)
        pad.press("x")
        pygame.event.pump()
        pygame.event.get()
        gamepad.poll()
        assert gamepad.grasp  # a press whose event was taken is still seen while held


@pytest.mark.sim
def test_dpad_switches_between_two_robots() -> None:
    from helpers import make_env

    env = make_env("TwoArmLift", robots=["Panda", "Panda"])
    try:
        with VirtualPad() as pad:
            gamepad = make_gamepad(env)
            pad.press("x")  # close robot 0's gripper
            gamepad.poll()
            pad.release("x")
            pad.press("dpup")
            gamepad.poll()
            assert gamepad.active_robot == 1
            assert gamepad.grasp_states == [[True], [False]]  # per-robot grasp, as robosuite keeps
            pad.release("dpup")
            pad.press("dpdown")
            gamepad.poll()
            assert gamepad.active_robot == 0
    finally:
        env.close()
