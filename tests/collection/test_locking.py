"""One process per collection directory; interrupts never cost a finished episode; bad input."""

from __future__ import annotations

import json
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

from robosuite_sa.collection import CollectionSettings, Collector, check_hdf5, list_episode_files
from robosuite_sa.collection import collector as collector_module
from robosuite_sa.errors import InvalidConfig
from robosuite_sa.locking import DirectoryLock, DirectoryLocked
from robosuite_sa.scripts.collect import main

REPO = Path(__file__).resolve().parents[2]
# Paced at 20 steps/s, two ReachCube episodes take over 3 s: long enough to race.
COLLECT = paced_collect_args(2, "--keep", "all")


def _collector(directory: Path, seed: int) -> subprocess.Popen[str]:
    return subprocess.Popen(
        [sys.executable, *COLLECT, "--seed", str(seed), "--directory", str(directory)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env={**os.environ, "PYTHONPATH": str(REPO)},
    )


@pytest.mark.sim
def test_two_collectors_racing_on_one_directory_one_runs_and_nothing_is_lost(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    directory = tmp_path / "demos"
    procs = [_collector(directory, 0), _collector(directory, 100)]
    # gather during the collection: refused, naming the collector; nothing of its is touched
    deadline = time.monotonic() + 120
    while not (directory / "episodes" / "ep_000001.hdf5").exists():
        assert time.monotonic() < deadline and all(p.poll() in (None, 2) for p in procs)
        time.sleep(0.02)
    in_flight = directory / "episodes" / ".ep_000009.hdf5.tmp"  # as a collector's own write
    in_flight.write_bytes(b"\x89HDF")
    assert main(["gather", str(directory)]) == 2
    gather_err = capsys.readouterr().err
    in_flight.unlink()
    results = [(p, *p.communicate(timeout=120)) for p in procs]
    codes = sorted(p.returncode for p, _, _ in results)
    assert codes == [0, 2], results
    (winner, _, _), (_, _, loser_err) = sorted(results, key=lambda r: r[0].returncode)
    assert f"in use by pid {winner.pid} (collect)" in loser_err
    assert "Traceback" not in loser_err
    assert f"in use by pid {winner.pid} (collect)" in gather_err
    manifest = json.loads((directory / "collection.json").read_text())
    with h5py.File(directory / "demo.hdf5", "r") as f:
        seeds = sorted(int(f["data"][d].attrs["seed"]) for d in f["data"])
    base = manifest["settings"]["seed"]  # the winner's, and its episodes carry its seeds
    assert base in (0, 100) and all(0 <= s - base < 6 for s in seeds)
    assert len(seeds) == len(list_episode_files(directory / "episodes")) == 2


@pytest.mark.sim
def test_resume_and_gather_while_a_collector_holds_the_directory_are_refused(
    tmp_path: Path, reach_env: tuple[Any, str], capsys: pytest.CaptureFixture[str]
) -> None:
    env, env_info = reach_env
    settings = CollectionSettings(task="ReachCube", device="sim", horizon=60)
    directory = tmp_path / "demos"
    holder = Collector(directory, settings, env=env, env_info=env_info)
    try:
        with pytest.raises(DirectoryLocked, match=rf"pid {os.getpid()} \(collect\)"):
            Collector(directory, settings, resume=True, env=env, env_info=env_info)
        code = main(["--directory", str(directory), "--resume", "--device", "sim"])
        assert code == 2
        err = capsys.readouterr().err
        assert f"in use by pid {os.getpid()}" in err and "--resume" not in err.split("in use")[1]
    finally:
        holder.lock.release()  # the env is shared by the module: not closed here
    with DirectoryLock(directory, "gather"):  # free again once released
        pass


@pytest.mark.sim
def test_an_interrupt_during_an_episodes_write_finishes_the_write(
    tmp_path: Path, reach_env: tuple[Any, str], monkeypatch: pytest.MonkeyPatch
) -> None:
    env, env_info = reach_env
    settings = CollectionSettings(task="ReachCube", device="sim", horizon=30, keep="all")
    real_write = collector_module.write_episode

    def write_interrupted(*args: Any) -> Path:
        os.kill(os.getpid(), signal.SIGINT)  # Ctrl-C arrives while the file is written
        time.sleep(0.05)
        return real_write(*args)

    monkeypatch.setattr(collector_module, "write_episode", write_interrupted)
    collector = Collector(tmp_path / "demos", settings, env=env, env_info=env_info)
    try:
        report = collector.run(3)
    finally:
        collector.lock.release()
    assert report.interrupted
    assert [p.name for p in report.saved] == ["ep_000001.hdf5"]
    assert check_hdf5(tmp_path / "demos" / "demo.hdf5").demos == ("demo_1",)


@pytest.mark.sim
def test_sigterm_during_the_final_assembly_finishes_it(
    tmp_path: Path, reach_env: tuple[Any, str], monkeypatch: pytest.MonkeyPatch
) -> None:
    env, env_info = reach_env
    settings = CollectionSettings(task="ReachCube", device="sim", horizon=5, keep="all")
    real_gather = collector_module.gather

    def gather_terminated(*args: Any, **kwargs: Any) -> Any:
        os.kill(os.getpid(), signal.SIGTERM)
        time.sleep(0.05)
        return real_gather(*args, **kwargs)

    def as_interrupt(signum: int, frame: Any) -> None:  # what robosuite-sa-collect installs
        raise KeyboardInterrupt

    monkeypatch.setattr(collector_module, "gather", gather_terminated)
    previous = signal.signal(signal.SIGTERM, as_interrupt)
    collector = Collector(tmp_path / "demos", settings, env=env, env_info=env_info)
    try:
        report = collector.run(1)
    finally:
        signal.signal(signal.SIGTERM, previous)
        collector.lock.release()
    assert report.interrupted and report.gathered is not None
    assert check_hdf5(tmp_path / "demos" / "demo.hdf5").demos == ("demo_1",)


def _manifest(directory: Path, **settings: Any) -> Path:
    directory.mkdir(parents=True, exist_ok=True)
    data = {"settings": {"device": "sim", **settings}, "env": "ReachCube", "env_info": "{}"}
    (directory / "collection.json").write_text(json.dumps(data))
    return directory


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--controller", "FOO"], "unknown controller 'FOO'; allowed: BASIC"),
        (["--controller", "missing.json"], "missing.json: no such controller JSON file"),
        (["--pos-sensitivity", "nan"], "`pos_sensitivity` must be in the range (0, 10], got nan"),
        (["--rot-sensitivity", "0"], "`rot_sensitivity` must be in the range (0, 10]"),
        (["--seed", "-3"], "--seed: the seed must be in the range [0, 2**63), got -3"),
    ],
    ids=["controller-name", "controller-file", "pos-nan", "rot-zero", "seed"],
)
def test_bad_collect_options_exit_before_any_simulation(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], args: list[str], message: str
) -> None:
    with pytest.raises(SystemExit) as exc:
        main(["--device", "sim", "--directory", str(tmp_path / "d"), *args])
    assert exc.value.code == 2
    assert message in capsys.readouterr().err
    assert not (tmp_path / "d").exists()


@pytest.mark.parametrize(
    ("settings", "message"),
    [
        ({"task": "Ketchup"}, "unknown task 'Ketchup' (in "),
        ({"device": "joystick"}, "unknown device 'joystick'; allowed: gamepad, keyboard, sim"),
        ({"robots": 7}, "`robots` must be a list of robot names, got 7"),
    ],
    ids=["task", "device", "robots"],
)
def test_a_hand_edited_manifest_gives_a_clear_error(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], settings: dict, message: str
) -> None:
    directory = _manifest(tmp_path / "demos", **settings)
    with pytest.raises(SystemExit) as exc:
        main(["--directory", str(directory), "--resume"])
    assert exc.value.code == 2
    assert message in capsys.readouterr().err


def test_a_directory_that_is_a_file_or_cannot_be_created_is_refused(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    a_file = tmp_path / "file"
    a_file.write_text("")
    base = ["--device", "sim", "--task", "ReachCube"]
    assert main([*base, "--directory", str(a_file)]) == 2
    assert "is a file; give a directory" in capsys.readouterr().err
    assert main([*base, "--directory", str(a_file / "sub")]) == 2
    assert "is not writable" in capsys.readouterr().err
    assert main([*base, "--directory", "/proc/robosuite-sa-no-such"]) == 2  # even for root
    assert "is not writable" in capsys.readouterr().err


@pytest.mark.sim
def test_collect_exits_non_zero_when_no_demo_file_was_written(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    directory = tmp_path / "demos"
    # three steps cannot reach the cube: nothing qualifies under keep=success
    args = ["--device", "sim", "--task", "ReachCube", "--horizon", "3", "--episodes", "1"]
    assert main([*args, "--max-attempts", "1", "--quiet", "--directory", str(directory)]) == 1
    assert "no demo.hdf5 written" in capsys.readouterr().out
    assert not (directory / "demo.hdf5").exists()


@pytest.mark.sim
@pytest.mark.parametrize(
    ("episodes", "attempts"), [(-3, None), (0, None), (2.5, None), (1, 0)], ids=str
)
def test_a_run_of_no_episodes_is_refused_naming_the_count(
    tmp_path: Path, reach_env: tuple[Any, str], episodes: Any, attempts: Any
) -> None:
    # Issue 35: Collector.run(episodes=-3) was accepted.
    env, env_info = reach_env
    settings = CollectionSettings(task="ReachCube", device="sim", horizon=30, keep="all")
    collector = Collector(tmp_path / "demos", settings, env=env, env_info=env_info)
    try:
        with pytest.raises(InvalidConfig, match=r"must be an integer of at least 1 or None"):
            collector.run(episodes, max_attempts=attempts)
    finally:
        collector.lock.release()
    assert list((tmp_path / "demos" / "episodes").glob("*.hdf5")) == []
