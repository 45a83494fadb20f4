"""The LeRobot export, read back through lerobot's own ``LeRobotDataset``.

Every frame is compared with the step of ``demo.hdf5`` it came from (states through the
env's own positions at the recorded state, not through the observables that made them;
actions and the shared-autonomy streams as recorded), and the video frames with renders of
the recorded states made by MuJoCo's own renderer in a fresh process.
"""

from __future__ import annotations

import copy
import json
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import h5py
import numpy as np
import pytest

from robosuite_sa.collection.demo_playback import reset_to_model, set_state
from robosuite_sa.collection.export import make_env_from_env_args
from robosuite_sa.collection.lerobot_export import (
    ACTION_NAMES,
    DEFAULT_CAMERA,
    DEFAULT_SIZE,
    load_lerobot_dataset_class,
)
from robosuite_sa.collection.schema import demo_sort_key
from robosuite_sa.scripts.collect import main

pytestmark = [pytest.mark.sim, pytest.mark.render]

REPO_ID = "robosuite-sa/reach"


@pytest.fixture(scope="module")
def exported(
    sim_collection: tuple[Path, Any], tmp_path_factory: pytest.TempPathFactory
) -> tuple[Path, Path]:
    """The sim collection's demo.hdf5 and its LeRobot export (the command line's defaults),
    into a directory whose parents do not exist yet (the export creates them)."""
    directory, _ = sim_collection
    out = tmp_path_factory.mktemp("lerobot") / "new" / "deeper" / "reach"
    assert main(["export", str(directory / "demo.hdf5"), "--lerobot", str(out)]) == 0
    return directory / "demo.hdf5", out


def test_a_missing_parent_is_created_as_the_other_apps_do(exported: tuple[Path, Path]) -> None:
    """The LeRobot case of test_export_faults.py's test of that name, on this module's export:
    the parents are made, and only the dataset is left in them (no temporary directory)."""
    _, out = exported
    assert out.exists() and sorted(p.name for p in out.parent.iterdir()) == [out.name]


def test_a_full_disk_says_no_space_left_and_leaves_nothing(
    sim_collection: tuple[Path, Any],
    mount_tmpfs: Callable[..., Path],
    capsys: pytest.CaptureFixture[str],
) -> None:
    """The LeRobot case of test_export_faults.py's test of that name (here, with the other
    tests that import lerobot)."""
    from robosuite_sa.errors import EXIT_NO_SPACE

    directory, _ = sim_collection
    full = mount_tmpfs("full", "size=64k")
    code = main(["export", str(directory / "demo.hdf5"), "--lerobot", str(full / "dataset")])
    err = capsys.readouterr().err
    assert code == EXIT_NO_SPACE == 74, err
    assert f"robosuite-sa-collect export: error: no space left on {full}" in err
    assert "Traceback" not in err
    assert sorted(p.name for p in full.iterdir()) == []


def _recorded(path: Path) -> tuple[dict[str, Any], list[dict[str, Any]]]:
    """``env_args`` and, per demo in order, its datasets and model attributes."""
    with h5py.File(path, "r") as f:
        env_args = json.loads(f["data"].attrs["env_args"])
        demos = []
        for name in sorted(f["data"], key=demo_sort_key):
            group = f["data"][name]
            demo = {k: group[k][()] for k in group}
            demo["model"] = (group.attrs["model_file"], group.attrs["ep_meta"])
            demos.append(demo)
    return env_args, demos


def _text(value: Any) -> str:
    return value.decode() if isinstance(value, bytes) else str(value)


@pytest.fixture(scope="module")
def replay_env(exported: tuple[Path, Path]) -> Iterator[Any]:
    """An env of the file's ``env_args`` (robomimic's way) to restore its states in; each
    test resets it to a demo's model before using it."""
    env_args, _ = _recorded(exported[0])
    env = make_env_from_env_args(env_args)
    yield env
    env.close()


def test_every_frame_holds_its_recorded_step(exported: tuple[Path, Path], replay_env: Any) -> None:
    demo_path, root = exported
    dataset = load_lerobot_dataset_class()(REPO_ID, root=root)
    _, demos = _recorded(demo_path)
    features = dataset.meta.features
    assert dataset.meta.fps == 20 and dataset.meta.total_episodes == len(demos) == 2
    assert len(dataset) == sum(len(d["actions"]) for d in demos)
    names, goals = features["observation.state"]["names"], features["belief"]["names"]
    assert features["action"]["names"] == features["human_action"]["names"] == list(ACTION_NAMES)
    assert sorted(goals) == ["blue", "green", "red"]
    assert features[f"observation.images.{DEFAULT_CAMERA}"]["shape"] == (DEFAULT_SIZE,) * 2 + (3,)
    env = replay_env
    objects = env._observed_objects()
    columns = {
        "eef": [names.index(f"robot0_eef_pos.{a}") for a in "xyz"],
        **{o: [names.index(f"object_pos.{o}.{a}") for a in "xyz"] for o in objects},
    }
    phase_column = names.index("phase_index")
    seen = set()
    for i in range(len(dataset)):
        item = dataset[i]
        episode, t = int(item["episode_index"]), int(item["frame_index"])
        seen.add((episode, t))
        demo = demos[episode]
        if t == 0:
            reset_to_model(env, *demo["model"])
        set_state(env, demo["states"][t])
        state = item["observation.state"].numpy()
        np.testing.assert_allclose(state[columns["eef"]], env.eef_pos(), rtol=0, atol=1e-6)
        for name, obj in objects.items():
            body = env.sim.model.body_name2id(obj.root_body)
            np.testing.assert_allclose(
                state[columns[name]], env.sim.data.body_xpos[body], rtol=0, atol=1e-6
            )
        phase = _text(demo["phase"][t])
        assert state[phase_column] == env.PHASES.index(phase) and item["phase"] == phase
        assert item["intended_goal"] == _text(demo["intended_goal"][t]) == "green"
        assert item["task"] == "reach the green cube"
        for key, recorded in (
            ("action", "actions"),
            ("human_action", "human_actions"),
            ("robot_action", "robot_actions"),
        ):
            np.testing.assert_array_equal(
                item[key].numpy(), demo[recorded][t].astype(np.float32), err_msg=key
            )
        assert float(item["alpha"]) == np.float32(demo["alpha"][t])
        assert float(item["next.reward"]) == np.float32(demo["rewards"][t])
        assert bool(item["next.done"]) == bool(demo["dones"][t])
        belief = item["belief"].numpy()
        step_goals = [_text(n) for n in demo["goal_names"][t]]
        for name, value in zip(step_goals, demo["belief"][t], strict=True):
            if name:
                assert belief[goals.index(name)] == np.float32(value), (i, name)
        absent = [j for j, g in enumerate(goals) if g not in step_goals]
        assert not belief[absent].any()
        np.testing.assert_allclose(belief.sum(), 1.0, atol=1e-5)
    assert seen == {(e, t) for e, d in enumerate(demos) for t in range(len(d["actions"]))}


def test_a_video_frame_shows_the_scene_at_its_recorded_state(
    exported: tuple[Path, Path], replay_env: Any, tmp_path: Path
) -> None:
    """Each frame of the first episode agrees with a render of its recorded state, and the
    arm's motion shows: a frozen, shifted or blank video fails."""
    from frame_reference import mad, reference_frames, snapshot

    demo_path, root = exported
    dataset = load_lerobot_dataset_class()(REPO_ID, root=root)
    _, demos = _recorded(demo_path)
    demo = demos[0]
    env = replay_env
    reset_to_model(env, *demo["model"])
    snaps, eef = [], []
    for state in demo["states"]:
        set_state(env, state)
        snaps.append(snapshot(env.sim))
        eef.append(env.eef_pos())
    model = copy.copy(env.sim.model._model)
    refs = reference_frames(model, snaps, DEFAULT_CAMERA, DEFAULT_SIZE, tmp_path)
    key = f"observation.images.{DEFAULT_CAMERA}"
    video = [
        (dataset[t][key].permute(1, 2, 0).numpy() * 255).round().astype(np.uint8)
        for t in range(len(snaps))  # the first episode's frames come first
    ]
    assert video[0].shape == refs[0].shape == (DEFAULT_SIZE, DEFAULT_SIZE, 3)
    errors = np.array([mad(v, r) for v, r in zip(video, refs, strict=True)])
    travel = np.linalg.norm(np.array(eef) - eef[0], axis=1)
    moved = int(np.argmax(travel))
    assert travel[moved] > 0.05  # m
    changed = np.abs(refs[moved].astype(np.int16) - refs[0].astype(np.int16)).max(-1) > 40
    assert changed.sum() > 50  # the arm's motion is in view
    assert errors.max() < 4.0, errors.round(2)
    # where the arm moved, the moved frame is its own state's render, not the first one's
    near, far = mad(video[moved], refs[moved], changed), mad(video[moved], refs[0], changed)
    assert far > 3 * near + 10.0, (near, far)
