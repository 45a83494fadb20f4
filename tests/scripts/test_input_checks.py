"""Outputs checked before any simulation; wrong kinds in env, profile and app inputs are named."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from robosuite_sa.devices import GamepadConfig, load_profile
from robosuite_sa.errors import InvalidConfig
from robosuite_sa.scripts import demo, playback

VALID_PROFILE = {
    "name": "my_pad",
    "axes": {"leftx": 0, "lefty": 1, "rightx": 3, "righty": 4},
    "buttons": {"a": 0, "b": 1, "x": 2, "y": 3, "back": 6, "start": 7},
}


@pytest.mark.parametrize(
    ("out", "message"),
    [("file", "is a file; give a directory"), ("file/sub", "cannot create it")],
    ids=["a-file", "under-a-file"],
)
def test_demo_out_is_checked_before_the_env_is_built(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], out: str, message: str
) -> None:
    (tmp_path / "file").write_text("")
    with pytest.raises(SystemExit) as exc:
        demo.parse_args(["--out", str(tmp_path / out)])
    assert exc.value.code == 2 and message in capsys.readouterr().err


def test_playback_video_path_is_checked_before_playback(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    with pytest.raises(SystemExit):
        playback.parse_args([str(tmp_path / "demo.hdf5"), "--video", str(tmp_path)])
    assert "is a directory; give a file name" in capsys.readouterr().err


def test_kitchen_jitter_of_the_wrong_kind_is_named() -> None:
    from robosuite_sa.envs import Seasoning

    for bad in ("0.01", None):
        with pytest.raises(InvalidConfig, match=r"`jitter` must be a finite number in the range"):
            Seasoning(robots="Panda", jitter=bad)


@pytest.mark.sim
def test_reach_cube_accepts_a_numpy_layout() -> None:
    from helpers import make_env

    env = make_env("ReachCube", layout=np.int64(1))
    try:
        assert env.layout == 1 and type(env.layout) is int
    finally:
        env.close()


def test_gamepad_config_accepts_numpy_sensitivities() -> None:
    assert GamepadConfig(pos_sensitivity=np.float32(2.0), deadzone=np.float64(0.1))


def test_a_profile_file_that_is_not_utf8_is_named(tmp_path: Path) -> None:
    path = tmp_path / "pad.json"
    path.write_bytes(b'{"name": "\xff\xfe"}')
    with pytest.raises(InvalidConfig, match=r"pad.json: not UTF-8 text \(byte 10\)"):
        load_profile(path)


@pytest.mark.parametrize("inverted", [[1, "leftx"], [["leftx"]], "leftx"], ids=str)
def test_inverted_axes_of_mixed_kinds_are_named(tmp_path: Path, inverted) -> None:
    path = tmp_path / "pad.json"
    path.write_text(json.dumps({**VALID_PROFILE, "inverted_axes": inverted}))
    with pytest.raises(InvalidConfig, match="`inverted_axes` must be a list of strings"):
        load_profile(path)


@pytest.mark.parametrize(("given", "number"), [("2", 2), ("demo_2", 2), ("demo_10", 10)])
def test_playback_demo_takes_a_number_or_the_group_name(tmp_path, given, number) -> None:
    assert playback.parse_args([str(tmp_path / "demo.hdf5"), "--demo", given]).demo == number


@pytest.mark.parametrize("given", ["demo_", "two", "demo_x"])
def test_playback_demo_refuses_other_names(tmp_path, given, capsys) -> None:
    with pytest.raises(SystemExit) as exit_info:
        playback.parse_args([str(tmp_path / "demo.hdf5"), "--demo", given])
    assert exit_info.value.code == 2
    assert "N or demo_N" in capsys.readouterr().err


@pytest.mark.parametrize("size", ["63", "2049"])
@pytest.mark.parametrize("app", ["demo", "playback", "collect"])
def test_every_app_refuses_a_frame_size_outside_64_to_2048(tmp_path, app, size, capsys) -> None:
    from robosuite_sa.scripts import collect

    parse = {
        "demo": lambda: demo.parse_args(["--size", size, "--out", str(tmp_path)]),
        "playback": lambda: playback.parse_args([str(tmp_path), "--size", size]),
        "collect": lambda: collect.parse_collect_args(
            ["--directory", str(tmp_path / "c"), "--device", "sim", "--size", size]
        ),
    }[app]
    with pytest.raises(SystemExit) as exit_info:
        parse()
    assert exit_info.value.code == 2
    assert f"--size must be in the range [64, 2048], got {size}" in capsys.readouterr().err
