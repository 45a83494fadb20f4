"""The task's state lives in the MuJoCo state: a restored state gives its phase, goals, reward
and success, as robosuite's playback and robomimic's dataset_states_to_obs restore them."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from robosuite_sa.collection.recording import RecordingWrapper
from robosuite_sa.envs.oracle import Oracle

from ._helpers import distinct, make_env

pytestmark = pytest.mark.sim

# (task, options of the recorded env, options of the fresh env that restores its states):
# the fresh env wants another item, so the restored target must come from the state.
CASES = [
    pytest.param("Seasoning", {"target": "pepper"}, {"target": "salt"}, id="seasoning"),
    pytest.param("Drink", {}, {}, id="drink"),
    pytest.param("Utensil", {"target": "fork"}, {"target": "spoon"}, id="utensil"),
    pytest.param("ReachCube", {"layout": None}, {"layout": 0}, id="reachcube"),
]


def _snapshot(env: Any, reward: float) -> tuple[str, tuple[str, ...], Any, float, bool, str]:
    goals = env.goals()
    return (
        env.task_phase,
        goals.names,
        goals.positions.copy(),
        float(reward),
        env.succeeded,
        env.intended_goal,
    )


def _record(tmp_path: Any, task: str, options: dict[str, Any]) -> tuple[Any, str, list[Any]]:
    """An oracle episode recorded by the collector's RecordingWrapper, with what the live env
    said after the reset and after every step."""
    env = make_env(task, seed=3, reward_shaping=True, **options)
    recorder = RecordingWrapper(env, str(tmp_path / "rec"))
    recorder.reset()
    oracle = Oracle(env)
    seen = [_snapshot(env, env.reward())]
    for _ in range(env.horizon):
        _, reward, _, info = recorder.step(oracle.act())
        seen.append(_snapshot(env, reward))
        assert info["success"] == seen[-1][4]  # the public property is what each step reports
        if seen[-1][4]:
            break
    states, xml = recorder.recorded_states(), recorder.model_xml
    env.close()
    return states, xml, seen


@pytest.mark.parametrize(("task", "recorded", "fresh_options"), CASES)
def test_every_restored_state_gives_the_recorded_phase_goals_reward_and_success(
    tmp_path: Any, task: str, recorded: dict[str, Any], fresh_options: dict[str, Any]
) -> None:
    states, xml, seen = _record(tmp_path, task, recorded)
    assert len(states) == len(seen)
    phases = [s[0] for s in seen]
    fresh = make_env(task, seed=11, reward_shaping=True, **fresh_options)
    assert distinct(phases) == list(fresh.PHASES)  # the episode went through every phase
    # robosuite's playback_demonstrations_from_hdf5: reset, load the episode's XML, then
    # set each flattened state and forward.
    fresh.reset()
    fresh.reset_from_xml_string(xml)
    fresh.sim.reset()
    for t, (state, want) in enumerate(zip(states, seen, strict=True)):
        fresh.sim.set_state_from_flattened(state)
        fresh.sim.forward()
        got = _snapshot(fresh, fresh.reward())
        assert got[0] == want[0], f"step {t}: phase"
        assert got[1] == want[1], f"step {t}: goal names"
        np.testing.assert_array_equal(got[2], want[2], err_msg=f"step {t}: goal positions")
        assert got[3] == want[3], f"step {t}: reward"
        assert got[4] == want[4], f"step {t}: success"
        assert got[5] == want[5], f"step {t}: intended goal"
        obs = fresh._get_observations(force_update=True)  # what dataset_states_to_obs reads
        assert np.ravel(obs["phase_index"]).tolist() == [fresh.PHASES.index(want[0])]
    # Restoring backwards (the first state after the last) leaves no trace of the later one.
    fresh.sim.set_state_from_flattened(states[0])
    fresh.sim.forward()
    assert fresh.task_phase == fresh.PHASES[0] and not fresh._check_success()
    fresh.close()


def test_the_task_state_joints_move_nothing_and_are_not_moved() -> None:
    env = make_env("Seasoning", seed=3, target="salt")
    env.reset()
    env.step(np.ones(env.action_dim))  # the arm moves; gravity acts on the items
    nq = env.sim.model.nq
    task = np.zeros(nq, dtype=bool)
    for name in env.TASK_STATE:
        task[env.task_state_qpos[name]] = True
    # the robot's and the objects' joints come first, as in a scene without them
    assert np.flatnonzero(task).tolist() == list(range(nq - task.sum(), nq))
    start = env.sim.get_state().flatten()
    warmstart = env.sim.data.qacc_warmstart.copy()  # the solver's start, outside the state

    def physics_only(values: Any) -> Any:
        env.sim.set_state_from_flattened(start)
        env.sim.data.qacc_warmstart[:] = warmstart
        env.sim.data.qpos[task] = values
        for _ in range(50):
            env.sim.step()
        return env.sim.data.qpos.copy()

    plain = physics_only(start[1 : 1 + nq][task])
    other_values = np.arange(1.0, task.sum() + 1.0)
    other = physics_only(other_values)
    np.testing.assert_array_equal(other[task], other_values)  # physics never changes them
    np.testing.assert_array_equal(other[~task], plain[~task])  # and they change nothing
    assert not np.array_equal(plain[~task], start[1 : 1 + nq][~task])  # the scene did move
    env.close()
