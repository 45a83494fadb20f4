"""Nothing lost: kill -9 and Ctrl-C of a real collector, resume, gather, no silent overwrite."""

from __future__ import annotations

import hashlib
import os
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import h5py
import pytest
from collect_cli import paced_collect_args

from robosuite_sa.collection import (
    CollectionSettings,
    Collector,
    DemoFileError,
    check_hdf5,
    gather,
    list_episode_files,
)

pytestmark = pytest.mark.sim

# Paced at 20 steps/s, an episode of ReachCube (about 35 steps) lasts over 1.5 s, so a signal
# sent as soon as the second episode file appears lands in the third episode.
COLLECT = paced_collect_args(5)


def _start_collector(directory: Path) -> subprocess.Popen[str]:
    return subprocess.Popen(
        [sys.executable, *COLLECT, "--directory", str(directory)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=dict(os.environ),
    )


def _wait_for_episode(proc: subprocess.Popen[str], directory: Path, index: int) -> None:
    """Block until episode file ``index`` exists (the next episode is then in progress)."""
    target = directory / "episodes" / f"ep_{index:06d}.hdf5"
    deadline = time.monotonic() + 240.0  # a guard against a hung collector, not a timing test
    while not target.exists():
        if proc.poll() is not None:
            out, err = proc.communicate()
            pytest.fail(f"collector exited early ({proc.returncode}):\n{out}\n{err}")
        if time.monotonic() > deadline:
            proc.kill()
            pytest.fail("collector made no second episode")
        time.sleep(0.02)


def _sha(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def test_kill_9_during_the_third_episode_loses_only_that_one(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from robosuite_sa.scripts.collect import main

    directory = tmp_path / "demos"
    proc = _start_collector(directory)
    _wait_for_episode(proc, directory, 2)
    os.kill(proc.pid, signal.SIGKILL)
    proc.communicate()
    assert proc.returncode == -signal.SIGKILL
    assert [i for i, _ in list_episode_files(directory / "episodes")] == [1, 2]
    assert not (directory / "demo.hdf5").exists()  # assembled only when a session ends

    # The documented recovery command (docs/collection.md), in this process: the killed
    # collector's lock file is left, naming a dead pid.
    code = main(["gather", str(directory)])
    recovered = capsys.readouterr()
    assert code == 0, recovered.err
    assert "2 demo(s) from 2 episode(s)" in recovered.out
    summary = check_hdf5(directory / "demo.hdf5")
    assert summary.demos == ("demo_1", "demo_2")
    with h5py.File(directory / "demo.hdf5", "r") as f:
        sources = [f["data"][d].attrs["episode"] for d in summary.demos]
    assert sources == ["ep_000001.hdf5", "ep_000002.hdf5"]


def test_ctrl_c_keeps_the_finished_episodes_and_assembles_them(tmp_path: Path) -> None:
    directory = tmp_path / "demos"
    proc = _start_collector(directory)
    _wait_for_episode(proc, directory, 2)
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    assert "interrupted" in out
    assert check_hdf5(directory / "demo.hdf5").demos[:2] == ("demo_1", "demo_2")


def test_resume_continues_the_numbering_and_rebuilds(
    tmp_path: Path, reach_env: tuple[Any, str]
) -> None:
    env, env_info = reach_env
    settings = CollectionSettings(task="ReachCube", device="sim", horizon=60)
    directory = tmp_path / "demos"
    Collector(directory, settings, env=env, env_info=env_info).run(1)
    first = check_hdf5(directory / "demo.hdf5")
    assert first.demos == ("demo_1",)

    with pytest.raises(DemoFileError, match="--resume"):
        Collector(directory, settings, env=env, env_info=env_info)  # no silent overwrite
    with pytest.raises(DemoFileError, match="mode 'aligned'"):
        Collector(
            directory,
            CollectionSettings(task="ReachCube", mode="learning", device="sim"),
            resume=True,
            env=env,
            env_info=env_info,
        )
    resumed = Collector(directory, settings, resume=True, env=env, env_info=env_info)
    assert resumed.next_index == 2
    report = resumed.run(1)
    assert [p.name for p in report.saved] == ["ep_000002.hdf5"]
    assert check_hdf5(directory / "demo.hdf5").demos == ("demo_1", "demo_2")
    with h5py.File(directory / "demo.hdf5", "r") as f:
        assert f["data/demo_1"].attrs["seed"] != f["data/demo_2"].attrs["seed"]


def test_cli_refuses_a_directory_that_holds_a_collection(
    sim_collection: tuple[Path, Any], capsys: pytest.CaptureFixture[str]
) -> None:
    from robosuite_sa.scripts.collect import main

    directory, _ = sim_collection
    before = _sha(directory / "demo.hdf5")
    code = main(["--device", "sim", "--task", "ReachCube", "--directory", str(directory)])
    assert code == 2
    assert "holds a collection already" in capsys.readouterr().err
    assert _sha(directory / "demo.hdf5") == before


def test_gather_never_replaces_a_foreign_demo_file(tmp_path: Path) -> None:
    directory = tmp_path / "demos"
    (directory / "episodes").mkdir(parents=True)
    with h5py.File(directory / "demo.hdf5", "w") as f:
        f.create_group("data")
    before = _sha(directory / "demo.hdf5")
    with pytest.raises(DemoFileError, match="missing attribute"):
        gather(directory, "all")
    assert _sha(directory / "demo.hdf5") == before


def test_gather_keeps_successful_or_all_and_removes_partial_writes(
    tmp_path: Path, reach_env: tuple[Any, str], capsys: pytest.CaptureFixture[str]
) -> None:
    from robosuite_sa.scripts.collect import main

    env, env_info = reach_env
    directory = tmp_path / "demos"
    # Three steps are too few to reach the cube: two unsuccessful episodes.
    settings = CollectionSettings(task="ReachCube", device="sim", horizon=3, keep="all")
    report = Collector(directory, settings, env=env, env_info=env_info).run(2)
    assert report.kept == 2 and report.successes == 0
    assert check_hdf5(directory / "demo.hdf5").steps == (3, 3)
    partial = directory / "episodes" / ".ep_000003.hdf5.tmp"
    partial.write_bytes(b"\x89HDF\r\n")  # a write interrupted by kill -9
    # keep=success would drop both demos of the existing file: refused, file unchanged.
    before = _sha(directory / "demo.hdf5")
    assert main(["gather", str(directory), "--keep", "success"]) == 2
    assert "would drop demo_1 (ep_000001.hdf5), demo_2 (ep_000002.hdf5)" in capsys.readouterr().err
    assert _sha(directory / "demo.hdf5") == before
    (directory / "demo.hdf5").unlink()
    assert main(["gather", str(directory), "--keep", "success"]) == 1
    assert "none of 2 episode(s) qualifies" in capsys.readouterr().out
    assert main(["gather", str(directory)]) == 0  # the session's policy: all
    assert "2 demo(s) from 2 episode(s)" in capsys.readouterr().out
    assert not partial.exists()
