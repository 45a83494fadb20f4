"""The headless core demo runs and tells the modes apart."""

from __future__ import annotations

import pytest

from robosuite_sa.scripts import core_demo


def test_core_demo_prints_every_mode(capsys) -> None:
    assert core_demo.main(["--goal", "pepper", "--steps", "60"]) == 0
    out = capsys.readouterr().out
    for mode in ("teleop", "learning", "communication", "aligned"):
        assert f"{mode}:" in out
    assert "Approach to 'pepper'" in out


def test_aligned_needs_fewer_inputs_than_learning_in_the_demo() -> None:
    learning = core_demo.run("learning", "salt", 80, seed=0)
    aligned = core_demo.run("aligned", "salt", 80, seed=0)
    assert aligned.inputs < learning.inputs
    assert aligned.reached_at is not None


def test_core_demo_rejects_an_unknown_goal(capsys) -> None:
    with pytest.raises(SystemExit) as exit_info:
        core_demo.main(["--goal", "ketchup"])
    assert exit_info.value.code == 2
    assert "allowed: salt, pepper, mug" in capsys.readouterr().err


@pytest.mark.parametrize("seed", ["-1", str(2**63)])
def test_core_demo_rejects_a_seed_out_of_range(capsys, seed: str) -> None:
    with pytest.raises(SystemExit) as exit_info:
        core_demo.main(["--seed", seed])
    assert exit_info.value.code == 2
    assert f"--seed must be in the range [0, 2**63), got {seed}" in capsys.readouterr().err
