"""robosuite's own collection loop, unchanged, runs and records an episode with the Gamepad."""

from __future__ import annotations

from collections.abc import Callable
from glob import glob
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from robosuite.scripts.collect_human_demonstrations import (
    collect_human_trajectory,
    gather_demonstrations_as_hdf5,
)
from robosuite.wrappers import DataCollectionWrapper, Wrapper

from robosuite_sa.devices import Gamepad, VirtualPad


class ScriptedOperator(Wrapper):
    """Plays the operator: after each env step it moves the virtual pad as a script says.

    It also makes ``render`` a no-op, since the loop calls it and the env has no window.
    """

    def __init__(self, env: Any, pad: VirtualPad, script: Callable[[int, VirtualPad], None]):
        super().__init__(env)
        self.pad = pad
        self.script = script
        self.steps = 0

    def render(self, **kwargs: Any) -> None:
        return None

    def step(self, action: np.ndarray) -> Any:
        result = self.env.step(action)
        self.steps += 1
        self.script(self.steps, self.pad)
        return result


def operator_script(step: int, pad: VirtualPad) -> None:
    if step == 4:
        pad.set_stick("left", 0.0, 0.0)
        pad.set_stick("right", 0.0, 1.0)  # then up
    elif step == 6:
        pad.press("x")  # close the gripper
    elif step == 8:
        pad.press("back")  # stop and save


@pytest.mark.sim
def test_collect_human_trajectory_records_a_gamepad_episode(
    tmp_path: Path, make_lift: Callable[[], Any]
) -> None:
    raw_dir = tmp_path / "raw"
    with VirtualPad() as pad:
        pad.set_stick("left", 0.0, 1.0)  # push forward (-x) from the first step
        env = ScriptedOperator(
            DataCollectionWrapper(make_lift(), str(raw_dir)), pad, operator_script
        )
        gamepad = Gamepad(env)
        collect_human_trajectory(env, gamepad, "right", max_fr=None, goal_update_mode="target")

    assert env.steps == 8  # the loop stopped on Back, before a 9th step
    assert gamepad.episode_end_requested

    (episode,) = glob(str(raw_dir / "ep_*"))
    state_files = sorted(glob(f"{episode}/state_*.npz"))
    assert state_files
    data = [np.load(path, allow_pickle=True) for path in state_files]
    actions = np.array([info["actions"] for d in data for info in d["action_infos"]])
    states = np.concatenate([d["states"] for d in data])
    assert actions.shape == (8, 7)  # OSC_POSE 6 + gripper 1
    assert len(states) == 9  # the wrapper records the state after every step, and the first
    np.testing.assert_allclose(actions[:3, :3], [[-1.0, 0.0, 0.0]] * 3, atol=1e-4)
    np.testing.assert_allclose(actions[4:, :3], [[0.0, 0.0, 1.0]] * 4, atol=1e-4)
    np.testing.assert_array_equal(actions[:6, 6], -1.0)  # open until X
    np.testing.assert_array_equal(actions[6:, 6], 1.0)  # closed after X
    assert Path(episode, "model.xml").is_file()

    # robosuite's gatherer keeps successful demos only; this one did not lift the cube.
    out_dir = tmp_path / "hdf5"
    out_dir.mkdir()
    gather_demonstrations_as_hdf5(str(raw_dir), str(out_dir), "{}")
    assert (out_dir / "demo.hdf5").is_file()
