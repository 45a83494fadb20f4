"""Playback fails loudly: NaN anywhere, malformed datasets and attributes are DemoFileErrors."""

from __future__ import annotations

import json
import shutil
from collections.abc import Callable
from pathlib import Path
from typing import Any

import h5py
import numpy as np
import pytest

from robosuite_sa.collection import DemoFileError
from robosuite_sa.collection.demo_playback import playback_demo
from robosuite_sa.scripts.playback import main

pytestmark = pytest.mark.sim


def _replace(group: Any, name: str, data: Any) -> None:
    del group[name]
    group.create_dataset(name, data=data)


def _nan_states(g: Any) -> None:
    _replace(g, "states", np.full(g["states"].shape, np.nan))


def _nan_last_state(g: Any) -> None:
    states = g["states"][()]
    states[-1] = np.nan
    _replace(g, "states", states)


def _inf_action(g: Any) -> None:
    actions = g["actions"][()]
    actions[3, 1] = np.inf
    _replace(g, "actions", actions)


def _nan_stream(g: Any) -> None:
    human = g["human_actions"][()]
    human[2, 0] = np.nan
    _replace(g, "human_actions", human)


def _nan_belief(g: Any) -> None:
    belief = g["belief"][()]
    belief[1, 0] = np.nan  # a real goal's column, not padding
    _replace(g, "belief", belief)


def _string_actions(g: Any) -> None:
    _replace(g, "actions", np.full(g["actions"].shape, b"x", dtype="S1"))


def _flat_states(g: Any) -> None:
    _replace(g, "states", g["states"][()][:, 0])


def _set(attr: str, value: str) -> Callable[[Any], None]:
    def edit(g: Any) -> None:
        g.attrs[attr] = value

    return edit


CASES = [
    (_nan_states, "`states` holds"),
    (_nan_last_state, "NaN or infinite value(s) (first at step {last})"),
    (_inf_action, "`actions` holds 1 NaN or infinite value(s) (first at step 3)"),
    (_nan_stream, "`human_actions` holds 1 NaN"),
    (_nan_belief, "`belief` holds 1 NaN"),
    (_string_actions, "`actions` must hold numbers"),
    (_flat_states, "`states` has 1 dimension(s)"),
    (_set("ep_meta", "{not json"), "attribute `ep_meta` is not JSON"),
    (_set("assist_config", "[1, 2]"), "attribute `assist_config` is not a JSON object"),
    (_set("model_file", "garbage"), "attribute `model_file` is not MuJoCo XML"),
]
IDS = [
    "nan-states",
    "nan-last-state",
    "inf-action",
    "nan-stream",
    "nan-belief",
    "string-actions",
    "1d-states",
    "ep-meta",
    "assist-config",
    "model-file",
]


@pytest.mark.parametrize(("edit", "message"), CASES, ids=IDS)
def test_a_damaged_demo_is_a_demo_file_error_naming_demo_and_dataset(
    sim_collection: tuple[Path, Any], playback_env: Any, tmp_path: Path, edit, message
) -> None:
    directory, _ = sim_collection
    path = shutil.copy(directory / "demo.hdf5", tmp_path / "demo.hdf5")
    with h5py.File(path, "a") as f:
        edit(f["data/demo_2"])
    with h5py.File(path, "r") as f:
        message = message.format(last=len(f["data/demo_2/actions"]) - 1)
        for use_actions in (False, True):
            with pytest.raises(DemoFileError, match="demo_2") as err:
                playback_demo(
                    playback_env, f["data/demo_2"], use_actions=use_actions, name="demo_2"
                )
            assert message in str(err.value)


def _xml_that_does_not_load(g: Any) -> None:
    g.attrs["model_file"] = "<mujoco><worldbody><geom type='nonsense'/></worldbody></mujoco>"


def _env_info_of_no_env(f: Any) -> None:
    f["data"].attrs["env_info"] = json.dumps({"env_name": "NoSuchEnv", "robots": ["Panda"]})


def _env_info_of_another_env(f: Any) -> None:
    f["data"].attrs["env_info"] = json.dumps({"env_name": "Lift", "robots": ["Panda"]})


@pytest.mark.parametrize(
    ("edit", "message", "extra"),
    [
        (lambda f: _nan_states(f["data/demo_1"]), "demo.hdf5: demo_1: `states` holds", []),
        (
            lambda f: _nan_states(f["data/demo_1"]),
            "demo.hdf5: demo_1: `states` holds",
            ["--use-actions"],
        ),
        pytest.param(
            lambda f: _nan_belief(f["data/demo_1"]),
            "`belief` holds 1 NaN",
            ["--video"],
            marks=pytest.mark.render,
        ),
        # its joints are counted before it loads: none, so no state of 60 fits it
        (
            lambda f: _xml_that_does_not_load(f["data/demo_1"]),
            "demo_1: `states` has 60 columns but its `model_file`'s state has 1",
            [],
        ),
        (_env_info_of_no_env, "does not make an env robosuite knows ('NoSuchEnv')", []),
        (_env_info_of_another_env, "does not load in the env from `env_info`", []),
    ],
    ids=[
        "nan-states",
        "nan-use-actions",
        "nan-belief-video",
        "bad-model",
        "unknown-env",
        "another-env",
    ],
)
def test_the_cli_exits_2_with_a_message(
    sim_collection: tuple[Path, Any],
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    edit,
    message: str,
    extra: list[str],
) -> None:
    directory, _ = sim_collection
    path = shutil.copy(directory / "demo.hdf5", tmp_path / "demo.hdf5")
    with h5py.File(path, "a") as f:
        edit(f)
    if extra == ["--video"]:
        extra = [*extra, str(tmp_path / "out.mp4")]
    assert main([str(path), "--demo", "1", *extra]) == 2
    err = capsys.readouterr().err
    assert "robosuite-sa-playback: error:" in err and message in err
