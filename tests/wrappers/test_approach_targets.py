"""The assistance steers toward approaches a grasp can follow: letting go over an item never
tips it (issue 11), on Panda and on UR5e."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import make_env

import robosuite_sa  # noqa: F401  (registers the tasks)
from robosuite_sa import AssistConfig
from robosuite_sa.envs.kitchen import KitchenEnv
from robosuite_sa.wrappers import SharedAutonomyWrapper

pytestmark = pytest.mark.sim

GRASPABLE = KitchenEnv.ITEMS
#: Degrees an item may lean (robosuite's own settling wobbles it by well under 1 degree).
MAX_TILT_DEG = 5.0
HOVER = 0.12  # m above the grasp point where the operator lets go


def tilt_deg(env, name: str) -> float:
    """Angle (degrees) between the item's body z axis and the world's."""
    zz = float(env._body_mat(env.items[name].obj)[2, 2])
    return float(np.degrees(np.arccos(np.clip(zz, -1.0, 1.0))))


@pytest.fixture(scope="module", params=["Panda", "UR5e"])
def wrapped(request):
    kw = {"gripper_types": "Robotiq140Gripper"} if request.param == "UR5e" else {}
    env = make_env("Seasoning", robots=request.param, horizon=10_000, seed=3, **kw)
    return SharedAutonomyWrapper(env, AssistConfig.paper("aligned")), request.param


def test_approach_targets_are_above_items_until_the_gripper_is_over_them(wrapped) -> None:
    wrapper, _ = wrapped
    wrapper.reset()
    env = wrapper.env
    goals, targets = env.goals(), env.assist_targets()
    assert targets.names == goals.names
    eef = env.eef_pos()
    for name, g, t in zip(goals.names, goals.positions, targets.positions, strict=True):
        np.testing.assert_allclose(t[:2], g[:2])
        if np.linalg.norm(eef[:2] - g[:2]) > KitchenEnv.OVER_RADIUS[1]:
            assert t[2] == pytest.approx(g[2] + KitchenEnv.REACH_LIFT), name


@pytest.mark.parametrize("item", GRASPABLE)
def test_letting_go_over_an_item_lowers_onto_it_and_tips_nothing(wrapped, item) -> None:
    wrapper, robot = wrapped
    wrapper.reset()
    env = wrapper.env
    action = np.zeros(env.action_dim)
    action[-1] = -1.0  # gripper open
    # The operator steers above the item (a P-controller on the stick), then lets go.
    for _ in range(120):
        hover = env.grasp_point(item) + np.array([0.0, 0.0, HOVER])
        err = hover - env.eef_pos()
        if np.linalg.norm(err) < 0.01:
            break
        push = err / 0.05
        n = np.linalg.norm(push)
        action[:3] = push / n if n > 1.0 else push
        wrapper.step(action)
    # Above it, they push gently down until the robot shows their item (as the interface
    # modes' operators do), then let go.
    for _ in range(60):
        if wrapper.last_step is not None and wrapper.last_step.most_likely_goal == item:
            break
        action[:3] = (0.0, 0.0, -0.3)
        wrapper.step(action)
    action[:3] = 0.0
    lowest = np.inf
    for _ in range(80):
        _, _, _, info = wrapper.step(action)
        lowest = min(lowest, env.eef_pos()[2] - env.grasp_point(item)[2])
    assert max(info["assist"]["belief"], key=info["assist"]["belief"].get) == item
    # The robot brought the open gripper down around the item ...
    assert lowest < 0.03, f"{robot}/{item}: stopped {lowest:.3f} m above the grasp point"
    # ... and nothing leans: neither the item nor its neighbours.
    tilts = {n: tilt_deg(env, n) for n in GRASPABLE if n not in ("spoon", "fork")}
    tilts.update({n: tilt_deg(env, n) for n in ("spoon", "fork")})
    assert max(tilts.values()) < MAX_TILT_DEG, f"{robot}/{item}: {tilts}"


def test_a_cube_is_approached_from_above_and_never_pushed() -> None:
    """ReachCube: the approach rule holds for cubes too (steering at a cube's centre pushed the
    green cube 25 cm along the table in Study 1, participant 2, layout 1, with the interface)."""
    from robosuite_sa.study.participant_episode import run_episode
    from robosuite_sa.study.runner import build_episodes, study_preset

    spec = next(
        e
        for e in build_episodes(study_preset("study1"))
        if (e.participant, e.condition, e.mode) == (2, "ReachCube/1", "communication")
    )
    env = make_env("ReachCube", layout=1, seed=0)
    env.reset()
    goals, targets = env.goals(), env.assist_targets()
    eef = env.eef_pos()
    for g, t in zip(goals.positions, targets.positions, strict=True):
        assert np.linalg.norm(eef[:2] - g[:2]) > env.OVER_RADIUS[1]
        np.testing.assert_allclose(t, g + np.array([0.0, 0.0, env.REACH_LIFT]))
    env.close()
    row, _ = run_episode(spec)
    assert row["success"], row
    assert row["steps"] < 200, row["steps"]
