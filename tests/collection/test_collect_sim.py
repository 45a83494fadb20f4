"""Two sim episodes on ReachCube: the hdf5 layout, env_info, replay, and the streams."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import h5py
import numpy as np
import pytest

from robosuite_sa.collection import (
    DATA_ATTRS,
    DEMO_ATTRS,
    STEP_DATASETS,
    Episode,
    check_hdf5,
    playback_demo,
)

pytestmark = pytest.mark.sim


def test_two_sim_episodes_are_kept_and_gathered(sim_collection: tuple[Path, Any]) -> None:
    directory, report = sim_collection
    assert report.kept == 2
    assert [p.name for p in report.saved] == ["ep_000001.hdf5", "ep_000002.hdf5"]
    assert report.gathered.demos == 2
    assert len(report.durable_s) == 2 and all(s > 0 for s in report.durable_s)
    summary = check_hdf5(directory / "demo.hdf5")
    assert summary.demos == ("demo_1", "demo_2")
    assert summary.env == "ReachCube"
    assert not list(directory.rglob("*.tmp"))


def test_layout_is_robosuites_plus_the_shared_autonomy_streams(
    sim_collection: tuple[Path, Any],
) -> None:
    directory, _ = sim_collection
    with h5py.File(directory / "demo.hdf5", "r") as f:
        data = f["data"]
        for attr in DATA_ATTRS:
            assert attr in data.attrs, attr
        assert data.attrs["env"] == "ReachCube"
        assert set(data.keys()) == {"demo_1", "demo_2"}
        total = 0
        for name in data:
            demo = data[name]
            for attr in DEMO_ATTRS:
                assert attr in demo.attrs, (name, attr)
            assert demo.attrs["model_file"].startswith("<mujoco")
            assert demo.attrs["mode"] == "aligned"
            assert demo.attrs["operator"] == "sim"
            assert json.loads(demo.attrs["assist_config"])["mode"] == "aligned"
            assert bool(demo.attrs["success"]) is True
            steps = len(demo["actions"])
            assert demo.attrs["num_samples"] == steps
            total += steps
            for dataset in STEP_DATASETS:
                assert len(demo[dataset]) == steps, (name, dataset)
            # time + qpos + qvel of ReachCube/Panda, with the phase in one extra joint
            assert demo["states"].shape[1] == 60
            assert demo["actions"].shape == (steps, 7)
            assert demo["human_actions"].shape == (steps, 7)
            assert demo["robot_actions"].shape == (steps, 3)
            assert demo["belief"].shape == (steps, 3)
        assert data.attrs["total"] == total
        seeds = {int(data[n].attrs["seed"]) for n in data}
        assert len(seeds) == 2  # each attempt resets the env's rng with its own seed


def test_every_dataset_the_layout_names_is_written() -> None:
    assert set(STEP_DATASETS) <= set(Episode.__dataclass_fields__)


def test_belief_streams_name_their_goals(sim_collection: tuple[Path, Any]) -> None:
    directory, _ = sim_collection
    with h5py.File(directory / "demo.hdf5", "r") as f:
        demo = f["data/demo_1"]
        names = demo["goal_names"].asstr()[()]
        belief = demo["belief"][()]
        np.testing.assert_array_equal(names[0], ["red", "blue", "green"])
        np.testing.assert_allclose(belief.sum(axis=1), 1.0, atol=1e-9)
        by_phase = json.loads(demo["belief"].attrs["goal_names_by_phase"])
        assert by_phase["reach"] == ["red", "blue", "green"]
        phases = demo["phase"].asstr()[()]
        assert phases[0] == "reach" and set(phases) <= {"reach", "done"}
        assert set(demo["intended_goal"].asstr()[()]) == {"green"}
        assert names[-1][int(np.argmax(belief[-1]))] == "green"  # the belief found the goal
        alpha = demo["alpha"][()]
        assert np.all((alpha >= 0.0) & (alpha <= 1.0))
        # Assistance changed the translation: executed and human actions differ somewhere,
        # while the gripper is the operator's alone.
        actions, human = demo["actions"][()], demo["human_actions"][()]
        assert np.abs(actions[:, :3] - human[:, :3]).max() > 1e-3
        np.testing.assert_array_equal(actions[:, 6], human[:, 6])


@pytest.mark.render  # robosuite.make's default flags make the offscreen renderer
def test_env_info_makes_the_env_after_importing_robosuite_sa(
    sim_collection: tuple[Path, Any],
) -> None:
    import robosuite

    import robosuite_sa  # noqa: F401

    directory, _ = sim_collection
    with h5py.File(directory / "demo.hdf5", "r") as f:
        env_info = json.loads(f["data"].attrs["env_info"])
        env_args = json.loads(f["data"].attrs["env_args"])  # robomimic's
    assert env_info["env_name"] == "ReachCube" and env_info["robots"] == ["Panda"]
    assert env_args["env_name"] == "ReachCube" and env_args["type"] == 1
    env = robosuite.make(**env_info)  # exactly the call, default flags
    try:
        assert type(env).__name__ == "ReachCube"
        assert env.action_dim == 7
    finally:
        env.close()


@pytest.mark.parametrize("use_actions", [True, False], ids=["actions", "states"])
def test_replaying_reproduces_the_recorded_states(
    sim_collection: tuple[Path, Any], playback_env: Any, use_actions: bool
) -> None:
    directory, _ = sim_collection
    with h5py.File(directory / "demo.hdf5", "r") as f:
        for name in ("demo_1", "demo_2"):
            result = playback_demo(
                playback_env, f["data"][name], use_actions=use_actions, name=name
            )
            assert result.steps == len(f["data"][name]["actions"])
            assert result.max_divergence <= 1e-6, result
            assert result.replayed_success


def test_robosuites_own_playback_idiom_replays_exactly(
    sim_collection: tuple[Path, Any], playback_env: Any
) -> None:
    """The loop of robosuite's playback_demonstrations_from_hdf5.py --use-actions, verbatim."""
    directory, _ = sim_collection
    env = playback_env
    with h5py.File(directory / "demo.hdf5", "r") as f:
        ep = "demo_2"
        model_xml = f[f"data/{ep}"].attrs["model_file"]
        env.reset()
        xml = env.edit_model_xml(model_xml)
        env.reset_from_xml_string(xml)
        env.sim.reset()
        states = f[f"data/{ep}/states"][()]
        env.sim.set_state_from_flattened(states[0])
        env.sim.forward()
        actions = np.array(f[f"data/{ep}/actions"][()])
        worst = 0.0
        for j, action in enumerate(actions):
            env.step(action)
            if j < len(actions) - 1:
                state_playback = env.sim.get_state().flatten()
                worst = max(worst, float(np.abs(states[j + 1] - state_playback).max()))
    assert worst <= 1e-6


def test_playback_cli_reports_the_divergence(
    sim_collection: tuple[Path, Any], capsys: pytest.CaptureFixture[str]
) -> None:
    from robosuite_sa.scripts.playback import main

    directory, _ = sim_collection
    assert main([str(directory / "demo.hdf5"), "--demo", "2", "--use-actions"]) == 0
    out = capsys.readouterr().out
    assert "demo_2:" in out and "largest state divergence 0" in out
    assert "demo_1:" not in out
    assert main([str(directory / "demo.hdf5"), "--demo", "7"]) == 2
    assert "has no demo_7" in capsys.readouterr().err


#: The side of the playback video of demo_1, pixels: not the default (256), so that its shape
#: shows that --size was applied.
VIDEO_SIZE = 240


@pytest.fixture(scope="module")
def playback_video(
    sim_collection: tuple[Path, Any], tmp_path_factory: pytest.TempPathFactory
) -> Path:
    """The playback command line's video of demo_1, at :data:`VIDEO_SIZE`."""
    from robosuite_sa.scripts.playback import main

    directory, _ = sim_collection
    video = tmp_path_factory.mktemp("playback") / "demo.mp4"
    size = str(VIDEO_SIZE)
    assert main([str(directory), "--demo", "1", "--video", str(video), "--size", size]) == 0
    return video


@pytest.mark.render
def test_playback_writes_a_video_with_the_recorded_hud(
    sim_collection: tuple[Path, Any], playback_video: Path
) -> None:
    import imageio.v3 as iio

    directory, _ = sim_collection
    frames = iio.imread(playback_video)
    with h5py.File(directory / "demo.hdf5", "r") as f:
        steps = len(f["data/demo_1/actions"])
    assert frames.shape[0] == steps and frames.shape[1:] == (VIDEO_SIZE, VIDEO_SIZE, 3)
    assert frames[:, :20, :20].std() > 0  # the HUD's corner is drawn, not blank


@pytest.mark.render
def test_playback_video_frames_show_the_recorded_states(
    sim_collection: tuple[Path, Any], playback_env: Any, playback_video: Path, tmp_path: Path
) -> None:
    """Each frame agrees with a fresh render of the recorded state it shows (outside the
    HUD), and the arm's motion shows: a frozen or noisy video fails. Inside the HUD it shows
    the belief recorded at that step."""
    import copy

    import imageio.v3 as iio
    from frame_reference import hud_mask, hud_panel_errors, mad, reference_frames, snapshot

    from robosuite_sa.collection.demo_playback import _reset_to_demo, hud_at, set_state
    from robosuite_sa.render import BeliefOverlay

    directory, _ = sim_collection
    size = VIDEO_SIZE
    video = iio.imread(playback_video)
    overlay = BeliefOverlay()
    with h5py.File(directory / "demo.hdf5", "r") as f:
        group = f["data/demo_1"]
        _reset_to_demo(playback_env, group)
        snaps, eef = [], []
        for state in group["states"][()]:
            set_state(playback_env, state)
            snaps.append(snapshot(playback_env.sim))
            eef.append(playback_env.eef_pos())
        huds = [hud_at(group, t) for t in range(len(snaps))]
        keep = [hud_mask(video.shape[1:], overlay.layout(video.shape[1:], h).panel) for h in huds]
        recorded_belief = group["belief"][()]
    model = copy.copy(playback_env.sim.model._model)
    refs = reference_frames(model, snaps, "frontview", size, tmp_path)
    assert len(video) == len(refs)
    travel = np.linalg.norm(np.array(eef) - eef[0], axis=1)
    assert travel.max() > 0.05  # m
    errors = np.array([mad(v, r, k) for v, r, k in zip(video, refs, keep, strict=True)])
    assert errors.max() < 3.0, errors.round(2)
    moved = int(np.argmax(travel))
    assert mad(video[moved], refs[0], keep[moved]) > errors[moved] + 2.0
    # The HUD is the operator's at that step: the uniform prior first, then the belief
    # recorded after the step before; by the end it shows the intended goal.
    np.testing.assert_allclose(huds[0].belief, 1.0 / 3.0)
    np.testing.assert_allclose(huds[-1].belief, recorded_belief[-2])
    assert huds[-1].goal_names[int(np.argmax(huds[-1].belief))] == "green"
    # Inside the panel, each frame shows that HUD (drawn on the reference render), and not
    # the prior's once the belief has moved away from it.
    shown, wrong, far = hud_panel_errors(video, refs, huds, keep, overlay)
    assert shown.max() < 4.0, shown.round(2)  # measured 2.1: the mp4's loss on text
    assert wrong > shown[far] + 3.0  # measured 8.3 against 2.1
