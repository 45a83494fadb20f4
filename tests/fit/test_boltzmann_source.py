"""The Boltzmann operator drives a robosuite env: it heads for its own goal and lets go."""

from __future__ import annotations

import helpers
import numpy as np
import pytest

from robosuite_sa import AssistConfig, SharedAutonomyWrapper
from robosuite_sa.fit.simulate import BoltzmannParticipant, BoltzmannSource

pytestmark = pytest.mark.sim


@pytest.mark.parametrize("human_model", ["effort", "belief"])
def test_a_rational_boltzmann_operator_brings_the_arm_to_its_goal(human_model: str) -> None:
    env = helpers.make_env("Seasoning", seed=3)
    wrapper = SharedAutonomyWrapper(env, AssistConfig.paper("communication"))
    wrapper.reset()
    source = BoltzmannSource(
        wrapper, BoltzmannParticipant(200.0, np.log(1e-5), human_model), np.random.default_rng(0)
    )
    source.start()
    own = env.assist_targets().position(env.intended_goal)
    start = float(np.linalg.norm(env.eef_pos() - own))
    released = 0
    for _ in range(80):
        action = source.action(None)
        assert action.shape == (env.action_dim,) and np.all(np.isfinite(action))
        released += int(not np.any(action[:3]))
        wrapper.step(action)
    end = float(np.linalg.norm(env.eef_pos() - own))
    assert end < 0.5 * start  # beta 200 /m: most draws point at the goal
    assert 0 < released < 80  # the release atom is drawn, and not always
    assert source.end_reason() == "save"
    env.close()
