"""Damaged episode files are never packed silently; a flipped bit fails its read.

gather checks each episode file as playback checks a demo (``layout.check_demo``): it refuses
a damaged one, naming it and what is wrong, and writes nothing; ``--skip-damaged`` leaves it
out, on disk, and says so. Every dataset carries a Fletcher-32 checksum.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import h5py
import numpy as np
import pytest
from fault_helpers import copy_collection, edit_episode, episode_file

from robosuite_sa.collection import DemoFileError, check_hdf5, gather
from robosuite_sa.collection.gather import check_episode_file
from robosuite_sa.collection.schema import model_state_size
from robosuite_sa.scripts.collect import main as collect_main

pytestmark = pytest.mark.sim  # the episode files come from a real (short) collection


def _replace(group: Any, name: str, data: Any) -> None:
    del group[name]
    group.create_dataset(name, data=data)


def _nan_state(g: Any) -> None:
    states = g["states"][()]
    states[4, 7] = np.nan
    _replace(g, "states", states)


def _inf_action(g: Any) -> None:
    actions = g["actions"][()]
    actions[2, 0] = np.inf
    _replace(g, "actions", actions)


def _huge_human_action(g: Any) -> None:
    # Issue 35: human_actions times 1e6 passed every check and went into the LeRobot export.
    _replace(g, "human_actions", g["human_actions"][()] * 1e6)


def _model_not_xml(g: Any) -> None:
    g.attrs["model_file"] = "not a model"


def _model_bad_xml(g: Any) -> None:
    g.attrs["model_file"] = "<mujoco><worldbody><body></worldbody>"


def _states_short(g: Any) -> None:
    _replace(g, "states", g["states"][()][:, :-3])


DAMAGE: list[tuple[Callable[[Any], None], str]] = [
    (_nan_state, "`states` holds 1 NaN or infinite value(s) (first at step 4)"),
    (_inf_action, "`actions` holds 1 NaN or infinite value(s) (first at step 2)"),
    (_huge_human_action, "env actions stay in [-1, 1] (devices and the controller clip them)"),
    (_model_not_xml, "attribute `model_file` is not MuJoCo XML"),
    (_model_bad_xml, "attribute `model_file` is not well-formed XML"),
    (_states_short, "`states` has 57 columns but its `model_file`'s state has 60"),
]
IDS = [
    "nan-state",
    "inf-action",
    "huge-human-action",
    "model-not-xml",
    "model-bad-xml",
    "states-3-short",
]


@pytest.mark.parametrize(("damage", "message"), DAMAGE, ids=IDS)
def test_gather_refuses_a_damaged_episode_naming_it_and_writes_nothing(
    reach_episodes: Path,
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    damage: Callable[[Any], None],
    message: str,
) -> None:
    directory = copy_collection(reach_episodes, tmp_path / "demos")
    damaged = episode_file(directory, 2)
    edit_episode(damaged, damage)
    with pytest.raises(DemoFileError, match="1 damaged episode file") as exc:
        gather(directory, "all")
    assert str(damaged) in str(exc.value) and message in str(exc.value)
    assert not (directory / "demo.hdf5").exists()
    # the command line: exit 2, the same message, the flag to skip
    assert collect_main(["gather", str(directory)]) == 2
    err = capsys.readouterr().err
    assert message in err and "--skip-damaged" in err
    assert not (directory / "demo.hdf5").exists()
    # --skip-damaged: the other is packed, the damaged one reported and kept on disk
    assert collect_main(["gather", str(directory), "--skip-damaged"]) == 0
    out = capsys.readouterr().out
    assert "1 demo(s) from 1 episode(s)" in out
    assert f"damaged episode file left out (kept on disk): episode file {damaged}" in out
    assert damaged.exists()
    with h5py.File(directory / "demo.hdf5", "r") as f:
        sources = [f["data"][d].attrs["episode"] for d in check_hdf5(f.filename).demos]
    assert sources == ["ep_000001.hdf5"]


def _flip_a_bit(path: Path, dataset: str) -> None:
    """Flip one bit of ``dataset``'s stored bytes, as a failing disk would."""
    with h5py.File(path, "r") as f:
        info = f[f"episode/{dataset}"].id.get_chunk_info(0)
    with path.open("r+b") as fh:
        fh.seek(info.byte_offset + 100)
        byte = fh.read(1)[0]
        fh.seek(info.byte_offset + 100)
        fh.write(bytes([byte ^ 0x04]))


@pytest.mark.parametrize("dataset", ["states", "human_actions", "phase"])
def test_a_flipped_bit_fails_the_read_naming_the_dataset(
    reach_episodes: Path, tmp_path: Path, dataset: str
) -> None:
    directory = copy_collection(reach_episodes, tmp_path / "demos")
    path = episode_file(directory, 1)
    with h5py.File(path, "r") as f:
        assert all(f["episode"][name].fletcher32 for name in f["episode"])
    _flip_a_bit(path, dataset)
    with pytest.raises(DemoFileError, match=rf"`{dataset}` is damaged \(its Fletcher-32"):
        check_episode_file(path)
    with pytest.raises(DemoFileError, match=rf"ep_000001.hdf5.*`{dataset}` is damaged"):
        gather(directory, "all")


def test_gather_of_the_intact_files_keeps_the_checksums(reach_episodes: Path, tmp_path: Path):
    directory = copy_collection(reach_episodes, tmp_path / "demos")
    assert gather(directory, "all").demos == 2
    with h5py.File(directory / "demo.hdf5", "r") as f:
        demo = f["data/demo_1"]
        assert all(demo[name].fletcher32 for name in demo)
        assert demo["goal_names"].asstr()[0, 0] == "red"  # the strings read back as text


def test_the_state_width_from_the_model_is_mujocos(reach_episodes: Path) -> None:
    from helpers import make_env

    with h5py.File(episode_file(reach_episodes, 1), "r") as f:
        group = f["episode"]
        assert model_state_size(group.attrs["model_file"]) == group["states"].shape[1]
    env = make_env("Seasoning")  # free joints of the items, slides of the task's state
    try:
        assert model_state_size(env.sim.model.get_xml()) == len(env.sim.get_state().flatten())
    finally:
        env.close()


def test_a_directory_given_as_the_demo_file_is_named_as_one(reach_episodes: Path) -> None:
    # Issue 35: the exports said "no such file" of a directory.
    with pytest.raises(DemoFileError, match=r"is a directory, not a demo file \(a collection"):
        check_hdf5(reach_episodes)
