"""--device sim: the simulated operator's actions go through the virtual pad and come back as
the pad's code reads a person's sticks."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

pytestmark = pytest.mark.usefixtures("quit_pygame")


def test_actions_come_back_through_sdl_within_the_sticks_reach() -> None:
    from robosuite_sa.devices import VirtualPad
    from robosuite_sa.render.window import Window
    from robosuite_sa.session.controls import SessionGamepad
    from robosuite_sa.session.sim import SimPadSource

    Window(256, "test")
    pad = VirtualPad()
    gamepad = SessionGamepad(SimpleNamespace(robots=[SimpleNamespace(arms=["right"])]))
    gamepad.start_control()
    source = SimPadSource.__new__(SimPadSource)  # push() needs the pad only
    source.pad = pad
    rng = np.random.default_rng(0)
    checked = 0
    for _ in range(200):
        action = np.r_[rng.uniform(-0.7, 0.7, 3), 0.0, 0.0, rng.uniform(-0.3, 0.3), 1.0]
        source.push(action)
        gamepad.poll()
        state = gamepad.state
        got = np.r_[state.translation, -state.rotation[2]]
        want = np.r_[action[:3], action[5]]
        inside = np.hypot(action[0], action[1]) <= 1 and np.hypot(action[2], action[5]) <= 1
        if inside:  # the int16 axes' resolution only
            np.testing.assert_allclose(got, want, atol=1e-4)
            checked += 1
        assert gamepad.grasp == (action[-1] > 0)
    assert checked > 150
    # a diagonal push beyond a stick's circle is cut to it, as a person's pad cuts it
    source.push(np.array([0.9, 0.9, 0.0, 0.0, 0.0, 0.0, -1.0]))
    gamepad.poll()
    translation = gamepad.state.translation
    assert np.hypot(translation[0], translation[1]) == pytest.approx(1.0, abs=1e-3)
    assert translation[0] == pytest.approx(translation[1], abs=1e-3)
    pad.detach()
