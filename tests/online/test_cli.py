"""robosuite-sa-online's export and report on answers given through the server, and its
refusals of bad input."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest

from robosuite_sa.online.app import create_app
from robosuite_sa.online.serving import serve_in_thread
from robosuite_sa.scripts.online import main

from .helpers import enrol, make_study, request


def _participant(base: str, study, let_go_with: bool, let_go_without: bool, *, finish=True):
    url = enrol(base)
    number = len(study.store.participants())
    request(url, {"step": 0, "choice": "continue"})
    request(url, {"step": 1, "choice": "green square"})
    for step, (_, condition) in enumerate(study.order(number), start=2):
        if not finish and step == 7:
            return
        go = let_go_with if condition == "with_interface" else let_go_without
        choice = "continue" if go else "steer:green square"
        request(url, {"step": step, "choice": choice, "response_ms": 400 + step})
    request(url, {"step": 12, "choice": "submit", "preferred_belief_shown": 6 if finish else 2})


def test_export_and_report_compute_the_papers_comparison(tmp_path, capsys) -> None:
    study = make_study(tmp_path / "study")
    with serve_in_thread(create_app(study)) as base:
        # three who let go with the interface and steer without, one the other way round,
        # one who did not finish, one who failed the qualifying question
        for w, wo in [(True, False), (True, False), (True, False), (False, True)]:
            _participant(base, study, w, wo)
        _participant(base, study, True, True, finish=False)
        bad = enrol(base)
        request(bad, {"step": 0, "choice": "continue"})
        request(bad, {"step": 1, "choice": "blue triangle"})
    assert main(["export", str(tmp_path / "study"), "--out", str(tmp_path / "a.csv")]) == 0
    rows = list(csv.DictReader((tmp_path / "a.csv").open()))
    rounds = [r for r in rows if r["kind"] == "interaction"]
    assert len(rounds) == 4 * 10 + 5
    first = [r for r in rounds if r["participant"] == "1"]
    assert [int(r["order"]) for r in first] == list(range(1, 11))
    assert {r["let_go"] for r in first if r["condition"] == "with_interface"} == {"1"}
    assert main(["report", str(tmp_path / "study"), "--out", str(tmp_path / "r")]) == 0
    summary = json.loads((tmp_path / "r" / "report.json").read_text())
    assert summary["analysed"] == 4 and summary["participants"] == 6
    assert {(x["participant"], x["status"]) for x in summary["left_out"]} == {
        (5, "not finished"),
        (6, "not qualified"),
    }
    assert summary["let_go_with"] == 0.75 and summary["let_go_without"] == 0.25
    assert summary["ttest"]["df"] == 3
    assert np.isclose(summary["ttest"]["mean_diff"], 0.5)
    assert summary["likert"]["preferred_belief_shown"]["mean"] == 6.0
    report = (tmp_path / "r" / "report.md").read_text()
    assert "t(3) = 1.000" in report and "not qualified" in report
    # the figure draws the two means: the bar with the interface (orange) three times the
    # height of the one without (blue), 0.75 against 0.25
    from PIL import Image

    img = np.asarray(Image.open(tmp_path / "r" / "let_go.png").convert("RGB")).astype(int)
    heights = {}
    for name, rgb in (("without", (0x4C, 0x72, 0xB0)), ("with", (0xDD, 0x84, 0x52))):
        rows = np.nonzero((np.abs(img - rgb).sum(axis=2) < 12).any(axis=1))[0]
        heights[name] = rows.max() - rows.min() + 1
    assert heights["with"] / heights["without"] == pytest.approx(3.0, rel=0.05)


def test_bad_input_exits_2_naming_it(tmp_path, capsys) -> None:
    assert main(["report", str(tmp_path / "none"), "--out", str(tmp_path / "r")]) == 2
    assert "no online study here" in capsys.readouterr().err
    bad = tmp_path / "bad.toml"
    bad.write_text("[[settings]]\nid = 'a'\n")
    assert main(["serve", "--out", str(tmp_path / "s"), "--settings", str(bad)]) == 2
    assert "missing field `robot_start`" in capsys.readouterr().err
    assert main(["serve", "--out", str(tmp_path / "s"), "--animation-s", "0"]) == 2
    assert "--animation-s must be in [0.05, 60]" in capsys.readouterr().err
    assert main(["simulate", "--url", "http://127.0.0.1:9", "--participants", "0"]) == 2
    assert "--participants must be in [1, 1000]" in capsys.readouterr().err


def test_a_directory_keeps_the_settings_it_was_started_with(tmp_path, capsys) -> None:
    from robosuite_sa.online.settings import load_settings
    from robosuite_sa.scripts.online import _parser, _study

    one = tmp_path / "one.toml"
    import importlib.resources as res

    paper = res.files("robosuite_sa.online").joinpath("settings_files/paper.toml").read_text()
    one.write_text(paper.replace("steps = 36", "steps = 12"))
    out = tmp_path / "study"
    study = _study(_parser().parse_args(["serve", "--out", str(out), "--settings", str(one)]))
    assert study.settings.steps == 12
    again = _study(_parser().parse_args(["serve", "--out", str(out)]))
    assert again.settings.steps == 12 and load_settings(out / "settings.toml").steps == 12
    two = tmp_path / "two.toml"
    two.write_text(paper)
    assert main(["serve", "--out", str(out), "--settings", str(two)]) == 2
    assert "was started with other settings" in capsys.readouterr().err
