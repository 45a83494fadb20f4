"""Studies that survive: durable episodes, resume, a killed worker, Ray, checked outputs."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from helpers import journal_entry

from robosuite_sa.locking import DirectoryLock, DirectoryLocked
from robosuite_sa.scripts import study
from robosuite_sa.study.executor import LocalExecutor, RayExecutor, cap_workers
from robosuite_sa.study.journal import JOURNAL_FILE, StudyJournal
from robosuite_sa.study.report import write_csv
from robosuite_sa.study.runner import build_episodes, run_study, study_preset

# One participant, study1's three modes (teleop included) on one ReachCube layout: cheap
# episodes, yet the third starts only when one of the first two ends, so a kill as the first
# finishes lands in the middle of one.
RUN = ["study1", "--participants", "1", "--tasks", "ReachCube/0", "--horizon", "30"]
REPO = Path(__file__).resolve().parents[2]


def _spec():
    return study_preset("study1", participants=1, tasks=["ReachCube/0"], horizon=30)


@pytest.fixture(scope="module")
def reference_csv(tmp_path_factory: pytest.TempPathFactory) -> str:
    """The study's CSV, uninterrupted, in this process (the CSV the command writes: its rows
    through the same writer)."""
    out = tmp_path_factory.mktemp("reference")
    (spec,) = study.parse_args([*RUN, "--out", str(out)]).specs
    assert spec == _spec()
    return write_csv(run_study(spec, progress=False).rows, out / "episodes.csv").read_text()


def _children(pid: int) -> list[int]:
    path = Path(f"/proc/{pid}/task/{pid}/children")
    return [int(c) for c in path.read_text().split()] if path.exists() else []


def _start(args: list[str]) -> subprocess.Popen[str]:
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    return subprocess.Popen(
        [sys.executable, "-m", "robosuite_sa.scripts.study", *args, "--no-progress"],
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,  # its own process group, as a command started in a terminal
    )


def _assert_no_worker_left(group: int) -> None:
    """No process of the study's process group outlives it (its workers were ended)."""
    deadline = time.monotonic() + 10
    while time.monotonic() < deadline:
        try:
            os.killpg(group, 0)
        except ProcessLookupError:
            return
        time.sleep(0.05)
    raise AssertionError(f"processes of group {group} are still running")


def _wait_for_lines(path: Path, n: int, proc: subprocess.Popen[str], timeout: float = 120) -> None:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if path.exists() and path.read_text().count("\n") >= n:
            return
        assert proc.poll() is None, proc.communicate()
        time.sleep(0.02)
    raise AssertionError(f"no {n} line(s) in {path}")


@pytest.mark.sim
def test_a_killed_worker_keeps_finished_episodes_and_resume_gives_the_same_csv(
    tmp_path: Path, reference_csv: str
) -> None:
    out = tmp_path / "killed"
    proc = _start([*RUN, "--workers", "2", "--out", str(out)])
    _wait_for_lines(out / JOURNAL_FILE, 1, proc)
    workers = _children(proc.pid)
    assert workers, "no worker process"
    os.kill(workers[0], signal.SIGKILL)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 1, err
    assert "a worker died" in err and f"--resume {out}" in err
    assert "Traceback" not in err
    saved = (out / JOURNAL_FILE).read_text().count("\n")
    episodes = len(build_episodes(_spec()))
    assert 1 <= saved < episodes
    assert not (out / "episodes.csv").exists()
    _assert_no_worker_left(proc.pid)
    assert study.main(["--resume", str(out), "--no-progress"]) == 0
    assert (out / "episodes.csv").read_text() == reference_csv
    assert (out / JOURNAL_FILE).read_text().count("\n") == episodes  # nothing run twice
    # the report's time is the resumed run's, and it says how many episodes that covered
    assert (
        f"{episodes} episodes, resumed: {episodes - saved} of them run in"
        in (out / "report.md").read_text()
    )
    assert json.loads((out / "summary.json").read_text())["episodes_run"] == episodes - saved


@pytest.mark.sim
@pytest.mark.parametrize("how", ["ctrl-c", "sigterm"])
def test_ctrl_c_or_sigterm_stops_at_once_keeps_the_finished_episodes_and_says_how_to_resume(
    tmp_path: Path, how: str
) -> None:
    out = tmp_path / how
    proc = _start([*RUN, "--workers", "2", "--out", str(out)])
    _wait_for_lines(out / JOURNAL_FILE, 1, proc)
    if how == "ctrl-c":  # a terminal sends SIGINT to the whole process group, workers too
        os.killpg(proc.pid, signal.SIGINT)
    else:
        proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=30)
    assert proc.returncode == 130, err
    assert f"robosuite-sa-study --resume {out}" in err and "Traceback" not in err
    lines = (out / JOURNAL_FILE).read_text().splitlines()
    assert 1 <= len(lines) < len(build_episodes(_spec()))
    assert all(json.loads(line)["row"]["task"] == "ReachCube" for line in lines)
    _assert_no_worker_left(proc.pid)


@pytest.mark.sim
def test_ray_on_two_local_cpus_gives_the_pool_csv_even_when_a_worker_is_killed(
    tmp_path: Path, reference_csv: str
) -> None:
    executor = RayExecutor(2)
    killed: list[int] = []

    def kill_one(row: dict) -> None:  # after the first episode: one actor dies mid-episode
        if not killed:
            killed.append(executor.worker_pids()[0])
            os.kill(killed[0], signal.SIGKILL)

    try:
        result = run_study(_spec(), progress=False, executor=executor, on_episode=kill_one)
        ray_started = _ray_processes()
    finally:
        executor.close()
    assert killed and result.executor == "ray"
    assert write_csv(result.rows, tmp_path / "ray.csv").read_text() == reference_csv
    # the local instance it started ends with it, the raylet's agents included
    deadline = time.monotonic() + 20
    while any(map(_running, ray_started)) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert ray_started and not [p for p in ray_started if _running(p)]


def _running(pid: int) -> bool:
    """Alive and no zombie (an orphan's zombie waits for init, holding nothing)."""
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] not in "ZX"
    except (OSError, IndexError):
        return False


def _ray_processes() -> list[int]:
    """Ray's processes below this one (found through /proc)."""
    found, todo = [], [os.getpid()]
    while todo:
        for child in _children(todo.pop()):
            todo.append(child)
            command = Path(f"/proc/{child}/cmdline").read_bytes()
            if b"/ray/" in command or command.startswith(b"ray::"):
                found.append(child)
    return found


def test_resume_of_a_torn_last_line_drops_it(tmp_path: Path) -> None:
    good = journal_entry()
    (tmp_path / "run.json").write_text(json.dumps({"study": "x"}))
    (tmp_path / JOURNAL_FILE).write_text(json.dumps(good) + "\n" + '{"key": "k2", "se')
    journal = StudyJournal(tmp_path, {"study": "x"}, resume=True)
    try:
        assert list(journal.done) == [good["key"]]
    finally:
        journal.close()
    assert (tmp_path / JOURNAL_FILE).read_text() == json.dumps(good) + "\n"


def test_a_second_study_on_one_directory_is_refused_naming_the_holder(tmp_path: Path) -> None:
    with DirectoryLock(tmp_path, "study"):
        with pytest.raises(DirectoryLocked, match=rf"pid {os.getpid()} \(study\)"):
            StudyJournal(tmp_path, {"study": "x"}, resume=False)
    StudyJournal(tmp_path, {"study": "x"}, resume=False).close()  # free again


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--tasks", "ketchup"], "unknown task of study2 'ketchup'; allowed: Seasoning"),
        (["--seed", "-1"], "--seed must be in the range [0, 2**63)"),
        (["--grid", "rationality=1"], "--grid is for the sweep"),
        (["--executor", "spark"], "unknown executor 'spark'; allowed: process, ray"),
        (["--address", "auto"], "--address is for --executor ray"),
    ],
    ids=["task", "seed", "grid-not-sweep", "executor", "address"],
)
def test_bad_study_options_exit_before_any_simulation(args, message, capsys) -> None:
    with pytest.raises(SystemExit) as exc:
        study.parse_args(["study2", *args])
    assert exc.value.code == 2
    assert message in capsys.readouterr().err


@pytest.mark.parametrize(
    ("grid", "message"),
    [
        ("x=a,b", "unknown operator parameter 'x'; allowed: deadzone_compensation"),
        ("rationality=", "give one or more numbers after '='"),
        ("bogus=1", "unknown operator parameter 'bogus'"),
        ("rationality=a,5", "'a' is not a number"),
        ("rationality=1e9", "`rationality` must be in the range"),
        ("rationality", "expected FIELD=V1,V2"),
    ],
    ids=["unknown-field", "no-values", "bogus", "not-a-number", "out-of-range", "no-equals"],
)
def test_bad_grids_exit_with_the_allowed_values(grid, message, capsys) -> None:
    with pytest.raises(SystemExit):
        study.parse_args(["sweep", "--grid", grid])
    assert message in capsys.readouterr().err


def test_outputs_are_checked_before_the_first_episode(tmp_path: Path, capsys) -> None:
    a_file = tmp_path / "file"
    a_file.write_text("")
    assert study.main([*RUN, "--out", str(a_file)]) == 2
    assert "is a file" in capsys.readouterr().err
    (tmp_path / "busy" / "report.md").mkdir(parents=True)
    assert study.main([*RUN, "--out", str(tmp_path / "busy")]) == 2
    assert "report.md is a directory" in capsys.readouterr().err
    done = tmp_path / "done"
    done.mkdir()
    (done / "run.json").write_text("{}")
    assert study.main([*RUN, "--out", str(done)]) == 2
    assert f"--resume {done}" in capsys.readouterr().err


def test_resume_takes_the_options_from_the_directory(tmp_path: Path, capsys) -> None:
    with pytest.raises(SystemExit):
        study.parse_args(["--resume", str(tmp_path), "--seed", "3"])
    assert "do not give --seed" in capsys.readouterr().err
    (tmp_path / "run.json").write_text(json.dumps({"study": "study1", "participants": 2}))
    args = study.parse_args(["--resume", str(tmp_path)])
    assert (args.study, args.participants, args.out) == ("study1", 2, tmp_path)


def test_workers_are_capped_at_the_cpu_count_unless_forced() -> None:
    cpus = os.cpu_count() or 1
    assert LocalExecutor(100_000).workers == cpus
    assert cap_workers(cpus + 1, force=True) == cpus + 1
    assert cap_workers(10**9, force=True) == 4096
    with pytest.raises(ValueError, match="at least 1"):
        cap_workers(0)


@pytest.mark.sim
def test_a_sweep_runs_every_cell_through_one_journal_and_resumes_to_the_same_table(
    tmp_path: Path,
) -> None:
    out = tmp_path / "sweep"
    args = ["sweep", "--grid", "rationality=5,80", "--participants", "1", "--horizon", "20"]
    args += ["--tasks", "ReachCube"]  # the cheapest task (the default is Utensil)
    assert study.main([*args, "--no-progress", "--out", str(out)]) == 0
    table = (out / "sweep.csv").read_text()
    assert len(table.splitlines()) == 1 + 2  # header and two cells
    lines = (out / JOURNAL_FILE).read_text().splitlines()
    assert len(lines) == 2 * 2  # two cells x one participant x two modes
    keys = {tuple(json.loads(json.loads(line)["key"])[::3]) for line in lines}
    assert keys == {
        ("sweep rationality=5", "communication"),
        ("sweep rationality=5", "aligned"),
        ("sweep rationality=80", "communication"),
        ("sweep rationality=80", "aligned"),
    }
    (out / JOURNAL_FILE).write_text("\n".join(lines[:3]) + "\n")  # as if killed after three
    assert study.main(["--resume", str(out), "--no-progress"]) == 0
    assert (out / "sweep.csv").read_text() == table
    sweep = json.loads((out / "sweep.json").read_text())
    assert (sweep["episodes"], sweep["episodes_run"]) == (4, 1)  # the resume ran one episode


def _pid_episode(spec) -> tuple[dict, object]:
    return {"pid": os.getpid(), "participant": spec.participant}, None


def test_the_pool_starts_no_more_workers_than_episodes(monkeypatch: pytest.MonkeyPatch) -> None:
    from robosuite_sa.study import executor as executor_module
    from robosuite_sa.study.runner import build_episodes

    monkeypatch.setattr(executor_module, "run_episode", _pid_episode)  # forked workers see it
    # and no env is built before the pool forks (these episodes need none)
    monkeypatch.setattr(executor_module, "_build_envs_before_fork", lambda episodes: None)
    episodes = build_episodes(study_preset("study2", participants=1, tasks=["Utensil"]))
    one = list(LocalExecutor(2).run(episodes[:1]))
    assert [row["pid"] for _, (row, _) in one] == [os.getpid()]  # one episode: no pool at all
    every = list(LocalExecutor(2).run(episodes))
    assert sorted(i for i, _ in every) == list(range(len(episodes)))
    pids = {row["pid"] for _, (row, _) in every}
    assert os.getpid() not in pids and 1 <= len(pids) <= 2


@pytest.mark.parametrize(
    ("address", "message"),
    [
        ("127.0.0.1:1", "cannot reach a Ray cluster at 127.0.0.1:1"),
        ("nonsense", "give auto, HOST:PORT or ray://HOST:PORT"),
    ],
    ids=["closed-port", "not-an-address"],
)
def test_an_unreachable_ray_address_fails_at_once_and_writes_nothing(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], address: str, message: str
) -> None:
    out = tmp_path / "out"
    assert study.main([*RUN, "--executor", "ray", "--address", address, "--out", str(out)]) == 2
    assert message in capsys.readouterr().err
    assert not (out / "run.json").exists()
