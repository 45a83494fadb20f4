"""robosuite-sa-teleop: the display check, and its loop run headless (SDL's dummy driver; the
window on a real X server: tests/test_window.py)."""

from __future__ import annotations

import numpy as np
import pygame
import pytest
from helpers import make_env

import robosuite_sa  # noqa: F401
from robosuite_sa import AssistConfig, SharedAutonomyWrapper
from robosuite_sa.render.live import live_view
from robosuite_sa.render.window import Window
from robosuite_sa.scripts import teleop

pytestmark = pytest.mark.usefixtures("quit_pygame")


def test_without_a_display_it_says_so_and_exits_non_zero(monkeypatch, capsys) -> None:
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    assert teleop.main(["--task", "seasoning"]) != 0
    assert "needs a display" in capsys.readouterr().err


def test_unknown_device_lists_the_allowed(capsys) -> None:
    with pytest.raises(SystemExit):
        teleop.parse_args(["--device", "spacemouse"])
    assert "allowed: gamepad, keyboard" in capsys.readouterr().err


@pytest.fixture(scope="module")
def wrapper():
    env = make_env("ReachCube", has_offscreen_renderer=True, ignore_done=True, layout=0)
    return SharedAutonomyWrapper(env, AssistConfig.paper("teleop"))


@pytest.mark.sim
@pytest.mark.render
def test_keyboard_loop_moves_the_robot_and_resets(wrapper) -> None:
    window = Window(64, "test")
    surface = window.surface
    wrapper.reset()
    view = live_view(wrapper, window, camera="frontview")
    keys = teleop.KeyboardInput(wrapper.env.action_dim)
    keys.process_event(pygame.event.Event(pygame.KEYDOWN, key=pygame.K_UP))
    start = wrapper.env.eef_pos()
    first = wrapper.render_frame("frontview", 64, 64)
    stats = teleop.run_loop(wrapper, keys, view, max_steps=10, realtime=False)
    assert stats.steps == 10
    assert wrapper.env.eef_pos()[0] - start[0] > 0.02  # Up moves +x
    # The window shows the camera at the last step: the same frame a render of that state
    # gives again, and not the first one (the arm moved).
    shown = pygame.surfarray.array3d(surface).swapaxes(0, 1)
    np.testing.assert_array_equal(shown, wrapper.render_frame("frontview", 64, 64))
    changed = np.abs(shown.astype(int) - first).max(axis=-1) > 30
    assert changed.sum() > 20  # pixels; measured 107 of 4096 for 10 steps of Up
    # Through SDL's queue, as in the app: the loop reads it after start().
    pygame.event.post(pygame.event.Event(pygame.KEYUP, key=pygame.K_UP))
    pygame.event.post(pygame.event.Event(pygame.KEYDOWN, key=pygame.K_r))
    stats = teleop.run_loop(wrapper, keys, view, max_steps=2, realtime=False)
    assert stats.resets == 1
    keys.process_event(pygame.event.Event(pygame.KEYDOWN, key=pygame.K_ESCAPE))
    assert keys.action() is None and keys.quit_requested
    view.close()


@pytest.mark.sim
@pytest.mark.render
def test_gamepad_loop_through_the_sdl_virtual_pad(wrapper) -> None:
    from robosuite_sa.devices import Gamepad, VirtualPad

    wrapper.reset()
    with VirtualPad() as pad, live_view(wrapper, Window(64, "test"), camera="frontview") as view:
        source = teleop.GamepadInput(wrapper.env, Gamepad(wrapper.env))
        pad.set_stick("left", 0.0, 1.0)
        start = wrapper.env.eef_pos()
        stats = teleop.run_loop(wrapper, source, view, max_steps=8, realtime=False)
        assert stats.steps == 8
        moved = wrapper.env.eef_pos() - start
        assert np.linalg.norm(moved) > 0.02
        # Back, pressed while the loop runs, quits the app.
        calls = []
        read = source.action

        def press_back_after_three(hud):  # every source takes the HUD (None in teleop)
            calls.append(None)
            if len(calls) == 3:
                pad.press("back")
            return read(hud)

        source.action = press_back_after_three
        stats = teleop.run_loop(wrapper, source, view, max_steps=50, realtime=False)
        assert source.quit_requested
        assert stats.steps == 2 and stats.resets == 0
