"""A full disk: every app says "no space left on DIR", exits 74, keeps what was durable and
leaves no temporary file; after space is freed the documented recovery works.

Each case runs on a tmpfs of its own that the test fills to the last byte at the moment the
case is about (``small_disk``, ``fill``): the machine's own disks are never filled.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
from fault_helpers import HORIZON, copy_collection, fill, temporary_files

from robosuite_sa.collection import check_hdf5
from robosuite_sa.collection import collector as collector_module
from robosuite_sa.collection.gather import check_episode_file
from robosuite_sa.errors import EXIT_NO_SPACE
from robosuite_sa.scripts import study
from robosuite_sa.scripts.collect import main as collect_main
from robosuite_sa.study.journal import JOURNAL_FILE, StudyJournal

REPO = Path(__file__).resolve().parents[2]
COLLECT = ["--device", "sim", "--task", "reachcube", "--horizon", str(HORIZON), "--quiet"]
STUDY = [
    "study1",
    "--participants",
    "1",
    "--tasks",
    "ReachCube/0",
    "--modes",
    "teleop",
    "learning",
    "--horizon",
    "10",
    "--no-progress",
]


def _sha(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _fill_before_call(n: int, disk: Path, real: Callable[..., Any]) -> Callable[..., Any]:
    """``real``, but the disk is filled just before its ``n``-th call."""
    calls = [0]

    def wrapped(*args: Any, **kwargs: Any) -> Any:
        calls[0] += 1
        if calls[0] == n:
            fill(disk)
        return real(*args, **kwargs)

    return wrapped


@pytest.mark.sim
def test_collect_on_a_full_disk_keeps_the_saved_episodes_and_exits_74(
    small_disk: Callable[[int], Path],
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
) -> None:
    disk = small_disk(4096)
    directory = disk / "demos"
    real = collector_module.write_episode
    monkeypatch.setattr(collector_module, "write_episode", _fill_before_call(2, disk, real))
    code = collect_main(
        [*COLLECT, "--episodes", "3", "--keep", "all", "--directory", str(directory)]
    )
    captured = capsys.readouterr()
    assert code == EXIT_NO_SPACE, captured
    assert f"no space left on {directory / 'episodes'}: cannot write ep_000002.hdf5" in captured.err
    assert "that episode (" in captured.err and "free some space" in captured.err
    assert "Traceback" not in captured.err and "h5py" not in captured.err
    assert "1 episode(s), " in captured.out and "1 saved" in captured.out
    check_episode_file(directory / "episodes" / "ep_000001.hdf5")  # durable and whole
    assert not (directory / "episodes" / "ep_000002.hdf5").exists()
    assert not (directory / "demo.hdf5").exists()  # the assembly did not fit either
    assert temporary_files(disk) == []
    (disk / "ballast").unlink()  # space again: the documented recovery
    assert collect_main(["gather", str(directory)]) == 0
    assert check_hdf5(directory / "demo.hdf5").demos == ("demo_1",)


def test_taking_the_collection_lock_on_a_full_disk_exits_74(
    small_disk: Callable[[int], Path], capsys: pytest.CaptureFixture[str]
) -> None:
    disk = small_disk(256)
    fill(disk)
    directory = disk / "demos"
    assert collect_main([*COLLECT, "--directory", str(directory)]) == EXIT_NO_SPACE
    err = capsys.readouterr().err
    assert f"no space left on {directory}: cannot write the lock file" in err
    assert "nothing was collected" in err and "Traceback" not in err
    assert temporary_files(disk) == [] and not (directory / "collection.json").exists()


@pytest.mark.sim
def test_gather_on_a_full_disk_leaves_demo_hdf5_as_it_was(
    small_disk: Callable[[int], Path],
    reach_episodes: Path,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
) -> None:
    import importlib

    gather_module = importlib.import_module("robosuite_sa.collection.gather")  # not gather()
    disk = small_disk(4096)
    directory = copy_collection(reach_episodes, disk / "demos")
    shutil.copy(reach_episodes / "demo.hdf5", directory / "demo.hdf5")
    before = _sha(directory / "demo.hdf5")
    real = gather_module.atomic_write_hdf5  # the disk fills once the lock is taken
    monkeypatch.setattr(gather_module, "atomic_write_hdf5", _fill_before_call(1, disk, real))
    assert collect_main(["gather", str(directory)]) == EXIT_NO_SPACE
    err = capsys.readouterr().err
    assert f"no space left on {directory}: cannot write demo.hdf5; demo.hdf5 is unchanged" in err
    assert _sha(directory / "demo.hdf5") == before
    assert temporary_files(disk) == []


@pytest.fixture(scope="module")
def study_csv(tmp_path_factory: pytest.TempPathFactory) -> str:
    """The study's CSV, uninterrupted, on a disk with room."""
    out = tmp_path_factory.mktemp("reference")
    assert study.main([*STUDY, "--out", str(out)]) == 0
    return (out / "episodes.csv").read_text()


@pytest.mark.sim
def test_a_study_whose_journal_fills_the_disk_exits_74_and_resumes(
    small_disk: Callable[[int], Path],
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
    study_csv: str,
) -> None:
    disk = small_disk(1024)
    out = disk / "study"
    with monkeypatch.context() as patch:  # full when the first episode is to be recorded
        patch.setattr(StudyJournal, "append", _fill_before_call(1, disk, StudyJournal.append))
        assert study.main([*STUDY, "--out", str(out)]) == EXIT_NO_SPACE
    err = capsys.readouterr().err
    assert f"no space left on {out}: 0 of 2 episodes are saved in {out / JOURNAL_FILE}" in err
    assert f"free some space, then finish it with: robosuite-sa-study --resume {out}" in err
    assert (out / JOURNAL_FILE).read_bytes() == b""  # no torn line
    assert temporary_files(disk) == [] and not (out / "episodes.csv").exists()
    (disk / "ballast").unlink()
    assert study.main(["--resume", str(out), "--no-progress"]) == 0
    assert (out / "episodes.csv").read_text() == study_csv


def test_a_record_cut_short_by_a_full_disk_is_cut_off_again(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A line that fits only in part (the disk fills within it): the journal keeps exactly the
    records before it, and the next append starts on a line of its own."""
    import errno
    import json

    from helpers import journal_entry

    from robosuite_sa.errors import DiskFull
    from robosuite_sa.study.participant_episode import EpisodeTrace
    from robosuite_sa.study.runner import build_episodes, study_preset

    spec = build_episodes(study_preset("study1", participants=1, tasks=["ReachCube/0"]))[0]
    row = journal_entry(env_seed=spec.env_seed, operator_seed=spec.operator_seed)["row"]
    journal = StudyJournal(tmp_path, {"study": "x"}, resume=False)
    try:
        journal.append("first", spec, row, EpisodeTrace())
        size = (tmp_path / JOURNAL_FILE).stat().st_size
        real_write = os.write

        def half_then_full(fd: int, data: bytes) -> int:
            if len(data) > 100:  # the record: half of it lands, then the disk is full
                real_write(fd, data[: len(data) // 2])
                raise OSError(errno.ENOSPC, "No space left on device")
            return real_write(fd, data)

        monkeypatch.setattr(os, "write", half_then_full)
        with pytest.raises(DiskFull, match=f"no space left on {tmp_path}: episode second"):
            journal.append("second", spec, row, EpisodeTrace())
        monkeypatch.undo()
        assert (tmp_path / JOURNAL_FILE).stat().st_size == size
        journal.append("third", spec, row, EpisodeTrace())
    finally:
        journal.close()
    lines = (tmp_path / JOURNAL_FILE).read_text().splitlines()
    assert [json.loads(line)["key"] for line in lines] == ["first", "third"]


@pytest.mark.sim
def test_a_study_whose_outputs_fill_the_disk_leaves_no_partial_output(
    small_disk: Callable[[int], Path],
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
    study_csv: str,
) -> None:
    disk = small_disk(1024)
    out = disk / "study"
    real = StudyJournal.append

    def append_then_fill(self: StudyJournal, *args: Any) -> dict:
        entry = real(self, *args)
        if len(self.done) == 2:  # the last episode is durable: the outputs come next
            fill(disk)
        return entry

    with monkeypatch.context() as patch:
        patch.setattr(StudyJournal, "append", append_then_fill)
        assert study.main([*STUDY, "--out", str(out)]) == EXIT_NO_SPACE
    err = capsys.readouterr().err
    assert f"no space left on {out}: the outputs could not be written" in err
    assert "Traceback" not in err and f"--resume {out}" in err
    assert sorted(p.name for p in out.iterdir()) == [".lock", JOURNAL_FILE, "run.json"]
    assert temporary_files(disk) == []
    (disk / "ballast").unlink()
    assert study.main(["--resume", str(out), "--no-progress"]) == 0  # no episode runs again
    assert (out / "episodes.csv").read_text() == study_csv


def test_starting_a_study_on_a_full_disk_exits_74_and_runs_nothing(
    small_disk: Callable[[int], Path], capsys: pytest.CaptureFixture[str]
) -> None:
    disk = small_disk(256)
    fill(disk)
    out = disk / "study"
    assert study.main([*STUDY, "--out", str(out)]) == EXIT_NO_SPACE
    err = capsys.readouterr().err
    assert f"no space left on {out}: cannot write the lock file" in err
    assert "nothing was run" in err and "Traceback" not in err
    assert temporary_files(disk) == [] and not (out / "run.json").exists()


@pytest.mark.sim
@pytest.mark.render
def test_playback_video_on_a_full_disk_names_the_video_not_the_input(
    small_disk: Callable[[int], Path],
    reach_episodes: Path,
    capsys: pytest.CaptureFixture[str],
) -> None:
    from robosuite_sa.scripts.playback import main as playback_main

    disk = small_disk(256)
    video = disk / "playback.mp4"
    fill(disk)
    code = playback_main([str(reach_episodes / "demo.hdf5"), "--demo", "1", "--video", str(video)])
    err = capsys.readouterr().err
    assert code == EXIT_NO_SPACE, err
    assert f"no space left on {disk}: the video {video} could not be written" in err
    assert "demo.hdf5" not in err and "Broken pipe" not in err
    assert not video.exists() and temporary_files(disk) == []


@pytest.mark.sim
@pytest.mark.render
def test_the_demo_on_a_full_disk_exits_74_and_leaves_no_partial_video(
    small_disk: Callable[[int], Path], capsys: pytest.CaptureFixture[str]
) -> None:
    from robosuite_sa.scripts.demo import main as demo_main

    disk = small_disk(256)
    out = disk / "demo"
    out.mkdir()
    fill(disk)
    args = ["--task", "reachcube", "--horizon", "5", "--size", "64", "--out", str(out)]
    assert demo_main(args) == EXIT_NO_SPACE
    err = capsys.readouterr().err
    assert f"no space left on {out}: the video {out / 'reachcube_aligned.mp4'}" in err
    assert list(out.iterdir()) == []


@pytest.mark.skipif(
    hasattr(os, "geteuid") and os.geteuid() == 0, reason="as root the cases above mount"
)
def test_the_disk_cases_run_in_a_user_namespace_without_root() -> None:
    """Without root, the cases of this module run again in a user and mount namespace, where
    the test is root and may mount a tmpfs (the disk tests are never only skipped)."""
    if shutil.which("unshare") is None:
        pytest.skip("no unshare(1) to make a user namespace")
    probe = subprocess.run(
        ["unshare", "--user", "--map-root-user", "--mount", "true"], capture_output=True
    )
    if probe.returncode != 0:
        pytest.skip(f"user namespaces are disabled here: {probe.stderr.decode().strip()}")
    done = subprocess.run(
        [
            "unshare",
            "--user",
            "--map-root-user",
            "--mount",
            sys.executable,
            "-m",
            "pytest",
            "-q",
            "-p",
            "no:cacheprovider",
            "-k",
            "not user_namespace",
            str(Path(__file__)),
        ],
        capture_output=True,
        text=True,
        cwd=REPO,
    )
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-2000:]
    assert " passed" in done.stdout and "skipped" not in done.stdout.splitlines()[-1]
