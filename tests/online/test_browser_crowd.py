"""25 simulated respondents at once in headless Chromium: nothing lost, nothing duplicated.

A module of its own so that, under pytest-xdist, it runs beside the other browser tests. The
study has two of the paper's settings (four rounds): what is tested is the server under 25
participants at once; every page of the full ten rounds is tested in test_browser.py.
"""

from __future__ import annotations

from collections import Counter

import pytest

from robosuite_sa.online.app import OnlineStudy, create_app
from robosuite_sa.online.respondent import simulate
from robosuite_sa.online.serving import serve_in_thread
from robosuite_sa.online.settings import StudySettings, default_settings
from robosuite_sa.session.questionnaire import default_questionnaire

pytestmark = pytest.mark.browser


def test_25_respondents_at_once_lose_and_duplicate_nothing(tmp_path) -> None:
    paper = default_settings()
    two = StudySettings("two", paper.steps, paper.settings[:2], "the paper's first two")
    study = OnlineStudy(tmp_path, two, default_questionnaire("study1"), 0.05)
    with serve_in_thread(create_app(study)) as base:
        results = simulate(base, 25, browsers=4, seed=1, think_s=(0.0, 0.0))
    assert sum(r.finished for r in results) == 25
    people = study.store.participants()
    assert len(people) == 25 and {p.number for p in people} == set(range(1, 26))
    # 1 instructions + 1 question + 4 rounds + 1 item each, every step once
    assert set(Counter(a.participant for a in study.store.answers()).values()) == {7}
    # the four rows of the Latin square over four cells, each given to a quarter of them
    assert len({tuple(study.order(p.number)) for p in people}) == 4
    for p in people:
        rounds = [a for a in study.store.answers(p.number) if a.kind == "interaction"]
        assert [(a.setting, a.condition) for a in rounds] == study.order(p.number)
