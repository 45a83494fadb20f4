"""The questionnaire files: the shipped sets, and a researcher's file with mistakes."""

from __future__ import annotations

from pathlib import Path

import pytest

from robosuite_sa.session.questionnaire import (
    AnswerSheet,
    Questionnaire,
    QuestionnaireError,
    default_questionnaire,
)

GOOD = """
name = "mine"
[scale]
points = 5
low = "No"
high = "Yes"
[[items]]
id = "easy"
text = "It was easy."
when = "condition"
[[items]]
id = "again"
text = "I would use it again."
when = "session"
"""


def test_the_shipped_sets_hold_the_papers_items() -> None:
    two = default_questionnaire("study2")
    assert [i.id for i in two.items] == ["control", "assistance", "predicted", "adapted"]
    assert two.scale.points == 7
    assert [i.id for i in two.after_condition("teleop")] == ["control"]
    assert len(two.after_condition("aligned")) == 4 and not two.at_end()
    one = default_questionnaire("study1")
    assert [i.id for i in one.at_end()] == ["preferred_belief_shown"]
    assert not one.after_condition("communication")


def test_a_file_replaces_them(tmp_path: Path) -> None:
    path = tmp_path / "q.toml"
    path.write_text(GOOD)
    q = Questionnaire.from_file(path)
    assert q.scale.midpoint == 3 and [i.id for i in q.at_end()] == ["again"]
    assert Questionnaire.from_dict(q.to_dict(), "again").items == q.items


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (
            lambda t: t.replace('text = "It was easy."\n', ""),
            r"item 1 \('easy'\): `text` is missing",
        ),
        (lambda t: t.replace("points = 5", "points = 1"), "2 to 11"),
        (lambda t: t.replace("points = 5", "points = 12"), "2 to 11"),
        (lambda t: t.replace("points = 5\n", ""), "`points` is missing"),
        (lambda t: t.replace('when = "session"', 'when = "later"'), "`when` must be one of"),
        (lambda t: t.replace('id = "again"', 'id = "easy"'), "two items have the id 'easy'"),
        (lambda t: t.replace('low = "No"', 'low = "No"\ncolour = 3'), "unknown field.*'colour'"),
        (lambda t: t.replace("[scale]", "[scales]"), "unknown field"),
        (lambda t: t + "[[", "not a TOML file"),
    ],
)
def test_a_bad_file_names_the_field(tmp_path: Path, edit, message: str) -> None:
    path = tmp_path / "q.toml"
    path.write_text(edit(GOOD))
    with pytest.raises(QuestionnaireError, match=message) as info:
        Questionnaire.from_file(path)
    assert str(path) in str(info.value)


def test_answers_by_item_and_mode_with_the_midpoint_default() -> None:
    q = default_questionnaire("study2")
    sheet = AnswerSheet(q, {"control": 6, "assistance": {"aligned": 7, "learning": 2}})
    assert sheet.answer("control", "teleop") == 6
    assert sheet.answer("assistance", "aligned") == 7
    assert sheet.answer("assistance", "communication") == 4
    assert sheet.answer("adapted", "aligned") == 4
    for bad, message in (
        ({"nope": 3}, "no item 'nope'"),
        ({"control": 8}, "answer 1 to 7"),
        ({"control": {"fast": 3}}, "mode 'fast'"),
    ):
        with pytest.raises(QuestionnaireError, match=message):
            AnswerSheet(q, bad)


def test_an_answers_file_that_is_not_utf8_is_named(tmp_path: Path) -> None:
    # Issue 35: a Latin-1 --answers file raised UnicodeDecodeError.
    path = tmp_path / "a.toml"
    path.write_bytes('control = "\xe9"\n'.encode("latin-1"))
    with pytest.raises(QuestionnaireError, match=r"--answers .*a\.toml: not UTF-8 text"):
        AnswerSheet.from_file(default_questionnaire("study2"), path)
