"""robosuite-sa-demo end to end, headless, with a short horizon."""

from __future__ import annotations

import imageio.v3 as iio
import numpy as np
import pytest

from robosuite_sa.scripts import demo


@pytest.mark.sim
@pytest.mark.render
def test_demo_writes_a_decodable_mp4_with_a_frame_per_step(tmp_path, capsys) -> None:
    code = demo.main(
        ["--task", "seasoning", "--horizon", "12", "--size", "64", "--out", str(tmp_path)]
    )
    assert code == 0
    out = capsys.readouterr().out
    assert "success:" in out and "operator inputs:" in out and "task time:" in out
    video = iio.imread(tmp_path / "seasoning_aligned.mp4")
    assert video.shape == (13, 64, 64, 3)  # the frame after reset, then one per step
    assert video.std() > 5
    still = iio.imread(tmp_path / "seasoning_aligned.png")
    assert still.shape == (64, 64, 3)


@pytest.mark.parametrize(
    ("flag", "value", "allowed"),
    [
        ("--task", "ketchup", "Seasoning, Drink, Utensil, ReachCube"),
        ("--mode", "auto", "teleop, learning, communication, aligned"),
        ("--robot", "Baxter", "Panda, UR5e"),
        ("--camera", "topview", "operatorview, frontview, birdview"),
        ("--preset", "javdani", "paper, reference"),
    ],
)
def test_unknown_names_fail_before_any_simulation(flag, value, allowed, capsys) -> None:
    with pytest.raises(SystemExit) as exit_info:
        demo.parse_args([flag, value])
    assert exit_info.value.code == 2
    err = capsys.readouterr().err
    assert repr(value) in err and allowed in err


def test_names_are_case_insensitive() -> None:
    cfg = demo.parse_args(["--task", "drink", "--mode", "ALIGNED", "--robot", "ur5e"])
    assert (cfg.task, cfg.mode, cfg.robot) == ("Drink", "aligned", "UR5e")


@pytest.mark.sim
@pytest.mark.render
def test_demo_result_counts_inputs_from_the_operator(tmp_path) -> None:
    # A mode that never lets go: every non-zero stick sample counts.
    result = demo.run_demo(
        demo.DemoConfig(task="ReachCube", mode="learning", horizon=10, size=64, out=tmp_path)
    )
    assert result.steps == 10
    assert result.task_time_s == pytest.approx(0.5)
    assert 0 < result.operator_inputs <= 25  # 10 steps of 0.05 s, sampled every 0.02 s
    assert np.isfinite(result.wall_time_s)


@pytest.mark.sim
@pytest.mark.render
def test_the_demo_video_shows_the_arm_where_the_recorded_states_put_it(
    tmp_path, monkeypatch
) -> None:
    """Each mp4 frame agrees with a fresh render of the state it was taken at, the states
    differ (the arm moves many centimetres), and a garbage collection before every frame
    (it may run at any allocation) changes nothing. Inside the HUD, each frame shows the
    belief of its step."""
    import copy
    import gc

    from frame_reference import hud_mask, hud_panel_errors, mad, reference_frames, snapshot

    from robosuite_sa.wrappers import SharedAutonomyWrapper

    original = SharedAutonomyWrapper.render_frame
    snaps, eef, panels, models, cameras = [], [], [], [], set()
    huds, intended, overlays = [], [], []

    def recording_render_frame(self, camera, width=256, height=256, **kw):
        gc.collect()
        cameras.add(camera)
        frame = original(self, camera, width, height, **kw)
        snaps.append(snapshot(self.env.sim))
        eef.append(self.env.eef_pos())
        panels.append(self.overlay.layout(frame.shape, self.hud_state()).panel)
        huds.append(self.hud_state())
        intended.append(self.intended_goal)
        overlays.append(self.overlay)
        if not models:
            models.append(copy.copy(self.env.sim.model._model))
        return frame

    monkeypatch.setattr(SharedAutonomyWrapper, "render_frame", recording_render_frame)
    # What earlier tests left is collected now and frozen, so that the collection before each
    # frame scans only what the demo makes (all of it still collected), not the worker's heap.
    gc.collect()
    gc.freeze()
    try:
        # 25 steps (40 before issue 21): the arm is over 5 cm away and the belief settled.
        result = demo.run_demo(demo.DemoConfig(horizon=25, size=256, out=tmp_path))
    finally:
        gc.unfreeze()
    video = iio.imread(result.video)
    assert len(video) == len(snaps) == result.steps + 1
    travel = np.linalg.norm(np.array(eef) - eef[0], axis=1)
    assert travel.max() > 0.05  # m: the arm moves, so its pixels must
    assert cameras == {"operatorview"}  # the demo's default
    refs = reference_frames(models[0], snaps, "operatorview", 256, tmp_path)
    keep = [hud_mask(video.shape[1:], p) for p in panels]
    errors = np.array([mad(v, r, k) for v, r, k in zip(video, refs, keep, strict=True)])
    assert errors.max() < 3.0, errors.round(2)  # grey levels; the mp4 encoder's loss
    moved = int(np.argmax(travel))
    # The frame where the arm is farthest away shows it there, not where it started.
    assert mad(video[moved], refs[0], keep[moved]) > errors[moved] + 2.0
    # Inside the panel each frame shows the wrapper's belief at that step (drawn on the
    # reference render), not the prior's once it has moved; it ends on the intended goal.
    shown, wrong, far = hud_panel_errors(video, refs, huds, keep, overlays[0])
    assert shown.max() < 4.0, shown.round(2)  # measured 2.3: the mp4's loss on text
    assert wrong > shown[far] + 3.0  # measured 7.7 against 2.2
    np.testing.assert_allclose(huds[0].belief, 1.0 / len(huds[0].goal_names))
    assert huds[-1].goal_names[int(np.argmax(huds[-1].belief))] == intended[-1]
