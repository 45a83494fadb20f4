"""Bad input of every kind gets a clear error before any work: empty paths, names given twice,
seeds out of range, hand-edited run.json, journal lines and settings files, a study directory
given to gather, files named in their errors."""

from __future__ import annotations

import json
from pathlib import Path

import h5py
import pytest
from helpers import journal_entry

from robosuite_sa.collection import CollectionSettings, DemoFileError
from robosuite_sa.collection.demo_playback import make_playback_env
from robosuite_sa.collection.directory import attempt_seed
from robosuite_sa.errors import InvalidConfig
from robosuite_sa.scripts import study
from robosuite_sa.scripts.collect import main as collect_main
from robosuite_sa.scripts.collect import parse_collect_args
from robosuite_sa.study.journal import JOURNAL_FILE, StudyJournal
from robosuite_sa.study.runner import StudySpec, study_preset


def _exits_2(capsys: pytest.CaptureFixture[str], call, *args) -> str:
    with pytest.raises(SystemExit) as exc:
        call(*args)
    assert exc.value.code == 2
    return capsys.readouterr().err


# -------------------------------------------------------------------------- empty paths
@pytest.mark.parametrize(
    ("app", "argv"),
    [
        ("collect", ["--device", "sim", "--directory", ""]),
        ("collect", ["gather", ""]),
        ("study", ["study1", "--out", ""]),
        ("study", ["--resume", ""]),
        ("playback", [""]),
        ("playback", ["demo.hdf5", "--video", ""]),
        ("demo", ["--out", ""]),
    ],
    ids=["collect-directory", "gather", "study-out", "study-resume", "playback", "video", "demo"],
)
def test_an_empty_path_is_refused_and_nothing_is_written_here(
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
    app: str,
    argv: list[str],
) -> None:
    from robosuite_sa.scripts import demo, playback

    monkeypatch.chdir(tmp_path)
    parse = {
        "collect": collect_main,
        "study": study.parse_args,
        "playback": playback.parse_args,
        "demo": demo.parse_args,
    }[app]
    err = _exits_2(capsys, parse, argv)
    assert "an empty path; give a file or directory name" in err
    assert list(tmp_path.iterdir()) == []


# -------------------------------------------------------------------------- names twice
@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["study2", "--modes", "teleop", "teleop"], "--modes gives teleop twice; give each once"),
        (["study2", "--modes", "aligned", "Aligned"], "--modes gives aligned twice"),
        (["sweep", "--modes", "aligned", "aligned"], "--modes gives aligned twice"),
        (["study2", "--tasks", "utensil", "Utensil"], "--tasks gives Utensil twice"),
        (["study1", "--tasks", "ReachCube", "ReachCube/1"], "'ReachCube/1' and 'ReachCube'"),
        (["sweep", "--grid", "rationality=5,5"], "'rationality=5,5': 5 is given twice"),
    ],
    ids=["modes", "modes-case", "sweep-modes", "tasks", "task-and-variant", "grid-values"],
)
def test_names_given_twice_are_refused_naming_them(
    capsys: pytest.CaptureFixture[str], argv: list[str], message: str
) -> None:
    assert message in _exits_2(capsys, study.parse_args, argv)


def test_the_api_refuses_a_mode_twice_too() -> None:
    with pytest.raises(InvalidConfig, match="`modes` gives 'teleop' twice"):
        study_preset("study1", modes=["teleop", "teleop"])
    with pytest.raises(InvalidConfig, match="`tasks` must be a list of names"):
        study_preset("study2", tasks="Utensil")
    spec = study_preset("study1")
    with pytest.raises(InvalidConfig, match="`conditions` gives 'ReachCube/0' twice"):
        StudySpec(name="x", conditions=spec.conditions[:1] * 2, modes=("teleop",), participants=1)


# -------------------------------------------------------------------------- seeds
@pytest.mark.parametrize(
    ("app", "seed"),
    [("collect", str(2**70)), ("collect", "-1"), ("demo", "-1"), ("demo", str(2**63))],
    ids=["collect-2**70", "collect-negative", "demo-negative", "demo-2**63"],
)
def test_every_app_checks_the_seed_alike_before_any_simulation(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], app: str, seed: str
) -> None:
    from robosuite_sa.scripts import demo

    if app == "collect":
        err = _exits_2(capsys, parse_collect_args, ["--directory", str(tmp_path), "--seed", seed])
    else:
        err = _exits_2(capsys, demo.parse_args, ["--seed", seed, "--out", str(tmp_path)])
    assert f"argument --seed: the seed must be in the range [0, 2**63), got {seed}" in err


def test_the_study_and_the_settings_use_the_same_seed_range(capsys) -> None:
    assert "--seed must be in the range [0, 2**63), got 9223372036854775808" in _exits_2(
        capsys, study.parse_args, ["study1", "--seed", str(2**63)]
    )
    with pytest.raises(InvalidConfig, match=r"`seed` must be in the range \[0, 2\*\*63\)"):
        CollectionSettings(seed=2**70)
    with pytest.raises(InvalidConfig, match="must be an integer"):
        CollectionSettings(seed=True)
    assert attempt_seed(2**63 - 2, 1) == 2**63 - 1
    with pytest.raises(InvalidConfig, match="the session's seeds are used up"):
        attempt_seed(2**63 - 2, 2)  # refused before the episode runs, not when it is written


# -------------------------------------------------------------------------- run.json
@pytest.mark.parametrize(
    ("edit", "message"),
    [
        ({"participants": "abc"}, "`participants` must be an integer, got the string 'abc'"),
        ({"participants": 1.5}, "`participants` must be an integer, got 1.5"),
        ({"participants": 0}, "`participants` must be at least 1, got 0"),
        ({"horizon": "abc"}, "`horizon` must be an integer, got the string 'abc'"),
        ({"modes": ["teleop", 5]}, "`modes` must be a list of strings, got ['teleop', 5]"),
        ({"modes": ["teleop", "fly"]}, "unknown mode 'fly'; allowed: teleop"),
        ({"modes": ["teleop", "teleop"]}, "`modes` gives teleop twice"),
        ({"tasks": "Utensil"}, "`tasks` must be a list of strings, got the string 'Utensil'"),
        ({"seed": True}, "`seed` must be an integer, got True"),
        ({"seed": -4}, "`seed` must be in the range [0, 2**63), got -4"),
        ({"study": "study9"}, "`study` must be study1, study2 or sweep, got 'study9'"),
        ({"grid": ["rationality=5"]}, "`grid` is for the sweep"),
    ],
    ids=[
        "participants-str",
        "participants-float",
        "participants-zero",
        "horizon-str",
        "modes-number",
        "modes-unknown",
        "modes-twice",
        "tasks-str",
        "seed-bool",
        "seed-negative",
        "study",
        "grid",
    ],
)
def test_a_hand_edited_run_json_is_named_with_its_field(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], edit: dict, message: str
) -> None:
    run = {"study": "study2", "participants": 1, "tasks": ["Utensil"], "seed": 0, "horizon": 20}
    run.update(edit)
    (tmp_path / "run.json").write_text(json.dumps(run))
    err = _exits_2(capsys, study.parse_args, ["--resume", str(tmp_path)])
    assert f"{tmp_path / 'run.json'}: {message}" in err


# -------------------------------------------------------------------------- journal lines
def _journal(tmp_path: Path, *lines: str) -> Path:
    run = {"study": "study1", "participants": 1, "tasks": ["ReachCube/0"], "modes": ["teleop"]}
    (tmp_path / "run.json").write_text(json.dumps(run))
    (tmp_path / JOURNAL_FILE).write_text("".join(line + "\n" for line in lines))
    return tmp_path


GOOD = json.dumps(journal_entry())


@pytest.mark.parametrize(
    ("line", "message"),
    [
        ("{}", "line 2: `key` is missing"),
        ("[1, 2]", "line 2: the line must be a JSON object, got [1, 2]"),
        ("not json", "line 2: Expecting value"),
        (json.dumps(journal_entry(total_inputs="abc")), "`row.total_inputs` must be an integer"),
        (json.dumps(journal_entry(success="yes")), "`row.success` must be true or false"),
        (json.dumps({**journal_entry(), "row": {}}), "`row.participant` is missing"),
        (json.dumps({**journal_entry(), "seeds": [1, 2]}), "`seeds` [1, 2] differ from the row's"),
        (json.dumps({**journal_entry(), "key": "k"}), "`key` must be [study, participant"),
        (
            json.dumps(journal_entry(mode="aligned") | {"key": json.loads(GOOD)["key"]}),
            "`row.mode` is 'aligned' but the line's `key` says 'teleop'",
        ),
        (GOOD, "line 2: episode"),
    ],
    ids=[
        "empty-object",
        "not-an-object",
        "not-json",
        "total-inputs-str",
        "success-str",
        "row-empty",
        "seeds",
        "key",
        "key-and-row-disagree",
        "twice",
    ],
)
def test_a_hand_edited_journal_line_is_named_with_file_line_and_field(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], line: str, message: str
) -> None:
    directory = _journal(tmp_path, GOOD, line, json.dumps(journal_entry(mode="learning")))
    with pytest.raises(InvalidConfig) as exc:
        StudyJournal(directory, {}, resume=True)
    assert f"{directory / JOURNAL_FILE}, line 2" in str(exc.value)
    assert message in str(exc.value)
    assert study.main(["--resume", str(directory), "--no-progress"]) == 2  # no traceback
    assert message in capsys.readouterr().err


def test_a_whole_last_line_without_its_newline_is_kept_and_mended(tmp_path: Path) -> None:
    directory = _journal(tmp_path, GOOD)
    path = directory / JOURNAL_FILE
    path.write_text(GOOD)  # the newline lost, the record whole
    journal = StudyJournal(directory, {}, resume=True)
    journal.close()
    assert list(journal.done) == [json.loads(GOOD)["key"]]
    assert path.read_text() == GOOD + "\n"  # the next record starts on a line of its own


# -------------------------------------------------------------------------- settings files
def test_a_string_where_the_robots_list_belongs_is_one_robot(tmp_path: Path) -> None:
    data = {"settings": {"device": "sim", "robots": "Panda"}, "env": "ReachCube", "env_info": "{}"}
    (tmp_path / "collection.json").write_text(json.dumps(data))
    (tmp_path / "episodes").mkdir()
    settings, _ = parse_collect_args(["--directory", str(tmp_path), "--resume"])
    assert settings.robots == ("Panda",)  # not ('P', 'a', 'n', 'd', 'a')
    assert CollectionSettings(robots="UR5e").robots == ("UR5e",)


@pytest.mark.parametrize(
    ("settings", "message"),
    [
        ({"robots": [3]}, "`robots` must be a list of robot names, got [3]"),
        ({"horizon": "abc"}, "`horizon` must be an integer of at least 1, got 'abc'"),
        ({"task": ["Drink"]}, "`task` must be a name, got ['Drink']"),
        ({"window": "yes"}, "`window` must be true or false, got 'yes'"),
    ],
    ids=["robots", "horizon", "task", "window"],
)
def test_a_hand_edited_collection_json_names_the_file_and_field(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], settings: dict, message: str
) -> None:
    data = {"settings": {"device": "sim", **settings}, "env": "ReachCube", "env_info": "{}"}
    (tmp_path / "collection.json").write_text(json.dumps(data))
    err = _exits_2(capsys, parse_collect_args, ["--directory", str(tmp_path), "--resume"])
    assert f"{tmp_path / 'collection.json'}: {message}" in err


# -------------------------------------------------------------------------- wrong directory
def test_gather_on_a_study_directory_says_it_is_no_collection(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    _journal(tmp_path, GOOD)
    assert collect_main(["gather", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert f"{tmp_path} is not a collection directory (it has no episodes/" in err
    assert (
        f"it holds a study (run.json, episodes.jsonl): `robosuite-sa-study --resume {tmp_path}`"
        in err
    )
    assert "qualifies" not in err and not (tmp_path / "demo.hdf5").exists()
    empty = tmp_path / "empty"
    empty.mkdir()
    assert collect_main(["gather", str(empty)]) == 2
    assert "give the directory robosuite-sa-collect --directory wrote" in capsys.readouterr().err


def test_a_bad_env_info_names_the_file(tmp_path: Path) -> None:
    path = tmp_path / "demo.hdf5"
    with h5py.File(path, "w") as f:
        f.create_group("data").attrs["env_info"] = "{not json"
    with h5py.File(path, "r") as f, pytest.raises(DemoFileError) as exc:
        make_playback_env(f["data"].attrs)
    assert str(exc.value).startswith(f"{path}: `data` attribute `env_info` is not JSON")
