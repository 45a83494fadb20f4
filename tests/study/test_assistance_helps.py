"""Assistance helps: on the same seeds and participants, no assisted mode succeeds less often
than plain teleoperation (issue 11), on Seasoning and Utensil.

A short, seeded version of Study 2 (one participant of the default study, its seeds, a
shortened horizon) run on the code as it is: it fails if any assisted mode completes fewer of
these episodes than ``teleop`` does, and it requires teleop itself to complete some (so that
the comparison means something). One participant (8 episodes), not two as before issue 21: the
suite's longest module by far. It is participant 6, whose episodes are the shortest of the
twelve (about 1,450 control steps; participant 0's take about 2,300), drawn and seeded exactly
as in the full study. The same two properties over all 12 participants and 3 tasks of the
committed Study 2 are checked in test_committed_results.py.
"""

from __future__ import annotations

import pytest

from robosuite_sa.study.participant_episode import run_episode
from robosuite_sa.study.runner import build_episodes, study_preset

pytestmark = pytest.mark.sim

PARTICIPANT = 6  # of the default Study 2 (the first is 0)
HORIZON = 600  # 30 s; the full study allows 50 s


@pytest.fixture(scope="module")
def rows():
    spec = study_preset(
        "study2", participants=PARTICIPANT + 1, tasks=["Seasoning", "Utensil"], horizon=HORIZON
    )
    assert "teleop" in spec.modes  # teleop is a default condition
    # the study's own episodes of this participant (its parameters and seeds), in its order
    mine = sorted(
        (e for e in build_episodes(spec) if e.participant == PARTICIPANT), key=lambda e: e.order
    )
    assert len(mine) == 2 * 4
    return [run_episode(e)[0] for e in mine]


@pytest.mark.parametrize("task", ["Seasoning", "Utensil"])
def test_no_assisted_mode_succeeds_less_often_than_teleop(rows, task) -> None:
    done = {
        m: sum(bool(r["success"]) for r in rows if r["task"] == task and r["mode"] == m)
        for m in ("teleop", "learning", "communication", "aligned")
    }
    assert done["teleop"] >= 1, done
    for mode in ("learning", "communication", "aligned"):
        assert done[mode] >= done["teleop"], (mode, done)


@pytest.mark.parametrize("task", ["Seasoning", "Utensil"])
def test_every_assisted_mode_needs_fewer_inputs_than_teleop_on_the_same_episodes(
    rows, task
) -> None:
    """Paired: the same participant's episode of this task, each mode against its teleop one,
    on the participants whose two episodes both succeeded."""
    mine = [r for r in rows if r["task"] == task]
    teleop = {r["participant"]: r for r in mine if r["mode"] == "teleop"}
    for mode in ("learning", "communication", "aligned"):
        pairs = [
            (r["total_inputs"], teleop[r["participant"]]["total_inputs"])
            for r in mine
            if r["mode"] == mode and r["success"] and teleop[r["participant"]]["success"]
        ]
        assert pairs, (mode, "no pair completed by both")
        assert sum(a for a, _ in pairs) < sum(t for _, t in pairs), (mode, pairs)
