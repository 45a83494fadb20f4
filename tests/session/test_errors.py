"""Bad input gets a clear error before anything starts."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest
from session_run import OPTIONS

from robosuite_sa.scripts.session import main

pytestmark = pytest.mark.usefixtures("quit_pygame")


def _run(argv: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str]:
    try:
        code = main(argv)
    except SystemExit as exc:  # argparse's errors
        code = int(exc.code or 0)
    return code, capsys.readouterr().err


@pytest.mark.parametrize("bad", ["0", "-2", "seven", "1.5"])
def test_a_participant_number_is_a_positive_integer(
    bad: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    code, err = _run([*OPTIONS, "--participant", bad, "--out", str(tmp_path / "p")], capsys)
    assert code == 2 and "positive integer" in err and bad in err
    assert not (tmp_path / "p").exists()


def _session_dir(directory: Path, participant: int) -> None:
    directory.mkdir()
    run = {"kind": "robosuite-sa session", "participant": participant, "options": {}}
    (directory / "run.json").write_text(json.dumps(run))


@pytest.mark.parametrize(
    ("make", "message"),
    [
        (lambda d: _session_dir(d, 3), "holds participant 3's session, not participant 1's"),
        (lambda d: _session_dir(d, 1), "--resume"),
        (
            lambda d: (
                d.mkdir(),
                (d / "run.json").write_text("{}"),
                (d / "episodes.jsonl").write_text(""),
            ),
            "holds a simulated study",
        ),
        (lambda d: (d.mkdir(), (d / "collection.json").write_text("{}")), "holds a collection"),
        (lambda d: (d.mkdir(), (d / "notes.txt").write_text("x")), "not empty (notes.txt)"),
        (lambda d: d.write_text("x"), "is a file"),
    ],
)
def test_an_out_that_holds_something_else_is_refused(
    make, message: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "out"
    make(out)
    before = sorted(p.name for p in out.iterdir()) if out.is_dir() else None
    code, err = _run([*OPTIONS, "--participant", "1", "--out", str(out)], capsys)
    assert code == 2 and message in err
    assert (sorted(p.name for p in out.iterdir()) if out.is_dir() else None) == before


@pytest.mark.parametrize(
    ("text", "message"),
    [
        (
            '[scale]\npoints = 12\nlow = "a"\nhigh = "b"\n[[items]]\nid = "x"\ntext = "t"\n'
            'when = "condition"\n',
            "2 to 11",
        ),
        (
            '[scale]\npoints = 5\nlow = "a"\nhigh = "b"\n[[items]]\nid = "x"\nwhen = "condition"\n',
            "`text` is missing",
        ),
        ('[[items]]\nid = "x"\ntext = "t"\nwhen = "condition"\n', "`scale` is missing"),
    ],
)
def test_a_bad_questionnaire_is_refused_naming_the_file(
    text: str, message: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "q.toml"
    path.write_text(text)
    out = tmp_path / "out"
    code, err = _run(
        [*OPTIONS, "--participant", "1", "--out", str(out), "--questionnaire", str(path)], capsys
    )
    assert code == 2 and message in err and str(path) in err
    assert not out.exists()


def test_no_gamepad_says_so_and_suggests_the_keyboard(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("DISPLAY", ":99")  # a display is there (SDL's dummy driver draws)
    argv = [*OPTIONS, "--participant", "1", "--out", str(tmp_path / "p")]
    argv[argv.index("sim")] = "gamepad"
    code, err = _run(argv, capsys)
    assert code == 4 and "no gamepad connected" in err and "--device keyboard" in err
    assert not (tmp_path / "p").exists()


def test_no_display_says_so_and_points_to_sim(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    argv = [*OPTIONS, "--participant", "1", "--out", str(tmp_path / "p")]
    argv[argv.index("sim")] = "keyboard"
    code, err = _run(argv, capsys)
    assert code == 3 and "needs a display" in err and "--device sim" in err
    assert not (tmp_path / "p").exists()


def test_answers_are_for_sim_only_and_resume_needs_a_session(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    argv = [*OPTIONS, "--participant", "1", "--out", str(tmp_path / "p"), "--answers", "a.toml"]
    argv[argv.index("sim")] = "keyboard"
    code, err = _run(argv, capsys)
    assert code == 2 and "--answers is for --device sim" in err
    (tmp_path / "empty").mkdir()
    code, err = _run(["--resume", str(tmp_path / "empty")], capsys)
    assert code == 2 and "no run.json" in err


def test_a_directory_in_use_is_refused_naming_its_holder(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from robosuite_sa.locking import DirectoryLock

    out = tmp_path / "p01"
    _session_dir(out, 1)
    with DirectoryLock(out, "session"):
        code, err = _run(["--resume", str(out)], capsys)
    assert code == 2 and "another session, or a report, is using it" in err
    assert f"pid {os.getpid()}" in err


@pytest.mark.parametrize("huge", ["10001", "9223372036854775808", str(10**30)])
def test_a_huge_participant_number_is_refused_at_once(
    huge: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # Issue 35: the design simulates every participant up to P, so 10**30 never ended.
    code, err = _run([*OPTIONS, "--participant", huge, "--out", str(tmp_path / "p")], capsys)
    assert code == 2 and "must be at most 10000" in err and huge in err
    assert not (tmp_path / "p").exists()


def test_a_questionnaire_that_is_not_utf8_is_named(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # Issue 35: a Latin-1 file raised UnicodeDecodeError.
    path = tmp_path / "q.toml"
    path.write_bytes('name = "caf\xe9"\n'.encode("latin-1"))
    out = tmp_path / "out"
    code, err = _run(
        [*OPTIONS, "--participant", "1", "--out", str(out), "--questionnaire", str(path)], capsys
    )
    assert code == 2 and "not UTF-8 text (byte 11)" in err and str(path) in err
    assert not out.exists()


@pytest.mark.parametrize(
    "text", ["word " * 120, "line\\n" * 20], ids=["600-characters", "20-lines"]
)
def test_an_item_too_long_for_its_screen_is_refused_before_the_session(
    text: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # Issue 35: it passed the file check, then crashed the first questionnaire screen
    # ("could not broadcast (20,11,3) into (0,11,3)") and every resume after it.
    path = tmp_path / "q.toml"
    path.write_text(
        '[scale]\npoints = 7\nlow = "a"\nhigh = "b"\n[[items]]\nid = "long"\n'
        f'text = "{text}"\nwhen = "session"\n'
    )
    out = tmp_path / "out"
    code, err = _run(
        [*OPTIONS, "--participant", "1", "--out", str(out), "--questionnaire", str(path)], capsys
    )
    assert code == 2 and "item `long` takes" in err and "fit: shorten it" in err
    assert str(path) in err and not out.exists()


def test_the_question_screen_refuses_what_does_not_fit_instead_of_crashing() -> None:
    from robosuite_sa.errors import InvalidConfig
    from robosuite_sa.render.screens import ScreenPainter

    painter = ScreenPainter(512)
    frame, _ = painter.likert("Question 1 of 1", "word " * 40, 7, "a", "b", 4)
    assert frame.shape == (512, 512, 3)
    with pytest.raises(InvalidConfig, match="lines on the question screen"):
        painter.likert("Question 1 of 1", "word " * 120, 7, "a", "b", 4)
