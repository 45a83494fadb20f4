"""Signals during a collection say what happened; API misuse gets a message that says what
was wrong (a closed Gymnasium env, an OSC_POSE controller with absolute input)."""

from __future__ import annotations

import os
import re
import signal
import time
from pathlib import Path
from typing import Any

import pytest
from fault_helpers import HORIZON, temporary_files

from robosuite_sa.collection import check_hdf5
from robosuite_sa.collection import collector as collector_module
from robosuite_sa.locking import DirectoryLock
from robosuite_sa.scripts.collect import main as collect_main

COLLECT = ["--device", "sim", "--task", "reachcube", "--horizon", str(HORIZON), "--quiet"]


def _terminate_then(real: Any) -> Any:
    """``real``, after a SIGTERM to this process (it arrives while ``real`` runs)."""

    def wrapped(*args: Any, **kwargs: Any) -> Any:
        os.kill(os.getpid(), signal.SIGTERM)
        time.sleep(0.05)
        return real(*args, **kwargs)

    return wrapped


def test_sigterm_while_the_env_is_built_exits_130_saying_so(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    def build_terminated(*args: Any, **kwargs: Any) -> Any:
        os.kill(os.getpid(), signal.SIGTERM)
        time.sleep(1.0)  # the handler raises before this ends
        raise AssertionError("SIGTERM was not delivered as an interrupt")

    monkeypatch.setattr(collector_module, "build_env", build_terminated)
    before = signal.getsignal(signal.SIGTERM)
    directory = tmp_path / "demos"
    assert collect_main([*COLLECT, "--directory", str(directory)]) == 130
    assert "interrupted while starting; nothing was collected" in capsys.readouterr().err
    assert signal.getsignal(signal.SIGTERM) == before  # the app's handler is gone again
    with DirectoryLock(directory, "test"):  # released
        pass
    assert temporary_files(directory) == []


@pytest.mark.sim
@pytest.mark.parametrize("when", ["episode-write", "final-assembly"])
def test_sigterm_outside_an_episode_says_none_was_discarded_and_counts_alike(
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
    when: str,
) -> None:
    directory = tmp_path / "demos"
    if when == "episode-write":
        patched = ("write_episode", _terminate_then(collector_module.write_episode))
    else:
        patched = ("gather", _terminate_then(collector_module.gather))
    monkeypatch.setattr(collector_module, *patched)
    args = [*COLLECT, "--episodes", "1" if when == "final-assembly" else "3", "--keep", "all"]
    assert collect_main([*args, "--directory", str(directory)]) == 130
    out = capsys.readouterr().out
    assert "interrupted: no episode was in progress; every finished one is saved" in out
    assert "discarded" not in out
    # one episode, counted the same way in every column of the summary
    summary = (
        rf"1 episode\(s\), [01] successful, 1 saved to {re.escape(str(directory))}/episodes, 1 kept"
    )
    assert re.search(summary, out), out
    assert check_hdf5(directory / "demo.hdf5").demos == ("demo_1",)


@pytest.mark.sim
def test_step_after_close_says_the_gymnasium_env_is_closed() -> None:
    import gymnasium

    import robosuite_sa.gym  # noqa: F401

    env = gymnasium.make("robosuite_sa/ReachCube-v0", mode="teleop")
    env.reset(seed=0)
    env.close()
    env.close()  # twice is fine
    with pytest.raises(gymnasium.error.ClosedEnvironmentError, match=r"step\(\) on a closed env"):
        env.step(env.action_space.sample())
    with pytest.raises(gymnasium.error.ClosedEnvironmentError, match=r"reset\(\) on a closed"):
        env.reset()


@pytest.mark.sim
def test_an_osc_pose_controller_with_absolute_input_is_named_as_such() -> None:
    from helpers import make_env
    from robosuite.controllers import load_composite_controller_config

    from robosuite_sa import AssistConfig, SharedAutonomyWrapper
    from robosuite_sa.errors import InvalidConfig

    config = load_composite_controller_config(robot="Panda")
    config["body_parts"]["right"]["input_type"] = "absolute"
    env = make_env("ReachCube", controller_configs=config)
    try:
        with pytest.raises(InvalidConfig) as exc:
            SharedAutonomyWrapper(env, AssistConfig.paper("aligned"))
    finally:
        env.close()
    assert str(exc.value) == (
        "the arm's controller must be OSC_POSE with delta input; got OSC_POSE with "
        '\'absolute\' input (set "input_type": "delta")'
    )
