"""A replay of a collected episode's operator actions, reseeded as it was, is that episode."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import h5py
import numpy as np
import pytest

from robosuite_sa import AssistConfig, SharedAutonomyWrapper, loop
from robosuite_sa.collection import RecordingWrapper, list_episode_files, load_settings
from robosuite_sa.sources import ReplaySource

pytestmark = pytest.mark.sim


def test_replaying_the_human_actions_reproduces_the_episode(
    tmp_path: Path, sim_collection: tuple[Path, Any], reach_env: tuple[Any, str]
) -> None:
    directory, _ = sim_collection
    settings = load_settings(directory)  # as the session recorded them
    for _, path in list_episode_files(directory / "episodes"):
        with h5py.File(path, "r") as f:
            group = f["episode"]
            if group.attrs["success"]:  # a successful one: its replay must end as it did
                human, executed = group["human_actions"][()], group["actions"][()]
                seed, success = int(group.attrs["seed"]), bool(group.attrs["success"])
                break
    else:
        pytest.fail("the sim collection holds no successful episode")
    env, _ = reach_env
    config = AssistConfig.preset(settings.preset, settings.mode)
    wrapper = SharedAutonomyWrapper(RecordingWrapper(env, str(tmp_path)), config)
    replayed: list[np.ndarray] = []
    result = loop.run(
        wrapper,
        ReplaySource(human),
        horizon=settings.horizon,
        seed=seed,
        success_hold=settings.success_hold,
        on_step=lambda step: replayed.append(step.info["assist"]["executed_action"]),
    )
    assert success and result.success and result.ended == "success"
    assert result.steps == len(human)
    np.testing.assert_array_equal(np.array(replayed), executed)  # the same blended actions
    # without the hold's end, the replay runs out of actions and saves
    result = loop.run(wrapper, ReplaySource(human), horizon=None, seed=seed, success_hold=None)
    assert (result.steps, result.success, result.ended) == (len(human), True, "save")
