"""The survey's server over plain HTTP: the flow, what is stored, and every refusal."""

from __future__ import annotations

import pytest

from robosuite_sa.online.app import create_app
from robosuite_sa.online.serving import serve_in_thread

from .helpers import enrol, make_study, page_of, request


@pytest.fixture
def served(tmp_path):
    study = make_study(tmp_path)
    with serve_in_thread(create_app(study)) as base:
        yield study, base


def _answer_all(url: str, choice: str = "continue") -> None:
    assert request(url, {"step": 0, "choice": "continue"})[0] == 303
    assert request(url, {"step": 1, "choice": "green square"})[0] == 303
    for step in range(2, 12):
        assert request(url, {"step": step, "choice": choice, "response_ms": 700})[0] == 303


def test_a_participant_goes_through_every_page_in_their_latin_square_order(served) -> None:
    study, base = served
    url = enrol(base)
    kinds = [page_of(request(url)[2])]
    request(url, {"step": 0, "choice": "continue"})
    kinds.append(page_of(request(url)[2]))
    request(url, {"step": 1, "choice": "green square"})
    for step in range(2, 12):
        text = request(url)[2]
        kinds.append(page_of(text))
        request(url, {"step": step, "choice": "steer:red circle", "response_ms": 1234.5})
    kinds.append(page_of(request(url)[2]))
    request(url, {"step": 12, "choice": "submit", "preferred_belief_shown": 6})
    kinds.append(page_of(request(url)[2]))
    assert kinds == ["instructions", "qualify"] + ["interaction"] * 10 + ["questionnaire", "done"]
    rounds = [a for a in study.store.answers() if a.kind == "interaction"]
    assert [(a.setting, a.condition) for a in rounds] == study.order(1)
    assert {a.choice for a in rounds} == {"steer:red circle"} and rounds[0].response_ms == 1234.5
    likert = [a for a in study.store.answers() if a.kind == "questionnaire"]
    assert [(a.item, a.value) for a in likert] == [("preferred_belief_shown", 6)]


def test_participants_get_the_rows_of_the_balanced_latin_square(served) -> None:
    study, base = served
    for _ in range(3):
        enrol(base)
    orders = [study.order(n) for n in (1, 2, 3)]
    assert len({tuple(o) for o in orders}) == 3
    for o in orders:  # each setting once with and once without the interface
        assert sorted(o) == sorted(study.cells) and len(o) == 10


def test_the_interface_shows_the_cores_percentages_only_with_it(served) -> None:
    study, base = served
    url = enrol(base)
    request(url, {"step": 0, "choice": "continue"})
    request(url, {"step": 1, "choice": "green square"})
    seen = {}
    for step in range(2, 12):
        text = request(url)[2]
        seen[study.order(1)[step - 2]] = text
        request(url, {"step": step, "choice": "continue", "response_ms": 10})
    for (_sid, condition), text in seen.items():
        if condition == "with_interface":
            assert "class='pct'" in text and '"percents":[[' in text
        else:
            assert "class='pct'" not in text and '"percents":null' in text


def test_a_failed_qualifying_question_ends_the_survey_and_is_recorded(served) -> None:
    study, base = served
    url = enrol(base)
    request(url, {"step": 0, "choice": "continue"})
    request(url, {"step": 1, "choice": "red circle"})
    assert page_of(request(url)[2]) == "ineligible"
    assert request(url, {"step": 2, "choice": "continue", "response_ms": 5})[0] == 303
    assert study.store.participants()[0].qualified is False
    assert [a.kind for a in study.store.answers()] == ["instructions", "qualify"]


def test_an_answer_sent_twice_is_stored_once_and_one_ahead_is_refused(served) -> None:
    study, base = served
    url = enrol(base)
    for _ in range(3):  # a double click, a reload that re-posts, the back button
        assert request(url, {"step": 0, "choice": "continue"})[0] == 303
    assert request(url, {"step": 5, "choice": "continue", "response_ms": 5})[0] == 409
    assert len(study.store.answers()) == 1
    assert page_of(request(url)[2]) == "qualify"


@pytest.mark.parametrize(
    ("data", "headers", "status"),
    [
        ({"step": "x", "choice": "continue"}, {}, 400),
        ({"choice": "continue"}, {}, 400),
        ({"step": 0, "choice": "<script>"}, {}, 400),
        (b"step=0&choice=continue", {"Content-Type": "text/plain"}, 400),
        (b"step=0&choice=" + b"a" * 5000, {}, 413),
        (b"\xff\xfe", {"Content-Type": "application/x-www-form-urlencoded"}, 400),
    ],
    ids=["step-not-a-number", "no-step", "unknown-choice", "not-a-form", "oversized", "not-utf8"],
)
def test_malformed_requests_get_a_clear_4xx_page(served, data, headers, status) -> None:
    study, base = served
    url = enrol(base)
    got, _, text = request(url, data, headers)
    assert got == status
    assert page_of(text) == "error" and "Cannot show this page" in text
    assert study.store.answers() == []


def test_a_rounds_response_time_must_be_a_time(served) -> None:
    study, base = served
    url = enrol(base)
    request(url, {"step": 0, "choice": "continue"})
    request(url, {"step": 1, "choice": "green square"})
    for bad in ("", "nan", "-3", "1e12"):
        assert request(url, {"step": 2, "choice": "continue", "response_ms": bad})[0] == 400
    assert len(study.store.answers()) == 2


def test_unknown_links_and_the_data_are_not_reachable(served) -> None:
    _study, base = served
    url = enrol(base)
    _answer_all(url)
    for path in ("/p/nope", "/p/" + "x" * 100, "/export", "/report", "/online.sqlite", "/p"):
        status, _, text = request(base + path)
        assert status == 404, path
        assert "Cannot show this page" in text
    # nothing of the answers is on any page a participant sees
    assert "steer:" not in request(url)[2] and "700" not in request(url)[2]


def test_one_participant_cannot_change_anothers_answers(served) -> None:
    study, base = served
    a, b = enrol(base), enrol(base)
    request(a, {"step": 0, "choice": "continue"})
    before = study.store.answers(1)
    request(b, {"step": 0, "choice": "continue"})
    request(b, {"step": 1, "choice": "red circle"})
    assert study.store.answers(1) == before
    assert study.store.participant(a.rsplit("/", 1)[1]).qualified is None
    assert {x.participant for x in study.store.answers(2)} == {2}


def test_restarting_the_server_goes_on_with_every_committed_answer(tmp_path) -> None:
    study = make_study(tmp_path)
    with serve_in_thread(create_app(study)) as base:
        url = enrol(base)
        request(url, {"step": 0, "choice": "continue"})
        request(url, {"step": 1, "choice": "green square"})
        request(url, {"step": 2, "choice": "continue", "response_ms": 9})
    again = make_study(tmp_path)
    with serve_in_thread(create_app(again)) as base2:
        url2 = base2 + "/p/" + url.rsplit("/", 1)[1]
        assert page_of(request(url2)[2]) == "interaction"
        assert "Round 2 of 10" in request(url2)[2]
    assert len(again.store.answers()) == 3
