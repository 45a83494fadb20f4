"""25 simulated respondents at once in headless Chromium: nothing lost, nothing duplicated.

A module of its own so that, under pytest-xdist, it runs beside the other browser tests.
"""

from __future__ import annotations

from collections import Counter

import pytest

from robosuite_sa.online.app import create_app
from robosuite_sa.online.respondent import simulate
from robosuite_sa.online.serving import serve_in_thread

from .helpers import make_study

pytestmark = pytest.mark.browser


def test_25_respondents_at_once_lose_and_duplicate_nothing(tmp_path) -> None:
    study = make_study(tmp_path)
    with serve_in_thread(create_app(study)) as base:
        results = simulate(base, 25, browsers=4, seed=1, think_s=(0.0, 0.0))
    assert sum(r.finished for r in results) == 25
    people = study.store.participants()
    assert len(people) == 25 and {p.number for p in people} == set(range(1, 26))
    # 1 instructions + 1 question + 10 rounds + 1 item each, every step once
    assert set(Counter(a.participant for a in study.store.answers()).values()) == {13}
    for p in people:
        rounds = [a for a in study.store.answers(p.number) if a.kind == "interaction"]
        assert [(a.setting, a.condition) for a in rounds] == study.order(p.number)
