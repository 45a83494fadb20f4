"""Corrupt and foreign files fail with messages that name what is missing."""

from __future__ import annotations

import shutil
from pathlib import Path
from typing import Any

import h5py
import numpy as np
import pytest

from robosuite_sa.collection import DemoFileError, check_hdf5
from robosuite_sa.collection.episode_file import (
    atomic_write_hdf5,
    read_session_attrs,
    write_episode,
)
from robosuite_sa.collection.schema import demo_sort_key


def _robosuite_only_file(path: Path) -> Path:
    """A file as robosuite's own gatherer writes it: no shared-autonomy streams."""
    with h5py.File(path, "w") as f:
        data = f.create_group("data")
        for key in ("env", "env_info", "date", "time", "repository_version"):
            data.attrs[key] = "Lift" if key == "env" else "{}"
        demo = data.create_group("demo_1")
        demo.attrs["model_file"] = "<mujoco/>"
        demo.create_dataset("states", data=np.zeros((4, 10)))
        demo.create_dataset("actions", data=np.zeros((4, 7)))
    return path


def test_a_robosuite_file_names_the_missing_streams(tmp_path: Path) -> None:
    path = _robosuite_only_file(tmp_path / "demo.hdf5")
    with pytest.raises(DemoFileError) as err:
        check_hdf5(path)
    message = str(err.value)
    assert "data/demo_1 is missing" in message
    for name in ("`mode`", "`operator`", "`human_actions`", "`belief`", "`alpha`", "`phase`"):
        assert name in message
    assert "`states`" not in message and "`model_file`" not in message


def test_a_foreign_hdf5_names_the_missing_group(tmp_path: Path) -> None:
    path = tmp_path / "other.hdf5"
    with h5py.File(path, "w") as f:
        f.create_dataset("images", data=np.zeros(3))
    with pytest.raises(DemoFileError, match=r"no `data` group \(top level holds images\)"):
        check_hdf5(path)


def test_missing_data_attributes_are_named(tmp_path: Path) -> None:
    path = _robosuite_only_file(tmp_path / "demo.hdf5")
    with h5py.File(path, "a") as f:
        del f["data"].attrs["env_info"]
    with pytest.raises(DemoFileError, match="`data` is missing attribute\\(s\\) `env_info`"):
        check_hdf5(path)


@pytest.mark.sim
def test_a_stream_of_the_wrong_length_is_named(
    sim_collection: tuple[Path, Any], tmp_path: Path
) -> None:
    directory, _ = sim_collection
    path = shutil.copy(directory / "demo.hdf5", tmp_path / "demo.hdf5")
    with h5py.File(path, "a") as f:
        del f["data/demo_2/alpha"]
        f["data/demo_2"].create_dataset("alpha", data=np.zeros(2))
    with pytest.raises(DemoFileError, match="data/demo_2: `alpha` has 2 rows but `actions` has"):
        check_hdf5(path)


@pytest.mark.sim
@pytest.mark.parametrize("keep", [0.5, 0.05], ids=["half", "header-only"])
def test_a_truncated_file_fails_clearly(
    sim_collection: tuple[Path, Any], tmp_path: Path, keep: float
) -> None:
    directory, _ = sim_collection
    data = (directory / "demo.hdf5").read_bytes()
    path = tmp_path / "demo.hdf5"
    path.write_bytes(data[: int(len(data) * keep)])
    with pytest.raises(DemoFileError, match=str(path)):
        check_hdf5(path)


def test_not_hdf5_and_missing_files(tmp_path: Path) -> None:
    text = tmp_path / "demo.hdf5"
    text.write_text("not hdf5")
    with pytest.raises(DemoFileError, match="not a readable HDF5 file"):
        check_hdf5(text)
    with pytest.raises(DemoFileError, match="no such file"):
        check_hdf5(tmp_path / "absent.hdf5")


def test_playback_cli_rejects_foreign_files(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from robosuite_sa.scripts.playback import main

    path = _robosuite_only_file(tmp_path / "demo.hdf5")
    assert main([str(path)]) == 2
    err = capsys.readouterr().err
    assert "robosuite-sa-playback: error:" in err and "`human_actions`" in err


def test_gather_and_resume_of_a_foreign_directory_fail(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from robosuite_sa.scripts.collect import main

    assert main(["gather", str(tmp_path / "absent")]) == 2
    assert "no such collection directory" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["--directory", str(tmp_path), "--resume", "--device", "sim"])
    assert "holds no collection session" in capsys.readouterr().err


def test_a_damaged_episode_file_is_named(tmp_path: Path) -> None:
    path = tmp_path / "ep_000001.hdf5"
    with h5py.File(path, "w") as f:
        f.attrs["env"] = "ReachCube"
    with pytest.raises(DemoFileError, match="missing env_info, group `episode`"):
        read_session_attrs(path)


def test_an_interrupted_atomic_write_leaves_nothing(tmp_path: Path) -> None:
    target = tmp_path / "demo.hdf5"

    def fail(f: Any) -> None:
        f.create_dataset("x", data=np.zeros(3))
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        atomic_write_hdf5(target, fail)
    assert list(tmp_path.iterdir()) == []


def test_episode_files_are_never_overwritten(tmp_path: Path) -> None:
    path = tmp_path / "ep_000001.hdf5"
    path.write_bytes(b"")
    with pytest.raises(DemoFileError, match="never overwritten"):
        write_episode(path, None, {})  # type: ignore[arg-type]


@pytest.mark.parametrize(
    ("names", "expected"),
    [(["demo_10", "demo_2", "demo_1"], ["demo_1", "demo_2", "demo_10"])],
)
def test_demos_sort_numerically(names: list[str], expected: list[str]) -> None:
    assert sorted(names, key=demo_sort_key) == expected
