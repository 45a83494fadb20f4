"""One episode collected through the real SDL input path, with a virtual pad."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import h5py
import numpy as np
import pytest

from robosuite_sa.collection import (
    CollectionSettings,
    Collector,
    GamepadSource,
    check_hdf5,
    playback_demo,
)
from robosuite_sa.devices import Gamepad, VirtualPad

pytestmark = [pytest.mark.sim, pytest.mark.usefixtures("quit_pygame")]


class ScriptedPad(GamepadSource):
    """The gamepad source, moving the virtual pad before each read as a person would."""

    def __init__(self, env: Any, gamepad: Gamepad, pad: VirtualPad) -> None:
        super().__init__(env, gamepad)
        self.pad = pad
        self.reads = 0

    def action(self, hud: Any) -> Any:
        self.reads += 1
        n, pad = self.reads, self.pad
        if n == 1:
            pad.set_stick("left", 0.0, 1.0)  # push away from the camera: -x
        elif n == 6:
            pad.set_stick("left", 0.0, 0.0)
            pad.press("x")  # close the gripper
        elif n == 8:
            pad.release("x")  # a tap: the previous read pumped the press
        elif n == 10:
            pad.press("back")  # stop and save
        return super().action(hud)


def test_a_gamepad_episode_is_saved_on_back_and_replays(
    tmp_path: Path, reach_env: tuple[Any, str], playback_env: Any
) -> None:
    env, env_info = reach_env
    settings = CollectionSettings(
        task="ReachCube", mode="communication", device="gamepad", keep="all", window=False
    )
    with VirtualPad() as pad:
        source = ScriptedPad(env, Gamepad(env), pad)
        collector = Collector(tmp_path / "pad", settings, source=source, env=env, env_info=env_info)
        outcome = collector.run_episode()
        assert outcome.reason == "save"
        assert outcome.steps == 9  # Back at the 10th read ends it before a 10th step
        result = collector.gather()
    assert result.demos == 1  # unsuccessful, kept by keep=all
    check_hdf5(tmp_path / "pad" / "demo.hdf5")
    with h5py.File(tmp_path / "pad" / "demo.hdf5", "r") as f:
        demo = f["data/demo_1"]
        assert demo.attrs["operator"] == "gamepad"
        assert demo.attrs["mode"] == "communication"
        assert not demo.attrs["success"]
        human = demo["human_actions"][()]
        np.testing.assert_allclose(human[:5, :3], [[-1.0, 0.0, 0.0]] * 5, atol=1e-4)
        np.testing.assert_array_equal(human[:5, 6], -1.0)  # open until X
        np.testing.assert_array_equal(human[5:, 6], 1.0)  # closed after the tap
        np.testing.assert_array_equal(demo["actions"][:, 6], human[:, 6])
        replay = playback_demo(playback_env, demo, use_actions=True)
    assert replay.max_divergence <= 1e-6


def test_start_discards_the_episode(tmp_path: Path, reach_env: tuple[Any, str]) -> None:
    env, env_info = reach_env
    settings = CollectionSettings(task="ReachCube", mode="aligned", device="gamepad")

    class PressStart(GamepadSource):
        reads = 0

        def action(self, hud: Any) -> Any:
            self.reads += 1
            if self.reads == 3:
                pad.press("start")
            return super().action(hud)

    with VirtualPad() as pad:
        collector = Collector(
            tmp_path / "pad",
            settings,
            source=PressStart(env, Gamepad(env)),
            env=env,
            env_info=env_info,
        )
        outcome = collector.run_episode()
    assert outcome.reason == "discard" and outcome.path is None
    assert not list((tmp_path / "pad" / "episodes").iterdir())
