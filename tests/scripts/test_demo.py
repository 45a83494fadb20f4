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
        ("--camera", "topview", "frontview, birdview"),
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


def test_demo_result_counts_inputs_from_the_operator(tmp_path) -> None:
    # A mode that never lets go: every non-zero stick sample counts.
    result = demo.run_demo(
        demo.DemoConfig(task="ReachCube", mode="learning", horizon=10, size=64, out=tmp_path)
    )
    assert result.steps == 10
    assert result.task_time_s == pytest.approx(0.5)
    assert 0 < result.operator_inputs <= 25  # 10 steps of 0.05 s, sampled every 0.02 s
    assert np.isfinite(result.wall_time_s)
