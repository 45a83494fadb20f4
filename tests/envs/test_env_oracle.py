"""The scripted oracle completes every task; phases, goals and intent follow the task."""

from __future__ import annotations

from typing import Any

import pytest

from robosuite_sa.envs import KitchenEnv

from ._helpers import Trace, distinct, make_env, run_oracle_trace

pytestmark = pytest.mark.sim

CASES = [
    pytest.param(("Seasoning", {"target": "salt"}), id="seasoning-salt"),
    pytest.param(("Seasoning", {"target": "pepper"}), id="seasoning-pepper"),
    pytest.param(("Drink", {}), id="drink"),
    pytest.param(("Utensil", {"target": "spoon"}), id="utensil-spoon"),
    pytest.param(("Utensil", {"target": "fork"}), id="utensil-fork"),
    pytest.param(("ReachCube", {"layout": 0}), id="reachcube-layout0"),
    pytest.param(("ReachCube", {"layout": 1}), id="reachcube-layout1"),
    pytest.param(("ReachCube", {"layout": 2}), id="reachcube-layout2"),
]


@pytest.fixture(scope="module", params=CASES)
def run(request: pytest.FixtureRequest) -> tuple[Any, Trace]:
    """One env per case (seed 7, default horizon) and the oracle's trace on it."""
    name, options = request.param
    env = make_env(name, seed=7, **options)
    trace = run_oracle_trace(env)
    yield env, trace
    env.close()


def test_oracle_succeeds_within_the_default_horizon(run: tuple[Any, Trace]) -> None:
    env, trace = run
    assert env.horizon == 1000  # robosuite's default, not raised for the test
    assert trace.success[-1], f"no success; phases {distinct(trace.phases)}"
    assert not trace.done


def test_success_only_once_the_last_phase_is_done(run: tuple[Any, Trace]) -> None:
    env, trace = run
    last = env.PHASES[-1]
    for phase, success in zip(trace.phases, trace.success, strict=True):
        assert success == (phase == last)
    assert trace.rewards[-1] == pytest.approx(1.0)
    assert all(r == 0.0 for r in trace.rewards[:-1])  # sparse by default


def test_oracle_goes_through_every_phase_in_order(run: tuple[Any, Trace]) -> None:
    env, trace = run
    assert distinct(trace.phases) == list(env.PHASES)


def test_intended_goal_is_always_a_candidate(run: tuple[Any, Trace]) -> None:
    _, trace = run
    for names, intended in zip(trace.goal_names, trace.intended, strict=True):
        assert intended in names


def test_goals_and_intent_follow_the_phases(run: tuple[Any, Trace]) -> None:
    env, trace = run
    if not isinstance(env, KitchenEnv):
        assert set(trace.intended) == {"green"}
        assert set(trace.goal_names) == {("red", "blue", "green")}
        return
    expected_intent = {
        "reach_item": env.target,
        "carry_to_target": env.CARRY_PLACE[env.target],
        "return": "base",
        "done": "base" if env.RETURNS else env.CARRY_PLACE[env.target],
    }
    for phase, names, intended in zip(trace.phases, trace.goal_names, trace.intended, strict=True):
        assert names == (env.ITEMS if phase == "reach_item" else env.PLACES)
        assert intended == expected_intent[phase]


def test_the_arena_holds_the_episodes_busiest_step_ten_times_over(
    run: tuple[Any, Trace],
) -> None:
    """MuJoCo's arena (envs/base.py ARENA_MEMORY) holds each step's contacts and constraints: the
    oracle's whole episode (reaching, grasping, carrying, placing) used at most a tenth of it."""
    env, _ = run
    model, data = env.sim.model._model, env.sim.data._data
    assert 0 < data.maxuse_arena <= model.narena / 10, (data.maxuse_arena, model.narena)


def test_a_process_holding_twenty_of_the_tasks_data_can_still_start_a_subprocess(
    run: tuple[Any, Trace],
) -> None:
    """A fork commits the process's private memory again, arenas included. With robosuite's
    ``njmax``/``nconmax`` 5000 (1.33 GB an arena) twenty data asked more than this 24 GB machine
    has, and ffmpeg (started as imageio-ffmpeg does, with a ``preexec_fn``, so forked) failed
    with ENOMEM."""
    import os
    import subprocess
    import sys

    import mujoco

    env, _ = run
    held = [mujoco.MjData(env.sim.model._model) for _ in range(20)]
    done = subprocess.run([sys.executable, "-c", "pass"], preexec_fn=os.setpgrp, check=False)
    assert done.returncode == 0
    del held
