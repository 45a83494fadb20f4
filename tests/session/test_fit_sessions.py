"""robosuite-sa-fit reads session directories by the session report's own rule (issue 20)."""

from __future__ import annotations

import pytest

from robosuite_sa.fit.data import read_episodes
from robosuite_sa.session.report import read_session

pytestmark = pytest.mark.sim


def test_the_fit_reads_the_trials_the_session_report_counts(two_sessions) -> None:
    dirs = [two_sessions[1], two_sessions[2]]
    result = read_episodes(dirs)
    for p, directory in zip((1, 2), dirs, strict=True):
        counted = {str(directory / e["row"]["demo"]) for e in read_session(directory).counted}
        mine = {
            e.where.rsplit(": ", 1)[0]
            for e in result.episodes
            if e.participant == f"session/p00{p}"
        }
        assert mine == counted  # practice trials and invalid attempts left out, the rest read
    reasons = [s.reason for s in result.skipped if "episodes/" in s.where]
    assert any("practice trial" in r for r in reasons)
    assert any("marked invalid" in r for r in reasons)  # participant 2's repeated trial t03
