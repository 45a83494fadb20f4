"""Whole sessions with --device sim: the rows, answers and demos, and the report on them."""

from __future__ import annotations

import json
from pathlib import Path

import h5py
import numpy as np
import pytest
from scipy import stats
from session_run import ANSWERS, read_jsonl

from robosuite_sa.collection.demo_playback import make_playback_env, playback_demo
from robosuite_sa.session.design import build_design
from robosuite_sa.study.journal import ROW_FIELDS

pytestmark = [pytest.mark.sim]

CELLS = [(t, m) for t in ("Seasoning", "Drink") for m in ("teleop", "learning", "aligned")]


def test_rows_follow_the_latin_square_and_practice_is_flagged(
    two_sessions: dict[int, Path],
) -> None:
    orders = {}
    for p, out in two_sessions.items():
        rows = [e["row"] for e in read_jsonl(out / "episodes.jsonl")]
        trials = [1, 2, 3, 3, 4, 5, 6, 7, 8] if p == 2 else list(range(1, 9))
        assert [r["trial"] for r in rows] == trials
        for r in rows:
            assert set(ROW_FIELDS) <= set(r) and r["participant"] == p
            assert r["steps_recorded"] >= r["steps"] >= 1 and r["achieved_hz"] > 0
            assert r["device"] == "sim"
            assert (
                r["repeated"]
                == (r["attempt"] == 2)
                == (p == 2 and r["trial"] == 3 and r is rows[3])
            )
        invalid = read_jsonl(out / "invalid.jsonl")
        assert [(m["trial_id"], m["attempt"]) for m in invalid] == ([("t03", 1)] if p == 2 else [])
        ended = {r["trial"]: r["ended"] for r in rows}
        assert (ended[4] == "gave_up") == (p == 2)
        if p == 2:
            gave_up = rows[4]
            assert gave_up["steps_recorded"] == 4 and not gave_up["success"]
            assert gave_up["paused_s"] > 0
        rows = [r for r in rows if (r["trial_id"], r["attempt"]) != ("t03", 1) or p == 1]
        practice = [r for r in rows if r["practice"]]
        assert [(r["task"], r["mode"]) for r in practice] == [
            ("Seasoning", "teleop"),
            ("Drink", "teleop"),
        ] or sorted(r["task"] for r in practice) == ["Drink", "Seasoning"]
        counted = [(r["condition"], r["mode"]) for r in rows if not r["practice"]]
        session = json.loads((out / "session.json").read_text())
        assert counted == [tuple(c) for c in session["design"]["order"]]
        design = build_design(
            "study2", p, tasks=["Seasoning", "Drink"], modes=["teleop", "learning", "aligned"]
        )
        assert counted == design.order and session["design"]["square_row"] == p - 1
        orders[p] = counted
        assert sorted(counted) == sorted(CELLS)
    assert orders[1] != orders[2]


def test_answers_are_the_files_and_each_demo_replays(two_sessions: dict[int, Path]) -> None:
    for p, out in two_sessions.items():
        answers = read_jsonl(out / "answers.jsonl")
        # teleop: one item; learning and aligned: four each, per task; the repeated trial
        # asked once, after its valid attempt
        assert len(answers) == 2 * (1 + 4 + 4)
        assert len({(a["trial_id"], a["item"]) for a in answers}) == len(answers)
        given = ANSWERS[p]
        for a in answers:
            want = given.get(a["item"], 4)
            want = want.get(a["mode"], 4) if isinstance(want, dict) else want
            assert a["answer"] == want and a["participant"] == p
        rows = [e["row"] for e in read_jsonl(out / "episodes.jsonl")]
        for task in ("Seasoning", "Drink"):
            with h5py.File(out / "demos" / task / "demo.hdf5", "r") as f:
                env = make_playback_env(f["data"].attrs)
                try:
                    demos = sorted(f["data"], key=lambda n: int(n.split("_")[1]))
                    mine = [r for r in rows if r["task"] == task]  # every attempt's demo
                    assert len(demos) == len(mine)
                    for name, row in zip(demos, mine, strict=True):
                        group = f["data"][name]
                        assert group.attrs["mode"] == row["mode"]
                        result = playback_demo(env, group, name=name)
                        assert result.steps == row["steps_recorded"]
                        assert result.max_divergence <= 1e-6
                        assert result.replayed_success == row["success"]
                finally:
                    env.close()


def test_report_computes_the_tables_from_the_rows_and_answers(
    two_sessions: dict[int, Path], tmp_path: Path
) -> None:
    from robosuite_sa.scripts.study import main

    assert main(["report", str(two_sessions[2]), str(two_sessions[1]), "--out", str(tmp_path)]) == 0
    summary = json.loads((tmp_path / "summary.json").read_text())
    rows = {
        p: [e["row"] for e in read_jsonl(d / "episodes.jsonl") if not e["row"]["practice"]]
        for p, d in two_sessions.items()
    }

    def inputs(p: int, task: str, mode: str) -> float:
        return next(r["total_inputs"] for r in rows[p] if r["task"] == task and r["mode"] == mode)

    test = next(
        t
        for t in summary["tests"]
        if t["task"] == "Drink" and {t["a"], t["b"]} == {"aligned", "teleop"}
    )
    a = [inputs(p, "Drink", test["a"]) for p in (1, 2)]
    b = [inputs(p, "Drink", test["b"]) for p in (1, 2)]
    expected = stats.ttest_rel(a, b)
    if np.isfinite(expected.statistic):
        assert test["t"] == pytest.approx(expected.statistic)
        assert test["p"] == pytest.approx(expected.pvalue)
    assert test["mean_a"] == pytest.approx(np.mean(a)) and test["n"] == 2
    assert summary["participants_analysed"] == [1, 2] and not summary["participants_dropped"]
    csv_rows = (tmp_path / "episodes.csv").read_text().splitlines()
    assert len(csv_rows) == 1 + 2 * len(CELLS)  # no practice, not the invalid attempt
    header = csv_rows[0].split(",")
    trial, attempt = header.index("trial_id"), header.index("attempt")
    p2 = [ln.split(",") for ln in csv_rows[1:] if ln.split(",")[0] == "2"]
    assert ["t03", "2"] in [[c[trial], c[attempt]] for c in p2]
    assert "gave_up" in {c[header.index("ended")] for c in p2}
    # the questionnaire: per mode, the mean over participants of the answers
    control = {e["mode"]: e for e in summary["likert"] if e["item"] == "control"}
    assert control["aligned"]["mean"] == pytest.approx(6.5)
    assert control["learning"]["mean"] == pytest.approx(3.5)
    likert = next(
        t
        for t in summary["likert_tests"]
        if t["item"] == "control" and {t["a"], t["b"]} == {"aligned", "teleop"}
    )
    ours = (
        stats.ttest_rel([6, 7], [5, 4])
        if likert["a"] == "aligned"
        else stats.ttest_rel([5, 4], [6, 7])
    )
    assert likert["t"] == pytest.approx(ours.statistic)
    report = (tmp_path / "report.md").read_text()
    assert "No participant was dropped" in report and "## Questionnaire" in report
    assert (tmp_path / "likert.png").stat().st_size > 0


def test_report_drops_an_incomplete_participant_and_says_why(
    two_sessions: dict[int, Path], tmp_path: Path
) -> None:
    import shutil

    from robosuite_sa.session.report import write_report

    partial = tmp_path / "p03"
    shutil.copytree(two_sessions[2], partial)
    session = json.loads((partial / "session.json").read_text())
    session["design"]["participant"] = 3
    (partial / "session.json").write_text(json.dumps(session))
    lines = (partial / "episodes.jsonl").read_text().splitlines()
    kept = [ln for ln in lines if json.loads(ln)["row"]["trial"] != 8]
    (partial / "episodes.jsonl").write_text("\n".join(kept) + "\n")
    write_report([two_sessions[1], two_sessions[2], partial], tmp_path / "report")
    summary = json.loads((tmp_path / "report" / "summary.json").read_text())
    assert summary["participants_analysed"] == [1, 2]
    [dropped] = summary["participants_dropped"]
    assert dropped["participant"] == 3 and "1 of 6 conditions not done" in dropped["why"]
    assert "participant 3" in (tmp_path / "report" / "report.md").read_text()


def _copy_as(source: Path, target: Path, participant: int) -> Path:
    import shutil

    shutil.copytree(source, target)
    session = json.loads((target / "session.json").read_text())
    session["design"]["participant"] = participant
    (target / "session.json").write_text(json.dumps(session))
    return target


def _edit_first_answer(directory: Path, **changes) -> None:
    lines = (directory / "answers.jsonl").read_text().splitlines()
    first = json.loads(lines[0])
    first.update(changes)
    for key, value in list(first.items()):
        if value is _DROP:
            del first[key]
    (directory / "answers.jsonl").write_text("\n".join([json.dumps(first), *lines[1:]]) + "\n")


_DROP = object()


@pytest.mark.parametrize(
    ("changes", "words"),
    [
        ({"answer": 99}, "`answer` must be an integer from 1 to 7, got 99"),
        ({"answer": "abc"}, "`answer` must be an integer from 1 to 7, got 'abc'"),
        ({"answer": 10**400}, "`answer` must be an integer from 1 to 7"),
        ({"item": "nope"}, "`item` 'nope' is not one of the session's questionnaire"),
        ({"mode": "shared"}, "`mode` 'shared'; allowed: teleop"),
        ({"trial_id": _DROP}, "`trial_id` must be a string"),
    ],
    ids=["99-on-7", "abc", "10**400", "unknown-item", "unknown-mode", "no-trial-id"],
)
def test_report_refuses_a_bad_answer_naming_file_and_line(
    two_sessions: dict[int, Path], tmp_path: Path, changes: dict, words: str
) -> None:
    # Issue 35: 99 on a 7-point scale was averaged (mean 51.5), the rest raised tracebacks.
    from robosuite_sa.errors import InvalidConfig
    from robosuite_sa.session.report import write_report

    bad = _copy_as(two_sessions[2], tmp_path / "p03", 3)
    _edit_first_answer(bad, **changes)
    with pytest.raises(InvalidConfig) as err:
        write_report([two_sessions[1], bad], tmp_path / "report")
    assert f"{bad / 'answers.jsonl'}: line 1: " in str(err.value) and words in str(err.value)
    assert not (tmp_path / "report").exists()


def test_report_refuses_sessions_of_two_questionnaires_naming_both(
    two_sessions: dict[int, Path], tmp_path: Path
) -> None:
    # Issue 35: ValueError: 'c0' is not in list.
    from robosuite_sa.errors import InvalidConfig
    from robosuite_sa.session.report import write_report

    # participant 3 answered a questionnaire of its own: every item renamed, in the session's
    # record and in its answers alike (each session is consistent in itself)
    other = _copy_as(two_sessions[2], tmp_path / "p03", 3)
    session = json.loads((other / "session.json").read_text())
    for item in session["questionnaire"]["items"]:
        item["id"] = "c_" + item["id"]
    (other / "session.json").write_text(json.dumps(session))
    answers = [json.loads(x) for x in (other / "answers.jsonl").read_text().splitlines()]
    for a in answers:
        a["item"] = "c_" + a["item"]
    (other / "answers.jsonl").write_text("".join(json.dumps(a) + "\n" for a in answers))
    with pytest.raises(InvalidConfig, match=r"asked another questionnaire \(items c_"):
        write_report([two_sessions[1], other], tmp_path / "report")


def test_report_reads_a_read_only_session_and_names_a_bad_invalid_line(
    two_sessions: dict[int, Path], tmp_path: Path
) -> None:
    # Issue 35: a read-only session could not be reported (its lock file), and a bad
    # invalid.jsonl line was called "session.json is missing or not JSON".
    import os
    import stat

    from robosuite_sa.errors import InvalidConfig
    from robosuite_sa.session.report import read_session

    copy = _copy_as(two_sessions[2], tmp_path / "ro", 2)
    (copy / ".lock").unlink(missing_ok=True)
    mode = copy.stat().st_mode
    os.chmod(copy, stat.S_IRUSR | stat.S_IXUSR)
    try:
        if os.access(copy, os.W_OK):  # root writes anyway: make the lock fail as on a RO mount
            import robosuite_sa.locking as locking

            real = locking.DirectoryLock.acquire

            def read_only(self):
                raise OSError(30, "Read-only file system", str(copy / ".lock"))

            locking.DirectoryLock.acquire = read_only
            try:
                data = read_session(copy)
            finally:
                locking.DirectoryLock.acquire = real
        else:
            data = read_session(copy)
        assert data.participant == 2 and data.answers
    finally:
        os.chmod(copy, mode)
    (copy / "invalid.jsonl").write_text('{"trial_id": "t03", "attempt": "one"}\n{"x": 1}\n')
    with pytest.raises(InvalidConfig, match=r"invalid\.jsonl: line 1: `attempt` must be an int"):
        read_session(copy)


def test_report_out_must_be_a_directory_of_its_own(
    two_sessions: dict[int, Path], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # Issue 35: --out onto a simulated study overwrote its episodes.csv and report.md, --out
    # inside an input session wrote into it, and --out onto a file raised a traceback.
    from robosuite_sa.scripts.study import main

    study = tmp_path / "study"
    study.mkdir()
    (study / "run.json").write_text("{}")
    (study / "episodes.csv").write_text("mine\n")
    a_file = tmp_path / "file"
    a_file.write_text("x")
    inside = two_sessions[1] / "report"
    for out, words in [
        (study, "holds a study or a session (run.json)"),
        (inside, "is inside the session directory"),
        (two_sessions[2], "is inside the session directory"),
        (a_file, "is a file; give a directory"),
    ]:
        code = main(["report", str(two_sessions[1]), str(two_sessions[2]), "--out", str(out)])
        assert code == 2 and words in capsys.readouterr().err
    assert (study / "episodes.csv").read_text() == "mine\n" and not inside.exists()
    assert a_file.read_text() == "x"


def test_a_session_without_run_json_is_called_a_damaged_session(
    two_sessions: dict[int, Path], tmp_path: Path
) -> None:
    # Issue 35: it was called "a simulated study's directory".
    from robosuite_sa.errors import InvalidConfig
    from robosuite_sa.session.report import read_session

    copy = _copy_as(two_sessions[1], tmp_path / "p01", 1)
    (copy / "run.json").unlink()
    with pytest.raises(InvalidConfig, match=r"is a session.s directory without its run\.json"):
        read_session(copy)


@pytest.mark.parametrize(
    ("edit", "words"),
    [
        (lambda row: row.pop("practice"), "`row.practice` is missing"),
        (lambda row: row.update(wall_s="x"), "`row.wall_s` has the wrong kind: 'x'"),
        (lambda row: row.update(attempt="one"), "`row.attempt` has the wrong kind"),
    ],
    ids=["no-practice", "wall_s-x", "attempt-one"],
)
def test_report_names_a_bad_trial_row(
    two_sessions: dict[int, Path], tmp_path: Path, edit, words: str
) -> None:
    # Issue 35: each raised a traceback in the report.
    from robosuite_sa.errors import InvalidConfig
    from robosuite_sa.session.report import read_session

    copy = _copy_as(two_sessions[1], tmp_path / "p01", 1)
    lines = (copy / "episodes.jsonl").read_text().splitlines()
    first = json.loads(lines[0])
    edit(first["row"])
    (copy / "episodes.jsonl").write_text("\n".join([json.dumps(first), *lines[1:]]) + "\n")
    with pytest.raises(InvalidConfig) as err:
        read_session(copy)
    assert "episodes.jsonl, line 1: " in str(err.value) and words in str(err.value)


def test_report_names_a_participant_that_is_not_a_number(
    two_sessions: dict[int, Path], tmp_path: Path
) -> None:
    from robosuite_sa.errors import InvalidConfig
    from robosuite_sa.session.report import read_session

    copy = _copy_as(two_sessions[1], tmp_path / "p01", 1)
    session = json.loads((copy / "session.json").read_text())
    session["design"]["participant"] = "three"
    (copy / "session.json").write_text(json.dumps(session))
    with pytest.raises(InvalidConfig, match=r"`design\.participant` must be a positive integer"):
        read_session(copy)
