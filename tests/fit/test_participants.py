"""participants.json: written and read back, checked, and run by the study in place of draws."""

from __future__ import annotations

import json
from dataclasses import fields, replace

import pytest

from robosuite_sa.errors import InvalidConfig
from robosuite_sa.fit.participants import (
    FittedParticipant,
    load_participants,
    write_participants,
)
from robosuite_sa.operators.participant_model import OperatorParams
from robosuite_sa.scripts import study
from robosuite_sa.study.runner import build_episodes, participant_params, study_preset

FITTED = [
    FittedParticipant("a", {"release_threshold": 0.3, "reaction_delay_s": 0.5}, {"x": "y"}),
    FittedParticipant("b", {"release_threshold": 0.9, "effort": 0.4}),
]


@pytest.fixture
def file(tmp_path):
    return write_participants(tmp_path / "participants.json", FITTED, {"from": "test"})


def test_a_written_file_reads_back(file) -> None:
    back = load_participants(file)
    assert [(p.id, p.fitted, p.notes) for p in back] == [(p.id, p.fitted, p.notes) for p in FITTED]
    doc = json.loads(file.read_text())
    assert "release_threshold" not in doc["participants"][0]["drawn"]
    assert "effort" in doc["participants"][0]["drawn"]


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (lambda d: d.update(format="other"), "is not a participants file"),
        (lambda d: d.update(participants=[]), "non-empty list"),
        (lambda d: d["participants"][1]["fitted"].update(nerve=1.0), r"participants\[1\].*nerve"),
        (lambda d: d["participants"][0]["fitted"].update(effort="high"), "finite number"),
        (lambda d: d["participants"][0]["fitted"].update(release_threshold=2.0), "release_thr"),
    ],
    ids=["format", "empty", "unknown field", "not a number", "out of range"],
)
def test_a_bad_file_names_itself_and_what_is_wrong(file, edit, message) -> None:
    doc = json.loads(file.read_text())
    edit(doc)
    file.write_text(json.dumps(doc))
    with pytest.raises(InvalidConfig, match=message) as err:
        load_participants(file)
    assert str(file) in str(err.value)


def test_not_json_and_missing_are_errors(tmp_path) -> None:
    (tmp_path / "p.json").write_text("{")
    with pytest.raises(InvalidConfig, match="not a readable JSON"):
        load_participants(tmp_path / "p.json")
    with pytest.raises(InvalidConfig, match="no such participants file"):
        load_participants(tmp_path / "none.json")


def test_fitted_fields_are_pinned_and_the_others_drawn_as_before() -> None:
    spec = study_preset("study2", participants=2)
    pinned = replace(spec, participants_fixed=tuple(p.pinned() for p in FITTED))
    for p, fitted in enumerate(FITTED):
        drawn, got = participant_params(spec, p), participant_params(pinned, p)
        for f in fields(OperatorParams):
            if f.name in fitted.fitted:
                assert getattr(got, f.name) == fitted.fitted[f.name]
            elif f.name != "slow_radius":  # its stability floor follows the pinned delay
                assert getattr(got, f.name) == getattr(drawn, f.name), f.name
    episodes = build_episodes(pinned)
    assert {e.params.release_threshold for e in episodes if e.participant == 1} == {0.9}
    with pytest.raises(InvalidConfig, match="only 2 participants are given"):
        replace(spec, participants=3, participants_fixed=pinned.participants_fixed)


def test_the_study_runs_the_files_participants(file, tmp_path, capsys) -> None:
    out = tmp_path / "out"
    args = study.parse_args(["study2", "--participants-from", str(file), "--out", str(out)])
    assert args.participants == 2
    (spec,) = args.specs
    assert spec.participants_fixed == tuple(p.pinned() for p in FITTED)
    assert args.run["participants_from"]["path"] == str(file.resolve())
    # --resume takes the file again, and refuses it once it changed
    out.mkdir()
    (out / "run.json").write_text(json.dumps(args.run))
    again = study.parse_args(["--resume", str(out)])
    assert again.specs[0].participants_fixed == spec.participants_fixed
    file.write_text(file.read_text().replace("0.9", "0.8"))
    with pytest.raises(SystemExit):
        study.parse_args(["--resume", str(out)])
    assert f"{file.resolve()} changed or went since the run started" in capsys.readouterr().err


def test_the_study_refuses_a_bad_file_and_the_sweep(file, tmp_path, capsys) -> None:
    with pytest.raises(SystemExit):
        study.parse_args(["sweep", "--participants-from", str(file), "--out", str(tmp_path)])
    assert "for study1 and study2" in capsys.readouterr().err
    (tmp_path / "bad.json").write_text("[]")
    with pytest.raises(SystemExit):
        study.parse_args(["study2", "--participants-from", str(tmp_path / "bad.json")])
    assert "bad.json is not a participants file" in capsys.readouterr().err


def test_record_asks_every_episode_for_its_file(tmp_path) -> None:
    out = tmp_path / "out"
    args = study.parse_args(["study1", "--participants", "2", "--record", "--out", str(out)])
    (spec,) = args.specs
    assert spec.record_dir == str(out / "recorded") and args.run["record"] is True
    files = [e.record_to for e in build_episodes(spec)]
    assert len(set(files)) == len(files) == 2 * 3 * 3  # participants x layouts x modes
    assert all(f.startswith(str(out / "recorded" / "study1" / "p00")) for f in files)
    plain = study.parse_args(["study1", "--participants", "2", "--out", str(out)])
    assert plain.specs[0].record_dir is None and "record" not in plain.run
