"""Property tests: no input, however odd, breaks the belief or the action limits."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from robosuite_sa.assist import MODES, AssistConfig, GoalSet, SharedAutonomy

coord = st.floats(-2.0, 2.0, allow_nan=False, allow_infinity=False)
action = st.floats(-5.0, 5.0, allow_nan=False, allow_infinity=False)


@st.composite
def scenarios(draw):
    g = draw(st.integers(1, 6))
    goals = draw(arrays(np.float64, (g, 3), elements=coord))
    if g >= 2 and draw(st.booleans()):
        goals[1] = goals[0]  # coincident goals
    eef = draw(arrays(np.float64, (3,), elements=coord))
    if draw(st.booleans()):
        eef = goals[draw(st.integers(0, g - 1))].copy()  # the end effector on a goal
    actions = draw(st.lists(arrays(np.float64, (3,), elements=action), min_size=1, max_size=8))
    cfg = AssistConfig.preset(
        draw(st.sampled_from(["paper", "reference"])),
        draw(st.sampled_from(MODES)),
        beta=draw(st.floats(1e-3, 1e4)),
        normalizer=draw(st.sampled_from(["exact", "none"])),
    )
    return cfg, goals, eef, actions


@settings(max_examples=300, deadline=None)
@given(scenarios())
def test_belief_stays_a_distribution_and_actions_in_limits(scenario) -> None:
    cfg, goals, eef, actions = scenario
    sa = SharedAutonomy(cfg)
    sa.reset(GoalSet([f"g{i}" for i in range(len(goals))], goals))
    s = eef.copy()
    for a_h in actions:
        out = sa.step(s, a_h)
        b = out.belief
        assert np.all(np.isfinite(b))
        assert np.all(b >= 0)
        assert abs(b.sum() - 1.0) <= 1e-9
        if len(goals) >= 2:
            assert b.max() <= cfg.max_belief + 1e-12
        for vec in (out.robot_action, out.blended_action):
            assert np.all(np.isfinite(vec))
            assert np.all(np.abs(vec) <= 1.0 + 1e-12)
        # Limited by its norm: never faster than the operator's full stick, in any direction.
        assert np.linalg.norm(out.robot_action) <= 1.0 + 1e-12
        if not cfg.assists:
            assert out.alpha == 0.0
        else:  # below alpha_min only by yielding to a push against the robot
            assert 0.0 <= out.alpha <= cfg.alpha_max + 1e-12
        s = s + cfg.k * out.blended_action
