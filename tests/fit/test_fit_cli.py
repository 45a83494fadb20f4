"""robosuite-sa-fit on a recorded study: every output, read as a user would; bad input exits 2."""

from __future__ import annotations

import csv
import json

import pytest

from robosuite_sa.fit.participants import load_participants
from robosuite_sa.fit.run import OUTPUTS
from robosuite_sa.scripts import fit

pytestmark = pytest.mark.sim


@pytest.fixture(scope="module")
def fitted(recorded, tmp_path_factory):
    out = tmp_path_factory.mktemp("fit")
    code = fit.main([str(recorded.root), "--out", str(out), "--resamples", "50", "--no-progress"])
    assert code == 0
    return out


def test_every_output_is_written_and_agrees_with_the_data(recorded, fitted) -> None:
    for name in OUTPUTS:
        assert (fitted / name).stat().st_size > 0, name
    doc = json.loads((fitted / "fit.json").read_text())
    steps = sum(len(t.eef) - 1 for t in recorded.traces.values())
    assert doc["episodes"] == 2 and doc["steps"] == steps and doc["skipped"] == []
    assert set(doc["participants"]["study1/p000"]) == {"teleop", "communication"}
    with open(fitted / "communication_effect.csv") as fh:
        rows = list(csv.DictReader(fh))
    for mode in ("teleop", "communication"):  # every step of a mode in one cell per action
        counted = sum(
            int(r["steps"]) for r in rows if r["mode"] == mode and r["action"] == "let go"
        )
        assert counted + doc["communication"]["left_out_steps"][mode] == next(
            len(t.eef) - 1 for m, t in recorded.traces.items() if m == mode
        )
    models = {(m["participant"], m["mode"]) for m in doc["human_models"]}
    assert models == {("study1/p000", "teleop"), ("study1/p000", "communication")}
    report = (fitted / "report.md").read_text()
    assert "2 episodes" in report and "What could not be fitted, and why" in report


def test_the_participants_file_is_one_the_study_accepts(recorded, fitted) -> None:
    (entry,) = load_participants(fitted / "participants.json")
    assert entry.id == "study1/p000"
    truth = recorded.episodes[0].params
    assert entry.fitted["effort"] == pytest.approx(truth.effort, abs=0.05)
    assert "slow_radius" in entry.drawn and "slow_radius" in entry.notes


def test_a_fit_is_not_overwritten_without_force(recorded, fitted, capsys) -> None:
    with pytest.raises(SystemExit) as err:
        fit.main([str(recorded.root), "--out", str(fitted)])
    assert err.value.code == 2
    assert "holds a fit already" in capsys.readouterr().err


def test_an_empty_directory_exits_2_naming_it(tmp_path, capsys) -> None:
    (tmp_path / "empty").mkdir()
    assert fit.main([str(tmp_path / "empty"), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert f"{tmp_path / 'empty'} holds no recorded episodes" in err
    assert not (tmp_path / "out" / "fit.json").exists()


@pytest.mark.parametrize(
    ("argv", "words"),
    [
        (["", "--out", "OUT"], "an empty path"),
        (["IN", "--out", ""], "an empty path"),
        (["IN", "--out", "OUT", "--resamples", str(10**12)], "--resamples must be in [0, 100000]"),
    ],
    ids=["empty-input", "empty-out", "huge-resamples"],
)
def test_empty_paths_and_huge_resamples_exit_2(tmp_path, capsys, argv, words) -> None:
    # Issue 35: `--out ''` wrote into the current directory, an empty input read it, and
    # --resamples 10**12 was a MemoryError.
    (tmp_path / "IN").mkdir()
    argv = [str(tmp_path / a) if a in ("IN", "OUT") else a for a in argv]
    with pytest.raises(SystemExit) as exc:
        fit.main(argv)
    assert exc.value.code == 2 and words in capsys.readouterr().err
    assert not (tmp_path / "OUT").exists()
