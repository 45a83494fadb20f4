"""When the pad rumbles (robosuite_sa.devices.rumble), without SDL."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from robosuite_sa.devices.rumble import RumblePulse, RumbleTracker
from robosuite_sa.errors import InvalidInput


def tracker(**changes: Any) -> RumbleTracker:
    settings = {"threshold": 0.8, "margin": 0.05, "strength": 0.7, "duration_ms": 200}
    return RumbleTracker(**{**settings, **changes})


CHANGED = RumblePulse(0.7, 0.0, 200)  # low motor only: "I changed my mind"
SURE = RumblePulse(0.7, 0.7, 200)  # both motors: "I am sure"


def test_a_new_leader_pulses_the_low_motor_and_confidence_both() -> None:
    t = tracker()
    beliefs = [
        [1 / 3, 1 / 3, 1 / 3],  # no leader
        [0.5, 0.3, 0.2],  # first leader: nothing changed
        [0.52, 0.3, 0.18],
        [0.2, 0.6, 0.2],  # leader changed
        [0.2, 0.62, 0.18],
        [0.05, 0.9, 0.05],  # confident
        [0.05, 0.92, 0.03],  # still confident
    ]
    pulses = [t.update(b) for b in beliefs]
    assert pulses == [None, None, None, CHANGED, None, SURE, None]
    assert t.leader == 1


def test_confidence_re_arms_once_the_top_belief_drops_below_the_threshold() -> None:
    t = tracker()
    pulses = [t.update(b) for b in ([0.9, 0.1], [0.7, 0.3], [0.85, 0.15])]
    assert pulses == [SURE, None, SURE]


def test_a_new_goal_set_restarts_tracking_without_a_pulse() -> None:
    t = tracker()
    assert t.update([0.9, 0.05, 0.05]) == SURE
    assert t.update([0.3, 0.7]) is None  # two goals now: a new leader, but no change of mind
    assert t.leader == 1
    assert t.update([0.6, 0.4]) == CHANGED  # tracked again from there
    assert t.update([0.1, 0.05, 0.85]) == SURE  # three goals: confidence announced afresh


def test_a_lead_within_the_margin_is_no_leader() -> None:
    t = tracker(margin=0.2)
    assert t.update([0.55, 0.45]) is None
    assert t.leader is None
    assert t.update([0.45, 0.55]) is None  # tied both times: no change of mind to report
    t.update([0.7, 0.3])
    assert t.leader == 0


def test_confidence_wins_over_a_change_on_the_same_step() -> None:
    t = tracker()
    t.update([0.6, 0.4])
    assert t.update([0.1, 0.9]) == SURE


def test_a_single_goal_leads_and_is_confident_at_once() -> None:
    assert tracker(threshold=1.0).update(np.array([1.0])) == SURE


@pytest.mark.parametrize(
    "belief", [[], [[0.5, 0.5]], [0.5, float("nan")]], ids=["empty", "2d", "nan"]
)
def test_bad_beliefs_are_refused(belief: Any) -> None:
    with pytest.raises(InvalidInput, match="`belief` must be a non-empty 1-D finite array"):
        tracker().update(belief)
