"""The online study's settings file: the paper's five load, and every bad field is named."""

from __future__ import annotations

import math

import numpy as np
import pytest

from robosuite_sa.assist import AssistConfig
from robosuite_sa.online.motion import percent, robot_motion
from robosuite_sa.online.settings import SettingsError, default_settings, load_settings

GOOD = """
name = "mine"
[motion]
steps = 10
[[settings]]
id = "a"
robot_start = [0.0, -0.4]
[[settings.objects]]
name = "green square"
shape = "square"
colour = "green"
position = [-0.2, 0.3]
prior = 0.6
goal = true
[[settings.objects]]
name = "red circle"
shape = "circle"
colour = "red"
position = [0.2, 0.3]
prior = 0.4
"""


def test_the_paper_settings_are_five_each_with_one_green_goal() -> None:
    st = default_settings()
    assert len(st.settings) == 5
    for s in st.settings:
        assert s.goal.name == "green square" and s.goal.colour == "green"
        assert sum(o.prior for o in s.objects) == pytest.approx(1.0)
    # the goal leads in some settings and another object in others
    leads = [max(s.objects, key=lambda o: o.prior).goal for s in st.settings]
    assert any(leads) and not all(leads)


def test_a_file_of_ones_own_loads(tmp_path) -> None:
    path = tmp_path / "s.toml"
    path.write_text(GOOD)
    st = load_settings(path)
    assert st.name == "mine" and st.steps == 10 and st.setting("a").goal.position == (-0.2, 0.3)


@pytest.mark.parametrize(
    ("old", "new", "words"),
    [
        ("prior = 0.4", "prior = 0.3", "must sum to 1, got 0.900"),
        ('shape = "circle"', 'shape = "star"', "`shape` 'star'; allowed: square, circle"),
        ('colour = "red"', 'colour = "pink"', "`colour` 'pink'; allowed: green, red"),
        (
            "position = [0.2, 0.3]",
            "position = [0.7, 0.3]",
            "`position[0]` must be in the range [-0.5, 0.5], got 0.7",
        ),
        ("position = [0.2, 0.3]", "position = [0.2]", "must be a list of two numbers"),
        ("prior = 0.4", "prior = 0.4\ngoal = true", "exactly one object must have `goal"),
        ('id = "a"', 'id = "a"\ncolor = 3', "unknown field(s) color"),
        ("steps = 10", "steps = 0", "`steps` must be an integer in [1, 400]"),
        ("robot_start = [0.0, -0.4]", "robot_start = [-0.2, 0.29]", "within 5 cm of `robot_start`"),
        ('name = "red circle"', 'name = "green square"', "two objects share a name"),
    ],
)
def test_a_bad_field_is_named_with_its_setting_and_object(tmp_path, old, new, words) -> None:
    assert old in GOOD
    path = tmp_path / "s.toml"
    path.write_text(GOOD.replace(old, new, 1))
    with pytest.raises(SettingsError) as err:
        load_settings(path)
    assert words in str(err.value)
    assert str(path) in str(err.value)


def test_a_missing_unreadable_or_broken_file_is_named(tmp_path) -> None:
    with pytest.raises(SettingsError, match="no such settings file"):
        load_settings(tmp_path / "none.toml")
    bad = tmp_path / "latin1.toml"
    bad.write_bytes("name = 'caf\xe9'".encode("latin-1"))
    with pytest.raises(SettingsError, match="cannot read it as UTF-8"):
        load_settings(bad)
    broken = tmp_path / "broken.toml"
    broken.write_text("[[settings]\n")
    with pytest.raises(SettingsError, match="not valid TOML"):
        load_settings(broken)


def test_the_motion_is_the_cores_robot_heading_for_what_it_believes() -> None:
    # Every step moves at most k (the robot's action is never faster than the full stick), the
    # belief stays the prior (nobody pushed, and learning reads nothing from silence), and the
    # robot ends nearer the object it believes in most than it started.
    k = AssistConfig.paper("learning").k
    st = default_settings()
    for s in st.settings:
        m = robot_motion(s, st.steps)
        steps = np.linalg.norm(np.diff(m.positions, axis=0), axis=1)
        assert steps.max() <= k + 1e-9 and steps.sum() > 0.1
        np.testing.assert_allclose(
            m.beliefs, np.array([[o.prior for o in s.objects]] * len(m.beliefs))
        )
        lead = max(s.objects, key=lambda o: o.prior)
        assert (
            math.dist(m.positions[-1], lead.position)
            < math.dist(s.robot_start, lead.position) - 0.1
        )


def test_percentages_round_as_the_hud_does() -> None:
    assert [percent(b) for b in (0.0, 0.004, 0.005, 0.454, 0.455, 0.999, 1.0)] == [
        0,
        0,
        1,
        45,
        46,
        100,
        100,
    ]
