"""Both exports on damaged inputs, bad output paths and a full disk (issue 22).

Every case goes through the command line (``robosuite-sa-collect export``) to the robomimic
file and to the LeRobot directory, and must end with a message naming the file and what is
wrong, the documented exit status, nothing written and no temporary file left. The full-disk
and read-only cases mount a small tmpfs (the tests run as root in CI).
"""

from __future__ import annotations

import json
import shutil
import subprocess
from collections.abc import Callable
from pathlib import Path
from typing import Any

import h5py
import numpy as np
import pytest

from robosuite_sa.errors import EXIT_NO_SPACE
from robosuite_sa.scripts.collect import main

pytestmark = pytest.mark.sim

#: The LeRobot export renders (its env has an offscreen context from the start).
KINDS = ("robomimic", pytest.param("lerobot", marks=pytest.mark.render))


def _replace(group: Any, name: str, data: Any) -> None:
    del group[name]
    group.create_dataset(name, data=data)


def _widen_states(f: Any) -> None:  # 64 columns into a 60-column env, say
    states = f["data/demo_2/states"][()]
    _replace(f["data/demo_2"], "states", np.concatenate([states, np.zeros((len(states), 4))], 1))


def _short_states(f: Any) -> None:
    _replace(f["data/demo_2"], "states", f["data/demo_2/states"][()][:, :-3])


def _inf_action(f: Any) -> None:
    actions = f["data/demo_2/actions"][()]
    actions[3, 1] = np.inf
    _replace(f["data/demo_2"], "actions", actions)


def _absurd_state(f: Any) -> None:  # finite, but no physics: an observation of 2.5e33 before
    states = f["data/demo_2/states"][()]
    states[5, 10] = 1e30
    _replace(f["data/demo_2"], "states", states)


def _nan_states(f: Any) -> None:
    _replace(f["data/demo_2"], "states", np.full(f["data/demo_2/states"].shape, np.nan))


def _alpha_2(f: Any) -> None:
    alpha = f["data/demo_2/alpha"][()]
    alpha[4] = 2.0
    _replace(f["data/demo_2"], "alpha", alpha)


def _integer_phase(f: Any) -> None:
    _replace(f["data/demo_2"], "phase", np.zeros(len(f["data/demo_2/phase"]), dtype=np.int64))


def _attr(where: str, name: str, value: str) -> Callable[[Any], None]:
    def edit(f: Any) -> None:
        f[where].attrs[name] = value

    return edit


def _env_info_of(env: str) -> Callable[[Any], None]:
    def edit(f: Any) -> None:
        info = json.loads(f["data"].attrs["env_info"])
        f["data"].attrs["env_info"] = json.dumps({**info, "env_name": env})

    return edit


def _both_env_names(env: str) -> Callable[[Any], None]:
    def edit(f: Any) -> None:
        _env_info_of(env)(f)
        args = json.loads(f["data"].attrs["env_args"])
        f["data"].attrs["env_args"] = json.dumps({**args, "env_name": env})
        f["data"].attrs["env"] = env

    return edit


#: (edit, what the message says); each names the file, and the demo where one is at fault.
DAMAGED = {
    "wide-states": (_widen_states, "data/demo_2: states of width"),
    "short-states": (_short_states, "data/demo_2: states of width"),
    "inf-action": (_inf_action, "data/demo_2: `actions` holds 1 NaN or infinite value(s)"),
    "absurd-state": (_absurd_state, "data/demo_2: `states` holds 1e+30 (step 5, column 10)"),
    "nan-states": (_nan_states, "data/demo_2: `states` holds"),
    "alpha-2": (_alpha_2, "data/demo_2: `alpha` holds values outside [0, 1]"),
    "integer-phase": (_integer_phase, "data/demo_2: `phase` must hold strings"),
    "model-not-xml": (
        _attr("data/demo_2", "model_file", "garbage"),
        "data/demo_2: attribute `model_file` is not MuJoCo XML",
    ),
    "model-bad-xml": (
        _attr("data/demo_2", "model_file", "<mujoco><worldbody><body>"),
        "data/demo_2: its `model_file` or `ep_meta` does not load",
    ),
    "ep-meta-garbage": (
        _attr("data/demo_2", "ep_meta", "{garbage"),
        "data/demo_2: attribute `ep_meta` is not JSON",
    ),
    "env-args-garbage": (
        _attr("data", "env_args", "{garbage"),
        "`data` attribute `env_args` is not JSON",
    ),
    "env-info-garbage": (
        _attr("data", "env_info", "[1, 2"),
        "`data` attribute `env_info` is not JSON",
    ),
    "env-info-of-another-env": (
        _env_info_of("Seasoning"),
        "`data` names different envs (`env` 'ReachCube', `env_args` 'ReachCube', "
        "`env_info` 'Seasoning')",
    ),
    "every-name-another-env": (
        _both_env_names("Seasoning"),
        "data/demo_1: its `model_file` or `ep_meta` does not load in the Seasoning env",
    ),
}


def _out(kind: str, directory: Path) -> Path:
    return directory / ("robomimic.hdf5" if kind == "robomimic" else "dataset")


def _leftovers(directory: Path) -> list[str]:
    return sorted(p.name for p in directory.iterdir())


@pytest.fixture
def damaged_copy(sim_collection: tuple[Path, Any], tmp_path: Path) -> Path:
    directory, _ = sim_collection
    return Path(shutil.copy(directory / "demo.hdf5", tmp_path / "demo.hdf5"))


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("case", list(DAMAGED))
def test_a_damaged_input_exits_2_naming_file_and_dataset_and_writes_nothing(
    damaged_copy: Path,
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    case: str,
    kind: str,
) -> None:
    edit, message = DAMAGED[case]
    with h5py.File(damaged_copy, "a") as f:
        edit(f)
    outdir = tmp_path / "out"
    outdir.mkdir()
    assert main(["export", str(damaged_copy), f"--{kind}", str(_out(kind, outdir))]) == 2
    err = capsys.readouterr().err
    assert err.startswith("robosuite-sa-collect export: error: ")
    assert f"{damaged_copy}" in err and message in err, err
    assert _leftovers(outdir) == []


def test_a_full_disk_says_no_space_left_and_leaves_nothing(
    sim_collection: tuple[Path, Any],
    mount_tmpfs: Callable[..., Path],
    capsys: pytest.CaptureFixture[str],
) -> None:
    """Before: a segmentation fault (rc 139) after 56 h5py tracebacks, and the .tmp file left.
    The LeRobot case is in test_lerobot_export.py (with the other tests that import lerobot:
    no test here does, as none of the LeRobot cases here gets that far)."""
    kind = "robomimic"
    directory, _ = sim_collection
    full = mount_tmpfs("full", "size=64k")
    code = main(["export", str(directory / "demo.hdf5"), f"--{kind}", str(_out(kind, full))])
    err = capsys.readouterr().err
    assert code == EXIT_NO_SPACE == 74, err
    assert f"robosuite-sa-collect export: error: no space left on {full}" in err
    assert "Traceback" not in err
    assert _leftovers(full) == []


@pytest.mark.parametrize("kind", KINDS)
def test_a_read_only_directory_is_refused_before_any_work(
    sim_collection: tuple[Path, Any],
    mount_tmpfs: Callable[..., Path],
    capsys: pytest.CaptureFixture[str],
    kind: str,
) -> None:
    """Before (robomimic): OSError after the whole export."""
    directory, _ = sim_collection
    read_only = mount_tmpfs("ro", "ro,size=64k")
    out = _out(kind, read_only)
    assert main(["export", str(directory / "demo.hdf5"), f"--{kind}", str(out)]) == 2
    err = capsys.readouterr().err
    assert f"--{kind} in {read_only} is not writable" in err, err
    assert _leftovers(read_only) == []


def _bad_outputs(tmp_path: Path, kind: str) -> dict[str, tuple[str, str]]:
    """(the output argument, what the message says) of each bad output path."""
    a_file = tmp_path / "a_file"
    a_file.write_text("x")
    full_dir = tmp_path / "full_dir"
    full_dir.mkdir()
    (full_dir / "something").write_text("x")
    cases = {
        "empty": ("", "an empty path"),
        "parent-is-a-file": (str(a_file / "out"), f"--{kind} in {a_file} is a file"),
    }
    if kind == "robomimic":
        cases["a-directory"] = (str(full_dir), f"--robomimic {full_dir} is a directory")
    else:
        cases["a-file"] = (str(a_file), f"--lerobot {a_file} is a file")
        cases["a-full-directory"] = (str(full_dir), f"--lerobot {full_dir} already holds files")
    return cases


@pytest.mark.parametrize("kind", KINDS)
def test_bad_output_paths_are_refused_before_any_work(
    sim_collection: tuple[Path, Any],
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    monkeypatch: pytest.MonkeyPatch,
    kind: str,
) -> None:
    """Before (robomimic): a directory gave IsADirectoryError after the whole export, and an
    empty path wrote into the working directory."""
    import robosuite_sa.collection.export as export
    import robosuite_sa.collection.lerobot_export as lerobot_export

    def no_env(*args: Any, **kwargs: Any) -> Any:
        raise AssertionError("an env was built before the output was checked")

    for module in (export, lerobot_export):
        monkeypatch.setattr(module, "make_env_from_env_args", no_env)
    monkeypatch.chdir(tmp_path)
    directory, _ = sim_collection
    for name, (out, message) in _bad_outputs(tmp_path, kind).items():
        before = _leftovers(tmp_path)
        with pytest.raises(SystemExit) if name == "empty" else _no_exit():
            code = main(["export", str(directory / "demo.hdf5"), f"--{kind}", out])
            assert code == 2, name
        err = capsys.readouterr().err
        assert message in err, (name, err)
        assert _leftovers(tmp_path) == before, name


class _no_exit:
    def __enter__(self) -> None:
        return None

    def __exit__(self, *exc: Any) -> bool:
        return False


def test_a_missing_parent_is_created_as_the_other_apps_do(
    sim_collection: tuple[Path, Any], tmp_path: Path
) -> None:
    """Before (robomimic): FileNotFoundError after the env was built. The LeRobot case is
    checked on the LeRobot export of test_lerobot_export.py (made into missing parents)."""
    directory, _ = sim_collection
    out = _out("robomimic", tmp_path / "new" / "deeper")
    assert main(["export", str(directory / "demo.hdf5"), "--robomimic", str(out)]) == 0
    assert out.exists() and _leftovers(out.parent) == [out.name]


def test_an_empty_demo_path_and_bad_options_exit_2(
    sim_collection: tuple[Path, Any], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    directory, _ = sim_collection
    demo = str(directory / "demo.hdf5")
    for argv, message in (
        (["", "--robomimic", str(tmp_path / "o.hdf5")], "an empty path"),
        ([demo, "--robomimic", str(tmp_path / "o.hdf5"), "--size", "96"], "are for --lerobot"),
        ([demo, "--lerobot", str(tmp_path / "d"), "--camera", "nope"], "unknown camera 'nope'"),
        ([demo, "--lerobot", str(tmp_path / "d"), "--size", "8"], "--size must be in the range"),
        ([demo, "--robomimic", "a.hdf5", "--lerobot", "d"], "not allowed with argument"),
    ):
        with pytest.raises(SystemExit) as exit_:
            main(["export", *argv])
        assert exit_.value.code == 2
        assert message in capsys.readouterr().err, argv
    with pytest.raises(SystemExit) as exit_:
        main(["export", demo, "--robomimic", str(tmp_path / "o.hdf5"), "--seed", "-1"])
    assert exit_.value.code == 2
    assert "--seed: the seed must be in the range [0, 2**63), got -1" in capsys.readouterr().err
    assert _leftovers(tmp_path) == []


def test_without_lerobot_the_export_says_how_to_install_it(
    sim_collection: tuple[Path, Any],
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    import sys

    for name in [m for m in sys.modules if m.split(".")[0] == "lerobot"]:
        monkeypatch.delitem(sys.modules, name)
    monkeypatch.setitem(sys.modules, "lerobot", None)  # `import lerobot` raises ImportError
    directory, _ = sim_collection
    out = tmp_path / "dataset"
    assert main(["export", str(directory / "demo.hdf5"), "--lerobot", str(out)]) == 2
    err = capsys.readouterr().err
    assert "the LeRobot export needs lerobot: pip install -e '.[lerobot]'" in err
    assert "requirements/lerobot-no-deps.txt" in err and _leftovers(tmp_path) == []


@pytest.mark.render
def test_sigterm_mid_export_exits_130_and_leaves_nothing(
    sim_collection: tuple[Path, Any], tmp_path: Path
) -> None:
    """SIGTERM, as Ctrl-C, while the LeRobot dataset is being written: no dataset and no
    temporary directory stay."""
    import signal
    import sys
    import time

    directory, _ = sim_collection
    command = [sys.executable, "-m", "robosuite_sa.scripts.collect", "export"]
    command += [str(directory / "demo.hdf5"), "--lerobot", str(tmp_path / "dataset")]
    proc = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    tmp = tmp_path / ".dataset.tmp"
    deadline = time.monotonic() + 300
    while not tmp.exists() and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.05)
    assert tmp.exists(), "the export never began writing"
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=300)
    assert proc.returncode == 130, err
    assert "robosuite-sa-collect export: interrupted; nothing was written" in err
    assert _leftovers(tmp_path) == []
