"""SharedAutonomyWrapper on real robosuite-sa envs, headless."""

from __future__ import annotations

from types import SimpleNamespace

import helpers
import numpy as np
import pytest
from robosuite.utils import transform_utils as T
from robosuite.wrappers import Wrapper

import robosuite_sa  # noqa: F401  (registers the tasks)
from robosuite_sa import AssistConfig, SharedAutonomy
from robosuite_sa.envs.oracle import Oracle
from robosuite_sa.errors import InvalidConfig, InvalidInput
from robosuite_sa.wrappers import SharedAutonomyWrapper

pytestmark = pytest.mark.sim


def make_env(task: str = "Seasoning", robot: str = "Panda", seed: int = 0, **kw):
    return helpers.make_env(task, robots=robot, seed=seed, **kw)


class ActionRecorder(Wrapper):
    """Records the actions that reach the env (what the controller executes)."""

    def __init__(self, env):
        super().__init__(env)
        self.actions: list[np.ndarray] = []

    def step(self, action):
        self.actions.append(np.array(action, copy=True))
        return self.env.step(action)


@pytest.fixture(scope="module")
def aligned():
    recorder = ActionRecorder(make_env(has_offscreen_renderer=True))
    wrapper = SharedAutonomyWrapper(recorder, AssistConfig.paper("aligned"))
    wrapper.reset()
    return wrapper, recorder


@pytest.mark.render
def test_step_returns_robosuite_tuple_and_assist_info(aligned) -> None:
    wrapper, _ = aligned
    wrapper.reset()
    action = np.zeros(7)
    action[0] = 0.5
    obs, reward, done, info = wrapper.step(action)
    assert isinstance(obs, dict) and "robot0_eef_pos" in obs
    assert isinstance(reward, float) and isinstance(done, bool)
    assist = info["assist"]
    names = wrapper.env.goals().names
    assert tuple(assist["belief"]) == names == assist["goal_names"]
    assert sum(assist["belief"].values()) == pytest.approx(1.0)
    assert 0.0 <= assist["alpha"] <= 1.0
    for key in ("human_action", "robot_action", "blended_action"):
        assert assist[key].shape == (3,)
    np.testing.assert_array_equal(assist["human_action"], [0.5, 0.0, 0.0])
    assert assist["mode"] == "aligned"
    assert assist["phase"] == wrapper.env.task_phase
    assert assist["intended_goal"] in names


@pytest.fixture(scope="module")
def plain():
    """A camera-less Seasoning env (seed 0) for the tests that wrap an env of their own: each
    wraps it anew and reseeds it before its reset, so its episode is the same whatever ran on
    the env before (building one env per test cost 0.2-0.5 s each, for nothing they check)."""
    env = make_env()
    yield env
    env.close()


def fresh(env, seed: int = 0):
    """``env`` reseeded, for a wrapper's reset to start an episode of ``seed`` alone."""
    env.reseed(seed)
    return env


@pytest.fixture(scope="module")
def rotated():
    """Seasoning with the robot's base turned 0.7 rad about z (robosuite's set_base_ori)."""
    from robosuite_sa.envs.seasoning import Seasoning

    original = Seasoning._load_model

    def load_rotated(self):
        original(self)
        self.robots[0].robot_model.set_base_ori(np.array([0.0, 0.0, 0.7]))

    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(Seasoning, "_load_model", load_rotated)
        recorder = ActionRecorder(make_env(seed=4))
        wrapper = SharedAutonomyWrapper(recorder, AssistConfig.paper("aligned"))
        wrapper.reset()
    return wrapper, recorder


def test_every_action_in_info_is_in_the_env_actions_frame_with_a_rotated_base(rotated) -> None:
    wrapper, recorder = rotated
    sim, robot = wrapper.env.sim, wrapper.env.robots[0]
    base_body = sim.model.body_name2id(robot.robot_model.root_body)
    r_base = sim.data.body_xmat[base_body].reshape(3, 3)  # world from base, from the sim
    assert np.degrees(np.arccos(r_base[0, 0])) == pytest.approx(0.7 * 180 / np.pi, abs=0.5)
    rng = np.random.default_rng(3)
    for _ in range(15):
        action = np.concatenate([rng.uniform(-1, 1, 3), rng.uniform(-0.2, 0.2, 3), [-1.0]])
        _, _, _, info = wrapper.step(action)
        assist, core = info["assist"], wrapper.last_step
        executed = recorder.actions[-1]  # what the controller received, in its base frame
        # The executed translation, turned into the world, is the core's (world-frame) blend.
        np.testing.assert_allclose(r_base @ executed[:3], core.blended_action, atol=1e-9)
        np.testing.assert_allclose(assist["blended_action"], executed[:3], atol=1e-12)
        np.testing.assert_allclose(r_base @ assist["robot_action"], core.robot_action, atol=1e-9)
        np.testing.assert_allclose(assist["human_action"], action[:3], atol=1e-12)
        np.testing.assert_array_equal(executed[6:], action[6:])  # the gripper passes


def test_teleop_reproduces_the_raw_env_exactly() -> None:
    raw = make_env(seed=5)
    wrapped = SharedAutonomyWrapper(make_env(seed=5), AssistConfig.paper("teleop"))
    raw.reset()
    wrapped.reset()
    np.testing.assert_array_equal(raw.sim.get_state().flatten(), wrapped.sim.get_state().flatten())
    rng = np.random.default_rng(0)
    for _ in range(30):
        action = rng.uniform(-1, 1, 7)
        raw.step(action)
        _, _, _, info = wrapped.step(action)
        assert info["assist"]["alpha"] == 0.0
    np.testing.assert_array_equal(raw.sim.get_state().flatten(), wrapped.sim.get_state().flatten())


def angle_deg(q1: np.ndarray, q2: np.ndarray) -> float:
    rel = T.quat_multiply(q1, T.quat_inverse(q2))
    if rel[3] < 0:  # the same rotation, the short way round
        rel = -rel
    return float(np.degrees(np.linalg.norm(T.quat2axisangle(rel))))


@pytest.mark.parametrize("robot", ["Panda", "UR5e"])
def test_orientation_hold_keeps_the_gripper_within_2_degrees(robot, plain) -> None:
    env = fresh(plain) if robot == "Panda" else make_env(robot=robot)
    wrapper = SharedAutonomyWrapper(env, AssistConfig.paper("learning"))
    wrapper.reset()
    start = wrapper.env.eef_quat()
    worst = 0.0
    for t in range(200):
        action = np.zeros(7)
        action[:3] = 0.4 * np.array([np.sin(t / 15), np.cos(t / 20), 0.3 * np.sin(t / 10)])
        wrapper.step(action)
        worst = max(worst, angle_deg(wrapper.env.eef_quat(), start))
    assert worst <= 2.0, f"{robot}: orientation drifted {worst:.2f} degrees"


def test_operator_rotation_passes_and_is_then_held(plain) -> None:
    wrapper = SharedAutonomyWrapper(fresh(plain), AssistConfig.paper("aligned"))
    wrapper.reset()
    start = wrapper.env.eef_quat()
    turn = np.zeros(7)
    turn[5] = 0.5  # yaw
    for _ in range(10):
        wrapper.step(turn)
    turned = wrapper.env.eef_quat()
    assert angle_deg(turned, start) > 10.0
    for _ in range(60):
        wrapper.step(np.zeros(7))
    assert angle_deg(wrapper.env.eef_quat(), turned) < 2.0


def test_belief_restarts_when_the_phase_changes() -> None:
    env = make_env(task="Seasoning", seed=1)
    wrapper = SharedAutonomyWrapper(env, AssistConfig.paper("learning"))
    wrapper.reset()
    oracle = Oracle(env)
    first_names = env.goals().names
    for _ in range(env.horizon):
        action = oracle.act()
        names_before = wrapper.assist.goals.names
        belief_before = wrapper.assist.belief
        _, _, _, info = wrapper.step(action)
        if env.goals().names != names_before:
            # The env moved on during this step; the next step restarts the belief.
            pending = env.assist_targets()  # the core infers over the approach targets
            action = oracle.act()
            fresh = SharedAutonomy(wrapper.config)
            fresh.reset(pending)
            expected = fresh.step(env.eef_pos(), action[:3]).belief
            _, _, _, info = wrapper.step(action)
            assert info["assist"]["goals_changed"] is True
            assert info["assist"]["goal_names"] == pending.names != first_names
            np.testing.assert_allclose(wrapper.assist.belief, expected, atol=1e-12)
            assert belief_before.max() > 0.5  # the old belief had learnt something
            return
    pytest.fail("the oracle never reached a second phase")


def test_markers_follow_the_belief_only_in_modes_that_show_it(plain, monkeypatch) -> None:
    original = plain.set_goal_markers
    for mode, shown in (("aligned", True), ("communication", True), ("learning", False)):
        env = fresh(plain)
        calls: list = []
        monkeypatch.setattr(
            env,
            "set_goal_markers",
            lambda b, calls=calls, o=original: (
                calls.append(None if b is None else np.array(b)),
                o(b),
            ),
        )
        wrapper = SharedAutonomyWrapper(env, AssistConfig.paper(mode))
        wrapper.reset()
        action = np.zeros(7)
        action[1] = 1.0
        for _ in range(5):
            wrapper.step(action)
        if shown:
            assert calls[-1] is not None
            np.testing.assert_allclose(calls[-1], wrapper.assist.belief)
        else:
            assert calls and all(c is None for c in calls)


@pytest.mark.render
def test_render_frame_has_the_hud_only_in_modes_that_show_it(aligned) -> None:
    wrapper, _ = aligned
    wrapper.reset()
    with_hud = wrapper.render_frame("frontview", 128, 128)
    plain = wrapper.render_frame("frontview", 128, 128, overlay=False)
    assert with_hud.shape == (128, 128, 3) and with_hud.dtype == np.uint8
    assert plain.std() > 5  # not blank
    assert np.abs(with_hud.astype(int) - plain).sum() > 0
    # The same env (and its render context) under a wrapper of a mode without the HUD.
    learning = SharedAutonomyWrapper(wrapper.env, AssistConfig.paper("learning"))
    learning.reset()
    np.testing.assert_array_equal(
        learning.render_frame("frontview", 96, 96),
        learning.render_frame("frontview", 96, 96, overlay=False),
    )


@pytest.mark.render
def test_render_frame_rejects_unknown_cameras_and_missing_renderer(aligned, plain) -> None:
    wrapper, _ = aligned
    with pytest.raises(ValueError, match=r"unknown camera .topview.; allowed: .*frontview"):
        wrapper.render_frame("topview")
    no_render = SharedAutonomyWrapper(fresh(plain), AssistConfig.paper("aligned"))
    no_render.reset()
    with pytest.raises(InvalidConfig, match="has_offscreen_renderer=True"):
        no_render.render_frame()


@pytest.mark.render  # the `aligned` wrapper's env has an offscreen renderer
@pytest.mark.parametrize(
    ("action", "words"),
    [
        (np.full(7, np.nan), "must be finite"),
        (np.zeros(6), "must have shape (7,)"),
        ("forward", "must be numeric"),
    ],
    ids=["nan", "short", "text"],
)
def test_bad_actions_are_named(aligned, action, words) -> None:
    wrapper, _ = aligned
    with pytest.raises(InvalidInput) as err:
        wrapper.step(action)
    assert words in str(err.value)


def test_env_without_the_sa_api_is_refused() -> None:
    lift = helpers.make_env("Lift")
    with pytest.raises(InvalidConfig, match=r"lacks the shared-autonomy API.*Seasoning"):
        SharedAutonomyWrapper(lift)


def test_two_arm_robots_are_refused() -> None:
    fake = SimpleNamespace(
        goals=None,
        task_phase="",
        intended_goal="",
        eef_pos=None,
        set_goal_markers=None,
        robots=[SimpleNamespace(arms=["right", "left"])],
    )
    with pytest.raises(InvalidConfig, match=r"one single-arm robot .* \[2\] arm"):
        SharedAutonomyWrapper(fake)


def test_reset_follows_robosuites_new_robot_objects(plain) -> None:
    # robosuite builds new Robot and controller objects on every reset; a wrapper holding the
    # old ones would read a stale controller (frame, scale, goal-update mode).
    wrapper = SharedAutonomyWrapper(fresh(plain), AssistConfig.paper("aligned"))
    wrapper.reset()
    before = wrapper.env.robots[0].composite_controller.part_controllers["right"]
    wrapper.reset()
    after = wrapper.env.robots[0].composite_controller.part_controllers["right"]
    assert after is not before
    assert wrapper._ctrl is after


@pytest.mark.parametrize("mode", ["learning", "aligned"])
def test_the_arm_stays_put_until_the_first_push_and_info_says_it_waits(mode: str) -> None:
    wrapper = SharedAutonomyWrapper(make_env(seed=2), AssistConfig.paper(mode))
    wrapper.reset()
    env = wrapper.env
    start, prior = env.eef_pos().copy(), wrapper.assist.belief.copy()
    idle = np.zeros(7)
    idle[-1] = -1.0  # gripper open, nothing pressed
    for _ in range(60):  # 3 s of nobody at the stick
        _, _, _, info = wrapper.step(idle)
        assert info["assist"]["waiting"] is True
        assert info["assist"]["alpha"] == 0.0
        np.testing.assert_array_equal(info["assist"]["blended_action"], np.zeros(3))
    assert np.linalg.norm(env.eef_pos() - start) < 1e-3
    np.testing.assert_array_equal(wrapper.assist.belief, prior)
    push = idle.copy()
    push[0] = 0.6
    _, _, _, info = wrapper.step(push)
    assert info["assist"]["waiting"] is False
    for _ in range(20):  # let go: the assistance now carries on from what it has heard
        _, _, _, info = wrapper.step(idle)
        assert info["assist"]["waiting"] is False
    assert np.linalg.norm(env.eef_pos() - start) > 0.01
    env.close()


def test_a_config_that_is_not_one_a_second_wrapper_and_bad_listeners_are_refused(plain) -> None:
    # Issue 35: SharedAutonomyWrapper(env, "aligned") raised AttributeError ('normalizer'); a
    # wrapper around a wrapper blended the assistance twice; belief_listeners=[3] failed only
    # at the first step.
    env = plain
    wrapper = SharedAutonomyWrapper(env)
    with pytest.raises(InvalidConfig, match=r"`config` must be an AssistConfig .*got str"):
        SharedAutonomyWrapper(env, "aligned")  # type: ignore[arg-type]
    with pytest.raises(InvalidConfig, match="already inside a SharedAutonomyWrapper"):
        SharedAutonomyWrapper(wrapper)
    with pytest.raises(InvalidConfig, match="already inside a SharedAutonomyWrapper"):
        SharedAutonomyWrapper(ActionRecorder(wrapper))
    with pytest.raises(InvalidConfig, match=r"`belief_listeners` must be callables.*3"):
        SharedAutonomyWrapper(env, belief_listeners=[print, 3])  # type: ignore[list-item]
