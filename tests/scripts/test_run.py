"""robosuite's own scripts, run unchanged by robosuite-sa-run, on the plugin's tasks."""

from __future__ import annotations

import json
import shutil
from glob import glob
from pathlib import Path
from typing import Any

import h5py
import imageio.v2 as imageio
import numpy as np
import pytest

from robosuite_sa.devices import Gamepad, VirtualPad
from robosuite_sa.envs import TASKS
from robosuite_sa.envs.oracle import Oracle
from robosuite_sa.run import main, run_module

pytestmark = pytest.mark.usefixtures("quit_pygame")


@pytest.mark.sim
@pytest.mark.render
@pytest.mark.parametrize("task", TASKS)
def test_demo_video_recording_records_each_task(tmp_path: Path, task: str) -> None:
    video = tmp_path / f"{task}.mp4"
    code = main(  # what `robosuite-sa-run` and `python -m robosuite_sa.run` call
        [
            *("robosuite.demos.demo_video_recording", "--environment", task),
            *("--camera", "frontview", "--timesteps", "6", "--height", "64", "--width", "64"),
            *("--video_path", str(video)),
        ]
    )
    assert code == 0
    frames = np.array(imageio.mimread(video))
    assert frames.shape == (6, 64, 64, 3)
    assert frames[0].std() > 10  # a scene, not a blank frame
    assert np.abs(frames[-1].astype(int) - frames[0].astype(int)).max() > 30  # the arm moved


class _Stop(BaseException):
    """Ends robosuite's endless collection loop after the first episode."""


@pytest.mark.sim
def test_collect_human_demonstrations_with_the_gamepad_then_robosuites_playback(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    starts = []
    drive: dict[str, Any] = {}
    original_start, original_input = Gamepad.start_control, Gamepad.input2action

    def start_control(self: Gamepad) -> None:
        starts.append(1)
        if len(starts) > 1:  # the first episode has been gathered into demo.hdf5
            raise _Stop
        original_start(self)
        drive["oracle"] = Oracle(self.env.unwrapped)
        drive["raw"] = self.env.directory  # robosuite's script records to /tmp/<time>

    def input2action(self: Gamepad, *args: Any, **kwargs: Any) -> Any:
        # The operator: the oracle's translation, pushed through the virtual pad's sticks.
        drive["steps"] = drive.get("steps", 0) + 1
        if drive["steps"] > 600:  # robosuite's loop has no horizon: fail, do not hang
            raise AssertionError("no success held for 10 steps within 600 steps")
        act = drive["oracle"].act()
        if self.env.unwrapped.task_phase == "done":
            act = np.zeros(3)  # on the cube: let go of the sticks (robosuite holds 10 steps)
        drive["pad"].set_stick("left", float(act[1]), float(-act[0]))
        drive["pad"].set_stick("right", 0.0, float(act[2]))
        return original_input(self, *args, **kwargs)

    monkeypatch.setattr(Gamepad, "start_control", start_control)
    monkeypatch.setattr(Gamepad, "input2action", input2action)
    with VirtualPad() as pad:
        drive["pad"] = pad
        with pytest.raises(_Stop):
            run_module(
                "robosuite.scripts.collect_human_demonstrations",
                [
                    *("--environment", "ReachCube", "--robots", "Panda", "--device", "gamepad"),
                    *("--directory", str(tmp_path), "--max_fr", "1000"),
                ],
                headless=True,
            )
    shutil.rmtree(drive["raw"], ignore_errors=True)
    (demo,) = glob(str(tmp_path / "*" / "demo.hdf5"))
    with h5py.File(demo, "r") as f:
        assert f["data"].attrs["env"] == "ReachCube"
        (name,) = list(f["data"])
        states = f["data"][name]["states"][()]
        actions = f["data"][name]["actions"][()]
        assert json.loads(f["data"].attrs["env_info"])["robots"] == ["Panda"]
    assert len(states) == len(actions) > 10
    assert np.abs(actions[:5, :3]).max() > 0.5  # the pad drove the arm

    # robosuite's state playback, one pass over the demo's states: the restored states
    # show the task's phases (the last ones, after success, are "done").
    result = run_module(
        "robosuite.scripts.playback_demonstrations_from_hdf5",
        ["--folder", str(Path(demo).parent)],
        headless=True,
        max_frames=len(states),
    )
    assert result.stopped and result.frames == len(states)
    assert result.phases[0] == "reach" and result.phases[-1] == "done"
    assert result.phases.count("done") >= 9  # robosuite records 10 steps after success


def test_the_launcher_rejects_what_it_cannot_run(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit):
        main(["no_such_module.anywhere"])
    assert "no module named 'no_such_module.anywhere'" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["--max-frames", "3", "robosuite.demos.demo_random_action"])
    assert "--max-frames needs --headless" in capsys.readouterr().err
