"""``robosuite-sa-study --population``: the named populations and population files."""

from __future__ import annotations

from pathlib import Path

import pytest

from robosuite_sa.operators.participant_model import ParticipantDistribution
from robosuite_sa.operators.populations import population, population_document, write_population
from robosuite_sa.scripts import study


def test_a_named_population_is_what_the_study_draws_from(tmp_path: Path) -> None:
    args = study.parse_args(["study1", "--population", "people", "--out", str(tmp_path / "o")])
    assert args.specs[0].distribution == population("people")
    assert args.run["population"] == {"name": "people"}
    plain = study.parse_args(["study1", "--out", str(tmp_path / "p")])
    assert (
        plain.specs[0].distribution == ParticipantDistribution() and "population" not in plain.run
    )


def test_a_population_file_is_recorded_with_its_digest(tmp_path: Path) -> None:
    dist = ParticipantDistribution(ranges=(("release_threshold", 0.5, 0.55),))
    path = write_population(tmp_path / "mine.json", population_document(dist, name="mine"))
    args = study.parse_args(["study2", "--population", str(path), "--out", str(tmp_path / "o")])
    assert args.specs[0].distribution == dist
    assert args.run["population"]["path"] == str(path.resolve())
    assert len(args.run["population"]["sha256"]) == 64


@pytest.mark.parametrize(
    ("value", "words"),
    [("robots", "unknown population 'robots'"), ("missing.json", "no such population file")],
)
def test_a_bad_population_exits_2_naming_it(tmp_path: Path, capsys, value, words) -> None:
    with pytest.raises(SystemExit) as stop:
        study.parse_args(["study1", "--population", value, "--out", str(tmp_path / "o")])
    assert stop.value.code == 2
    err = capsys.readouterr().err
    assert words in err.lower() and "--population" in err


def test_the_sweep_refuses_a_population(tmp_path: Path, capsys) -> None:
    with pytest.raises(SystemExit):
        study.parse_args(["sweep", "--population", "people", "--out", str(tmp_path / "o")])
    assert "are for study1 and study2" in capsys.readouterr().err
