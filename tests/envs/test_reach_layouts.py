"""ReachCube's layout mappings: the paper's three real layouts and custom ones, in the robot's
base frame, with the end effector started by inverse kinematics; the layouts 0-2 unchanged."""

from __future__ import annotations

import json
from collections.abc import Iterator
from typing import Any

import numpy as np
import pytest

from robosuite_sa.envs import ReachCube
from robosuite_sa.envs.reach_cube import solve_site_ik
from robosuite_sa.errors import InvalidConfig, UnknownName

from ._helpers import make_env

PAPER = tuple(ReachCube.PAPER_LAYOUTS)
CUBE_Z = ReachCube.TABLE_TOP_Z + ReachCube.HALF_SIZE + 0.002  # m, a resting cube's centre
#: Two goals with names that are no colour, the intended one not green: what a log may give.
CUSTOM = ReachCube.make_layout(
    {"cup": (0.55, -0.1, 0.06), "green": np.array([0.45, 0.2, 0.1])},
    intended="cup",
    start=[0.4, 0.05, 0.35],
)


def _base_xy(env: Any) -> np.ndarray:
    robot = env.robots[0]
    return np.array(env.sim.data.get_body_xpos(robot.robot_model.root_body))[:2]


def _cube_pos(env: Any) -> dict[str, np.ndarray]:
    return {c: env._body_pos(obj) for c, obj in env.cubes.items()}


def _gripper_axis(env: Any) -> np.ndarray:
    """The grip site's z axis (world): where the fingers point."""
    site = env.robots[0].eef_site_id[env.robots[0].arms[0]]
    return np.array(env.sim.data.site_xmat[site]).reshape(3, 3)[:, 2]


def _put_eef_at(env: Any, pos: np.ndarray) -> None:
    """Set the arm's joints (no physics step) so the grip site is at ``pos``, gripper down."""
    robot = env.robots[0]
    site = robot.eef_site_id[robot.arms[0]]
    joints = [env.sim.model.joint_name2id(j) for j in robot.robot_arm_joints]
    target_mat = np.array(env.sim.data.site_xmat[site]).reshape(3, 3)
    result = solve_site_ik(
        env.sim.model._model, site, joints, pos, target_mat, qpos=env.sim.data.qpos
    )
    assert result.position_error < 1e-4
    env.sim.data.qpos[robot._ref_joint_pos_indexes] = result.qpos
    env.sim.forward()
    env.forget_goals()


@pytest.fixture(scope="module", params=PAPER)
def paper_env(request: pytest.FixtureRequest) -> Iterator[Any]:
    env = make_env("ReachCube", layout=request.param, initialization_noise=None, seed=0)
    yield env
    env.close()


@pytest.fixture(scope="module")
def custom_env() -> Iterator[Any]:
    env = make_env("ReachCube", layout=CUSTOM, initialization_noise=None, seed=0)
    yield env
    env.close()


@pytest.fixture(scope="module")
def default_env() -> Iterator[Any]:
    env = make_env("ReachCube", layout=0, initialization_noise=None, seed=0)
    yield env
    env.close()


# ----------------------------------------------------------------- the paper's layouts
@pytest.mark.sim
def test_paper_cubes_rest_on_the_table_at_the_base_plus_the_goal(paper_env: Any) -> None:
    paper_env.reset()
    spec = ReachCube.PAPER_LAYOUTS[paper_env.layout]
    assert paper_env.goals().names == ("red", "yellow", "green") == tuple(spec["goals"])
    base = _base_xy(paper_env)
    for c, pos in _cube_pos(paper_env).items():
        np.testing.assert_allclose(pos[:2], base + spec["goals"][c][:2], atol=1e-9)
        assert pos[2] == pytest.approx(CUBE_Z, abs=1e-9), c  # on the table, not the goal's z
    np.testing.assert_allclose(paper_env.goals().positions[2], _cube_pos(paper_env)["green"])


@pytest.mark.sim
def test_paper_start_is_reached_with_the_default_gripper_orientation(
    paper_env: Any, default_env: Any
) -> None:
    paper_env.reset()
    sx, sy, sz = ReachCube.PAPER_START
    start = paper_env.start_pos
    # As high above the green cube as the real start was above the green goal (z 0.1).
    np.testing.assert_allclose(
        start, [*(_base_xy(paper_env) + np.array([sx, sy])), CUBE_Z + sz - 0.1]
    )
    assert np.linalg.norm(paper_env.eef_pos() - start) < 1e-3
    default_env.reset()
    cos = float(_gripper_axis(paper_env) @ _gripper_axis(default_env))
    assert cos > np.cos(0.01)  # pointing down as robosuite's default pose does
    assert _gripper_axis(paper_env)[2] < -0.99


@pytest.mark.sim
def test_paper_intended_goal_is_green_and_success_is_at_the_green_cube(paper_env: Any) -> None:
    paper_env.reset()
    assert paper_env.intended_goal == "green"
    assert not paper_env.succeeded and paper_env.task_phase == "reach"
    cubes = _cube_pos(paper_env)
    _put_eef_at(paper_env, cubes["red"] + (0.0, 0.0, 0.01))
    assert not paper_env.succeeded  # at another cube
    _put_eef_at(paper_env, cubes["green"] + (0.0, 0.0, 0.01))
    assert paper_env.succeeded and paper_env.reward() == 1.0
    paper_env.reset()


@pytest.mark.sim
def test_paper_approach_targets_are_above_the_cubes_until_the_gripper_is_over_one(
    paper_env: Any,
) -> None:
    paper_env.reset()
    goals, targets = paper_env.goals(), paper_env.assist_targets()
    assert targets.names == goals.names
    np.testing.assert_allclose(targets.positions[:, :2], goals.positions[:, :2])
    np.testing.assert_allclose(
        targets.positions[:, 2], goals.positions[:, 2] + ReachCube.REACH_LIFT
    )
    _put_eef_at(paper_env, goals.position("yellow") + np.array([0.0, 0.0, 0.06]))
    targets = paper_env.assist_targets()
    np.testing.assert_allclose(targets.position("yellow"), goals.position("yellow"), atol=1e-6)
    for c in ("red", "green"):
        assert targets.position(c)[2] == pytest.approx(goals.position(c)[2] + ReachCube.REACH_LIFT)
    paper_env.reset()


@pytest.mark.sim
@pytest.mark.parametrize("paper_env", ["paper1"], indirect=True)  # one is enough
def test_paper_reset_is_the_same_every_time_and_deterministic_too(paper_env: Any) -> None:
    paper_env.reset()
    first = paper_env.sim.get_state().flatten()
    paper_env.reset()
    np.testing.assert_array_equal(paper_env.sim.get_state().flatten(), first)
    # robosuite's deterministic reset (DataCollectionWrapper's): the robot from its init_qpos.
    xml = paper_env.sim.model.get_xml()
    states = []
    for _ in range(2):
        paper_env.reset_from_xml_string(xml)
        states.append(paper_env.sim.get_state().flatten())
        assert np.linalg.norm(paper_env.eef_pos() - paper_env.start_pos) < 1e-3
    np.testing.assert_array_equal(states[0], states[1])
    paper_env.reset()


@pytest.mark.sim
def test_initialization_noise_still_applies_on_top_of_the_start() -> None:
    env = make_env("ReachCube", layout="paper1", initialization_noise="default", seed=5)
    try:
        eefs = []
        for _ in range(2):
            env.reset()
            eefs.append(env.eef_pos())
            assert 1e-4 < np.linalg.norm(env.eef_pos() - env.start_pos) < 0.1
        assert np.linalg.norm(eefs[0] - eefs[1]) > 1e-4
        env.reset_from_xml_string(env.sim.model.get_xml())  # deterministic: no noise
        assert np.linalg.norm(env.eef_pos() - env.start_pos) < 1e-3
    finally:
        env.close()


# ----------------------------------------------------------------- custom layouts
@pytest.mark.sim
def test_custom_layout_names_colours_intent_and_start(custom_env: Any) -> None:
    custom_env.reset()
    assert custom_env.goals().names == ("cup", "green")
    assert custom_env.intended_goal == "cup"
    assert custom_env.assist_targets().names == ("cup", "green")
    m = custom_env.sim.model
    rgba = {c: tuple(m.geom_rgba[m.geom_name2id(f"{c}_cube_g0_vis")]) for c in ("cup", "green")}
    assert rgba["cup"] != rgba["green"] and rgba["green"] == pytest.approx((0.1, 0.75, 0.2, 1.0))
    base = _base_xy(custom_env)
    cubes = _cube_pos(custom_env)
    np.testing.assert_allclose(cubes["cup"], [*(base + np.array([0.55, -0.1])), CUBE_Z], atol=1e-9)
    # The start is 0.35 - 0.06 above the intended cup.
    np.testing.assert_allclose(
        custom_env.start_pos, [*(base + np.array([0.4, 0.05])), CUBE_Z + 0.29]
    )
    assert np.linalg.norm(custom_env.eef_pos() - custom_env.start_pos) < 1e-3
    _put_eef_at(custom_env, cubes["green"] + (0.0, 0.0, 0.01))
    assert not custom_env.succeeded
    _put_eef_at(custom_env, cubes["cup"] + (0.0, 0.0, 0.01))
    assert custom_env.succeeded
    custom_env.reset()


@pytest.mark.sim
def test_env_rebuilt_from_its_recorded_layout_is_the_same(custom_env: Any) -> None:
    recorded = json.loads(json.dumps({"env_name": "ReachCube", "layout": custom_env.layout}))
    assert recorded["layout"] == CUSTOM
    rebuilt = make_env(recorded.pop("env_name"), **recorded, initialization_noise=None, seed=0)
    try:
        custom_env.reset()
        rebuilt.reset()
        for c, pos in _cube_pos(custom_env).items():
            np.testing.assert_array_equal(_cube_pos(rebuilt)[c], pos)
        np.testing.assert_array_equal(rebuilt.start_pos, custom_env.start_pos)
        np.testing.assert_array_equal(rebuilt.eef_pos(), custom_env.eef_pos())
        assert rebuilt.intended_goal == "cup"
    finally:
        rebuilt.close()


@pytest.mark.sim
def test_a_layout_given_as_json_text_is_the_mapping(custom_env: Any) -> None:
    text = json.dumps(CUSTOM)  # hashable, as a study's condition options are
    env = make_env("ReachCube", layout=text, initialization_noise=None, seed=0)
    try:
        assert env.layout == text and env.intended_goal == "cup"
        env.reset()
        custom_env.reset()
        np.testing.assert_array_equal(
            env.sim.get_state().flatten(), custom_env.sim.get_state().flatten()
        )
    finally:
        env.close()


@pytest.mark.sim
@pytest.mark.parametrize("paper_env", ["paper1"], indirect=True)  # one is enough
def test_a_named_paper_layout_equals_its_mapping(paper_env: Any) -> None:
    as_mapping = ReachCube.check_layout(ReachCube.PAPER_LAYOUTS[paper_env.layout])
    json.dumps(as_mapping)  # plain JSON, what a recording holds
    env = make_env("ReachCube", layout=as_mapping, initialization_noise=None, seed=0)
    try:
        env.reset()
        paper_env.reset()
        np.testing.assert_array_equal(
            env.sim.get_state().flatten(), paper_env.sim.get_state().flatten()
        )
    finally:
        env.close()


# ----------------------------------------------------------------- layouts 0-2 unchanged
@pytest.mark.sim
@pytest.mark.parametrize("layout", range(len(ReachCube.LAYOUTS)))
def test_int_layouts_are_the_table_of_layouts(default_env: Any, layout: int) -> None:
    env = default_env if layout == 0 else make_env("ReachCube", layout=layout, seed=0)
    try:
        env.reset()
        assert env.goals().names == ("red", "blue", "green") == ReachCube.CUBES
        assert env.intended_goal == "green" and env.start_pos is None and env.layout == layout
        for c, (x, y) in ReachCube.LAYOUTS[layout].items():
            np.testing.assert_array_equal(_cube_pos(env)[c], [x, y, CUBE_Z])
        robot = env.robots[0]
        np.testing.assert_array_equal(robot.init_qpos, robot.robot_model.init_qpos)
    finally:
        if env is not default_env:
            env.close()


# ----------------------------------------------------------------- bad layouts
@pytest.mark.parametrize(
    ("layout", "error", "names"),
    [
        pytest.param({"goals": {}}, InvalidConfig, ["layout['goals']", "1 to 3"], id="no-goals"),
        pytest.param(
            {"goals": {f"c{i}": [0.5, 0.1 * i, 0.1] for i in range(4)}},
            InvalidConfig,
            ["layout['goals']", "1 to 3"],
            id="four-goals",
        ),
        pytest.param(
            {"goals": {"red": [0.5, float("inf"), 0.1]}},
            InvalidConfig,
            ["layout['goals']['red']", "finite"],
            id="inf",
        ),
        pytest.param(
            {"goals": {"red": [0.5, "0.1", 0.1]}},
            InvalidConfig,
            ["layout['goals']['red']", "non-numeric"],
            id="string-coordinate",
        ),
        pytest.param(
            {"goals": {"red": [0.5, 0.1]}}, InvalidConfig, ["layout['goals']['red']", "3"], id="2d"
        ),
        pytest.param(
            {"goals": {"red": [0.5, 0.1, 0.1]}, "intended": "red", "start": [0.3, None, 0.4]},
            InvalidConfig,
            ["layout['start']", "non-numeric"],
            id="bad-start",
        ),
        pytest.param(
            {"goals": {"red cube": [0.5, 0.1, 0.1]}},
            InvalidConfig,
            ["layout['goals']", "red cube"],
            id="bad-name",
        ),
        pytest.param(
            {"goals": {"red": [0.5, 0.1, 0.1]}, "colors": {}},
            UnknownName,
            ["layout` key", "colors", "goals, intended, start, frame"],
            id="unknown-key",
        ),
        pytest.param(
            {"goals": {"red": [0.5, 0.1, 0.1]}},  # intended defaults to green
            UnknownName,
            ["layout['intended']", "green", "allowed: red"],
            id="intended-missing",
        ),
        pytest.param(
            {"goals": {"red": [0.5, 0.1, 0.1]}, "intended": "red", "frame": "world"},
            UnknownName,
            ["layout['frame']", "world", "allowed: base"],
            id="frame",
        ),
    ],
)
def test_bad_layouts_name_the_field_and_what_is_allowed(
    layout: dict[str, Any], error: type[Exception], names: list[str]
) -> None:
    with pytest.raises(error) as info:
        ReachCube.check_layout(layout)
    for name in names:
        assert name in str(info.value)
    with pytest.raises(error):  # the env refuses it before building a model
        ReachCube(robots="Panda", layout=layout)


def test_unknown_layout_names_lists_the_paper_layouts() -> None:
    with pytest.raises(UnknownName) as info:
        ReachCube(robots="Panda", layout="paper4")
    for name in ("0", "1", "2", "None", "paper1", "paper2", "paper3", "mapping"):
        assert name in str(info.value)


@pytest.mark.parametrize(
    ("text", "error", "names"),
    [
        pytest.param('{"goals": ', InvalidConfig, ["not JSON"], id="broken-json"),
        pytest.param('{"goals": {}}', InvalidConfig, ["layout['goals']"], id="no-goals"),
        pytest.param('{"goal": {}}', UnknownName, ["layout` key", "goal"], id="unknown-key"),
    ],
)
def test_bad_layout_json_text_is_refused_like_the_mapping(
    text: str, error: type[Exception], names: list[str]
) -> None:
    with pytest.raises(error) as info:
        ReachCube(robots="Panda", layout=text)
    for name in names:
        assert name in str(info.value)


_PAPER1_GOALS = dict(ReachCube.PAPER_LAYOUTS["paper1"]["goals"])


@pytest.mark.sim
@pytest.mark.parametrize(
    ("layout", "names"),
    [
        pytest.param(
            ReachCube.make_layout({**_PAPER1_GOALS, "red": (1.2, 0.1, 0.1)}),
            ["layout['goals']['red']", "off the table", "[0.180, 0.940]"],
            id="off-the-table",
        ),
        pytest.param(
            ReachCube.make_layout({**_PAPER1_GOALS, "red": (0.47, 0.26, 0.1)}),
            ["layout['goals']", "'red' and 'green' overlap"],
            id="overlap",
        ),
        pytest.param(
            ReachCube.make_layout(_PAPER1_GOALS, start=(1.4, 0.0, 0.3)),
            ["layout['start']", "[1.4, 0.0, 0.3]", "out of the arm's reach", "mm"],
            id="unreachable-start",
        ),
    ],
)
def test_layouts_the_scene_cannot_hold_are_refused(
    layout: dict[str, Any], names: list[str]
) -> None:
    with pytest.raises(InvalidConfig) as info:
        make_env("ReachCube", layout=layout)
    for name in names:
        assert name in str(info.value)


def test_make_layout_gives_plain_json_and_the_paper_layouts_are_read_only() -> None:
    paper1 = ReachCube.PAPER_LAYOUTS["paper1"]
    built = ReachCube.make_layout(dict(paper1["goals"]), start=ReachCube.PAPER_START)
    assert built == json.loads(json.dumps(built)) == ReachCube.check_layout(paper1)
    assert built["intended"] == "green" and built["frame"] == "base"
    assert built["goals"]["green"] == [0.45, 0.275, 0.1]
    with pytest.raises(TypeError):
        paper1["goals"]["green"] = (0.0, 0.0, 0.0)  # type: ignore[index]
