"""Registration with robosuite: exactly four names, no abstract bases, clashes refused."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from typing import ClassVar

import pytest
import robosuite as suite
from robosuite.environments.base import REGISTERED_ENVS

import robosuite_sa  # noqa: F401
from robosuite_sa.envs import TASKS, EnvNameClash, SharedAutonomyEnv, registered_task_names
from robosuite_sa.errors import InvalidConfig, UnknownName

_PROBE = """
import importlib, json
import robosuite
from robosuite.environments.base import REGISTERED_ENVS
before = dict(REGISTERED_ENVS)
import robosuite_sa
import robosuite_sa as again
import robosuite_sa.envs.seasoning as seasoning
after_first = set(robosuite.ALL_ENVIRONMENTS)
importlib.reload(seasoning)
print(json.dumps({
    "added": sorted(set(robosuite.ALL_ENVIRONMENTS) - set(before)),
    "removed": sorted(set(before) - set(robosuite.ALL_ENVIRONMENTS)),
    "changed": sorted(k for k, v in before.items() if REGISTERED_ENVS.get(k) is not v),
    "same_after_reload": after_first == set(robosuite.ALL_ENVIRONMENTS),
    "reloaded_is_registered": REGISTERED_ENVS["Seasoning"] is seasoning.Seasoning,
}))
"""


@pytest.fixture(scope="module")
def probe() -> dict:
    """Import robosuite, then robosuite_sa (twice, plus a reload), in a fresh interpreter."""
    out = subprocess.run(
        [sys.executable, "-c", _PROBE],
        capture_output=True,
        text=True,
        check=True,
        env=dict(os.environ),
        timeout=120,
    )
    return json.loads(out.stdout.strip().splitlines()[-1])


def test_import_adds_exactly_the_four_tasks(probe: dict) -> None:
    assert probe["added"] == sorted(TASKS)
    assert probe["removed"] == []
    assert probe["changed"] == []


def test_importing_twice_and_reloading_is_harmless(probe: dict) -> None:
    assert probe["same_after_reload"]
    assert probe["reloaded_is_registered"]


@pytest.mark.parametrize("base", ["SharedAutonomyEnv", "KitchenEnv"])
def test_abstract_bases_are_not_registered(base: str) -> None:
    assert base not in suite.ALL_ENVIRONMENTS


def test_registered_names_are_the_tasks() -> None:
    assert registered_task_names() == tuple(sorted(TASKS))
    for name in TASKS:
        assert name in suite.ALL_ENVIRONMENTS


def test_a_clash_with_a_robosuite_name_raises_and_leaves_robosuite_alone() -> None:
    lift = REGISTERED_ENVS["Lift"]
    with pytest.raises(EnvNameClash, match="Lift"):

        class Lift(SharedAutonomyEnv):  # the name robosuite's own Lift has
            PHASES: ClassVar[tuple[str, ...]] = ("reach",)

    assert REGISTERED_ENVS["Lift"] is lift


@pytest.mark.parametrize(
    ("task", "option", "allowed"),
    [
        pytest.param(
            "Seasoning", {"target": "ketchup"}, ["salt", "pepper"], id="seasoning-ketchup"
        ),
        pytest.param("Drink", {"target": "salt"}, ["can"], id="drink-salt"),
        pytest.param("Utensil", {"target": "knife"}, ["spoon", "fork"], id="utensil-knife"),
        pytest.param("ReachCube", {"layout": 3}, ["0", "1", "2"], id="reachcube-layout3"),
        pytest.param("ReachCube", {"layout": 1.0}, ["0", "1", "2"], id="reachcube-layout-float"),
    ],
)
def test_unknown_task_options_name_the_allowed_values(
    task: str, option: dict, allowed: list
) -> None:
    with pytest.raises(UnknownName) as info:
        suite.make(
            task, robots="Panda", has_offscreen_renderer=False, use_camera_obs=False, **option
        )
    assert isinstance(info.value, ValueError)
    for value in allowed:
        assert value in str(info.value)


def test_out_of_range_jitter_is_refused() -> None:
    with pytest.raises(InvalidConfig, match="jitter"):
        suite.make("Drink", robots="Panda", has_offscreen_renderer=False, jitter=0.2)


@pytest.mark.parametrize(
    ("kwargs", "words"),
    [
        ({"horizon": 0}, "`horizon` must be an integer in [1, 10000000]"),
        ({"horizon": -1}, "`horizon` must be an integer in [1, 10000000]"),
        ({"horizon": 2.5}, "`horizon` must be an integer"),
        ({"seed": -3}, "`seed` must be in the range [0, 2**63), got -3"),
        ({"seed": "a"}, "`seed` must be an integer in the range [0, 2**63)"),
    ],
    ids=["horizon-0", "horizon-minus-1", "horizon-float", "seed-negative", "seed-str"],
)
def test_a_bad_horizon_or_seed_is_named_before_the_model_is_built(kwargs, words) -> None:
    # Issue 35: robosuite took horizon 0 or -1 (every episode over at once), and a negative
    # seed gave numpy's message, which names no seed; the Gymnasium env passes both through.
    import robosuite as suite

    from robosuite_sa.errors import InvalidConfig

    with pytest.raises(InvalidConfig) as err:
        suite.make("Seasoning", robots="Panda", has_renderer=False, use_camera_obs=False, **kwargs)
    assert words in str(err.value)
