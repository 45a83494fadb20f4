"""The sweep's studies come from one function: what the command checks is what it runs, and
its defaults are sweep.py's."""

from __future__ import annotations

from pathlib import Path

import pytest

from robosuite_sa.scripts import study
from robosuite_sa.study import sweep
from robosuite_sa.study.runner import Condition
from robosuite_sa.study.sweep import (
    DEFAULT_GRID,
    DEFAULT_MODES,
    DEFAULT_PARTICIPANTS,
    DEFAULT_TASKS,
    sweep_specs,
)

# every option the sweep's specs take, given (tasks and modes matched case-insensitively)
ARGS = ["sweep", "--grid", "rationality=5,80", "--tasks", "reachcube", "--participants", "1"]
ARGS += ["--modes", "teleop", "ALIGNED", "--seed", "7"]


def test_the_cells_are_named_pinned_and_ordered_as_the_grid() -> None:
    specs = sweep_specs({"rationality": [5, 80], "effort": [0.6]}, participants=2, seed=3)
    assert [s.name for s in specs] == [
        "sweep rationality=5, effort=0.6",
        "sweep rationality=80, effort=0.6",
    ]
    assert [dict(s.distribution.fixed) for s in specs] == [
        {"effort": 0.6, "rationality": 5.0},
        {"effort": 0.6, "rationality": 80.0},
    ]
    assert {(s.participants, s.seed, s.modes) for s in specs} == {(2, 3, DEFAULT_MODES)}
    assert {s.conditions for s in specs} == {tuple(Condition(t, t) for t in DEFAULT_TASKS)}


def test_the_command_checks_the_sweeps_own_specs_with_its_defaults(tmp_path: Path) -> None:
    args = study.parse_args(["sweep", "--out", str(tmp_path)])
    assert args.specs == sweep_specs(DEFAULT_GRID)
    assert args.specs[0].participants == DEFAULT_PARTICIPANTS
    given = study.parse_args([*ARGS, "--horizon", "20", "--out", str(tmp_path)])
    assert given.specs == sweep_specs(
        {"rationality": [5.0, 80.0]},
        participants=1,
        tasks=["ReachCube"],
        modes=["teleop", "aligned"],
        seed=7,
        horizon=20,
    )


class _Ran(Exception):
    pass


def test_the_command_runs_the_specs_it_checked(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    args = study.parse_args([*ARGS, "--out", str(tmp_path)])
    ran = []

    def run_studies(specs, **kwargs):
        ran.extend(specs)
        raise _Ran  # no episode: the specs are what is compared

    monkeypatch.setattr(sweep, "run_studies", run_studies)
    with pytest.raises(_Ran):
        study._run(args, executor=None, journal=None)
    assert ran == args.specs


def test_the_help_names_the_sweeps_defaults(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit):
        study.parse_args(["--help"])
    help_text = " ".join(capsys.readouterr().out.split())  # argparse wraps the lines
    assert f"the sweep's {DEFAULT_PARTICIPANTS})" in help_text
    assert f"the sweep's {' '.join(DEFAULT_TASKS)})" in help_text
    assert f"the sweep's {' '.join(DEFAULT_MODES)})" in help_text
    assert "(default release_threshold=0.4,0.6,0.8 rationality=5,20,80)" in help_text
