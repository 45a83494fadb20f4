"""The simulated operator on a real env: pad-shaped actions, the delay, teleop success."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from robosuite_sa.operators import OperatorParams, ParticipantDistribution, SimulatedOperator
from robosuite_sa.render import HudState
from robosuite_sa.study.participant_episode import EpisodeSpec, make_env, run_episode

pytestmark = pytest.mark.sim


@pytest.fixture(scope="module")
def reach_env() -> Any:
    env = make_env("ReachCube", (("layout", 0),), 200)
    yield env


def test_actions_are_what_a_pad_produces(reach_env: Any) -> None:
    reach_env.reset()
    op = SimulatedOperator(reach_env, OperatorParams(), np.random.default_rng(0), assisted=False)
    op.reset()
    for _ in range(20):
        a = op.act(None)
        assert a.shape == (reach_env.action_dim,)
        assert np.all(np.abs(a[:6]) <= 1.0)
        assert np.linalg.norm(a[:3]) <= 1.0 + 1e-9
        assert a[-1] in (-1.0, 1.0)
        reach_env.step(a)


def test_the_operator_reacts_to_the_interface_after_its_delay(reach_env: Any) -> None:
    reach_env.reset()
    params = OperatorParams(reaction_delay_s=0.25, take_over_distance=0.0, release_threshold=0.6)
    op = SimulatedOperator(reach_env, params, np.random.default_rng(0), assisted=True)
    op.reset()
    names = reach_env.goals().names
    hud = HudState(
        goal_names=names,
        belief=[0.99 if n == "green" else 0.005 for n in names],
        alpha=0.25,
        mode="communication",
        phase=reach_env.task_phase,
    )
    decisions = []
    for _ in range(op.delay_steps + 2):
        action = op.act(hud)
        decisions.append(op.last_decision)
        reach_env.step(action)
    assert op.delay_steps == 5
    assert "release" not in decisions[: op.delay_steps]
    assert decisions[op.delay_steps] == "release"
    assert np.all(action[:3] == 0.0)  # let go of the stick


@pytest.mark.parametrize("arm", ["still", "heading-for-green"])
def test_with_the_interface_it_lets_go_only_while_the_arm_makes_headway(reach_env, arm) -> None:
    # The HUD shows the operator's own cube at 0.99 throughout. An arm that stands still gets a
    # push again once the operator has watched it for its motion window; an arm heading for
    # the cube is left to it.
    reach_env.reset()
    params = OperatorParams(reaction_delay_s=0.25, take_over_distance=0.0, release_threshold=0.6)
    op = SimulatedOperator(reach_env, params, np.random.default_rng(0), assisted=True)
    op.reset()
    names = reach_env.goals().names
    hud = HudState(
        goal_names=names,
        belief=[0.99 if n == "green" else 0.005 for n in names],
        alpha=1.0,
        mode="communication",
        phase=reach_env.task_phase,
    )
    decisions = []
    for _ in range(op.delay_steps + 2 * op.window_steps + 4):
        op.act(hud)
        decisions.append(op.last_decision)
        action = np.zeros(reach_env.action_dim)
        if arm != "still":  # the robot's own motion, 0.1 m/s toward the cube
            to_green = reach_env.goals().position("green") - reach_env.eef_pos()
            action[:3] = 0.4 * to_green / np.linalg.norm(to_green)
        reach_env.step(action)
    settled = decisions[op.delay_steps + op.window_steps + 1 :]
    if arm == "still":
        assert "steer" in settled, decisions
    else:
        assert set(settled) == {"release"}, decisions


def test_same_seed_same_actions(reach_env: Any) -> None:
    runs = []
    for _ in range(2):
        reach_env.reseed(5)
        reach_env.reset()
        rng = np.random.default_rng(9)
        op = SimulatedOperator(reach_env, OperatorParams(), rng, assisted=False)
        op.reset()
        seq = []
        for _ in range(15):
            a = op.act(None)
            seq.append(a)
            reach_env.step(a)
        runs.append(np.array(seq))
    np.testing.assert_array_equal(runs[0], runs[1])


TASKS = [
    pytest.param("ReachCube", (("layout", 0),), id="reachcube"),
    pytest.param("Utensil", (), id="utensil"),
    pytest.param("Drink", (), id="drink"),
    pytest.param("Seasoning", (), id="seasoning"),
]


@pytest.mark.parametrize(("task", "options"), TASKS)
def test_the_operator_completes_the_task_in_teleop_in_most_episodes(task, options) -> None:
    # Three participants from the default distribution, most of whom must succeed (five, at
    # least four, before issue 21: this was the suite's second-longest module). The committed
    # studies' teleop episodes, 12 participants per kitchen task and 10 per ReachCube layout,
    # all succeed (docs/study.md, checked in tests/study/test_committed_results.py).
    # Each episode depends on its spec alone (run_episode reseeds the env), so the loop stops
    # as soon as the verdict on "at least 2 of 3" is settled: the same pass or fail as running
    # all three. Participants 1 and 2 go first, the shortest episodes on every task.
    dist = ParticipantDistribution()
    successes = failures = 0
    for p in (1, 2, 0):
        if successes >= 2 or failures >= 2:
            break
        spec = EpisodeSpec(
            participant=p,
            task=task,
            condition=task,
            env_options=options,
            mode="teleop",
            env_seed=p,
            operator_seed=100 + p,
            params=dist.sample(np.random.default_rng(1000 + p)),
        )
        row, _ = run_episode(spec)
        successes += bool(row["success"])
        failures += not row["success"]
    assert successes >= 2, f"{failures} of 3 teleop episodes failed on {task}"


@pytest.mark.parametrize(
    ("mode", "shown"),
    [("teleop", False), ("learning", False), ("communication", True), ("aligned", True)],
)
def test_the_hud_is_only_read_in_modes_that_show_it(mode: str, shown: bool, monkeypatch) -> None:
    """In a study episode the operator is handed the HUD (the belief the wrapper holds as it
    acts) in the modes with the interface, and nothing in the others."""
    seen: list[Any] = []
    original = SimulatedOperator.act

    def recording_act(self, hud):
        seen.append(None if hud is None else (hud.goal_names, np.array(hud.belief), hud.mode))
        return original(self, hud)

    monkeypatch.setattr(SimulatedOperator, "act", recording_act)
    spec = EpisodeSpec(
        participant=0,
        task="ReachCube",
        condition="ReachCube",
        env_options=(("layout", 0),),
        mode=mode,
        env_seed=0,
        operator_seed=1,
        params=OperatorParams(),
        horizon=12,
    )
    run_episode(spec)
    assert len(seen) == 12
    if not shown:
        assert all(h is None for h in seen)
        return
    assert all(h is not None and h[2] == mode for h in seen)
    assert seen[0][0] == ("red", "blue", "green")
    np.testing.assert_allclose(seen[0][1], 1 / 3)  # the prior, before any step
    assert not np.allclose(seen[-1][1], 1 / 3)  # the belief the wrapper updated since


def _decisions(env: Any, params: OperatorParams, assisted: bool, steps: int) -> list[str]:
    env.reset()
    op = SimulatedOperator(env, params, np.random.default_rng(3), assisted=assisted)
    op.reset()
    out = []
    for _ in range(steps):  # no interface: the operator pushes throughout, pauses aside
        env.step(op.act(None))
        out.append(op.last_decision)
    return out


def test_pauses_let_go_now_and_then_only_when_assisted(reach_env: Any) -> None:
    """``pause_rate`` (fitted to people who let go to watch the robot): an assisted operator
    who would push lets go in bouts about ``pause_s`` long; under teleop nothing changes."""
    base = OperatorParams(take_over_distance=0.0, motion_trust=1.0)
    pausing = OperatorParams(take_over_distance=0.0, motion_trust=1.0, pause_rate=2.0, pause_s=0.5)
    steady = _decisions(reach_env, base, True, 100)
    paused = _decisions(reach_env, pausing, True, 100)
    assert "release" not in steady
    bouts = "".join("r" if d == "release" else "." for d in paused).split(".")
    lengths = [len(b) for b in bouts if b]
    assert len(lengths) >= 2 and 3 <= np.mean(lengths) <= 25  # 0.5 s is 10 steps at 20 Hz
    assert _decisions(reach_env, base, False, 30) == _decisions(reach_env, pausing, False, 30)
