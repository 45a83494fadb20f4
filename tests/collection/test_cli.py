"""The collect command line: robosuite's flag names, case-insensitive names, resume settings."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from robosuite_sa.collection import MANIFEST, CollectionSettings
from robosuite_sa.scripts.collect import parse_collect_args


def test_names_are_case_insensitive_and_robosuites_flags_apply(tmp_path: Path) -> None:
    settings, args = parse_collect_args(
        [
            "--directory",
            str(tmp_path),
            "--task",
            "seasoning",
            "--mode",
            "ALIGNED",
            "--device",
            "Sim",
            "--robots",
            "panda",
            "--keep",
            "all",
            "--pos-sensitivity",
            "0.5",
            "--rot-sensitivity",
            "2",
            "--max_fr",
            "15",
            "--episodes",
            "3",
        ]
    )
    assert (settings.task, settings.mode, settings.device) == ("Seasoning", "aligned", "sim")
    assert settings.robots == ("Panda",) and settings.keep == "all"
    assert (settings.pos_sensitivity, settings.rot_sensitivity, settings.max_fr) == (0.5, 2, 15)
    assert args.episodes == 3


def test_the_default_device_is_the_gamepad(tmp_path: Path) -> None:
    settings, _ = parse_collect_args(["--directory", str(tmp_path)])
    assert settings.device == "gamepad" and settings.keep == "success"


@pytest.mark.parametrize(
    ("flag", "value", "listed"),
    [
        ("--task", "soup", "Seasoning"),
        ("--device", "spacemouse", "gamepad"),
        ("--keep", "x", "all"),
    ],
    ids=["task", "device", "keep"],
)
def test_unknown_names_exit_listing_the_allowed_ones(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], flag: str, value: str, listed: str
) -> None:
    with pytest.raises(SystemExit):
        parse_collect_args(["--directory", str(tmp_path), flag, value])
    err = capsys.readouterr().err
    assert value in err and listed in err


def test_resume_takes_unset_flags_from_the_session(tmp_path: Path) -> None:
    stored = CollectionSettings(task="Drink", mode="learning", device="sim", keep="all", seed=5)
    (tmp_path / MANIFEST).write_text(
        json.dumps({"settings": stored.to_dict(), "env": "Drink", "env_info": "{}"})
    )
    settings, _ = parse_collect_args(["--directory", str(tmp_path), "--resume", "--max_fr", "5"])
    assert settings == CollectionSettings(
        task="Drink", mode="learning", device="sim", keep="all", seed=5, max_fr=5.0
    )


def test_settings_round_trip_through_json() -> None:
    settings = CollectionSettings(task="Utensil", robots=("Panda",), horizon=40)
    assert CollectionSettings.from_dict(json.loads(json.dumps(settings.to_dict()))) == settings
