"""Export ``demo.hdf5`` as a LeRobot dataset, through lerobot's own dataset API.

Every demo becomes one episode of a LeRobot dataset (format v3.0), written by
``LeRobotDataset.create``, ``add_frame`` and ``save_episode`` (the ``[lerobot]`` extra), at the
collection's control rate (20 frames per second). Each frame is one recorded step ``t``:

================================  ==========================================================
``observation.state``             robosuite's ``robot0_proprio-state`` then ``object-state``
                                  (goal positions, phase index, object positions), every
                                  element named in the features (``robot0_eef_pos.x``,
                                  ``object_pos.salt.z``, ...), at ``states[t]``
``observation.images.<camera>``   the camera's view of ``states[t]`` (a video, AV1)
``action``                        the executed, blended action of step ``t``
``human_action``, ``robot_action`` the operator's action and the robot's translation action
``alpha``                         the arbitration weight of step ``t``
``belief``                        the belief after step ``t``, one element per goal named in
                                  the features (every goal of the dataset; 0 for a goal that
                                  is not a candidate in that step's phase)
``phase``, ``intended_goal``      the task's phase and intended goal before step ``t``
``next.reward``, ``next.done``    the recorded reward and done of step ``t``
``task``                          the task as a sentence ("bring the salt to the plate and
                                  put it back")
================================  ==========================================================

Load it with ``LeRobotDataset(repo_id, root=OUT_DIR)`` (any ``repo_id``: the files are local).
The dataset is written whole into a temporary directory beside ``OUT_DIR`` and renamed into
place at the end: an interrupted or failed export leaves no ``OUT_DIR`` and no temporary one.
The source is checked as for the robomimic export before any frame is rendered, and before
lerobot is imported.
"""

from __future__ import annotations

import contextlib
import errno
import json
import logging
import os
import shutil
import sys
import warnings
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import h5py
import numpy as np

from robosuite_sa.collection.demo_playback import reset_to_model, set_state
from robosuite_sa.collection.export import (
    DemoSource,
    _check_parent,
    _check_path_text,
    check_demos_fit,
    make_env_from_env_args,
    open_source,
)
from robosuite_sa.collection.schema import DemoFileError, demo_sort_key
from robosuite_sa.envs.observables import OBJECT_MODALITY, state_names
from robosuite_sa.errors import InvalidConfig, RobosuiteSAError, disk_full, is_no_space

__all__ = [
    "ACTION_NAMES",
    "DEFAULT_CAMERA",
    "DEFAULT_SIZE",
    "LeRobotExportResult",
    "MissingLeRobot",
    "check_output_dataset",
    "export_lerobot",
    "load_lerobot_dataset_class",
    "task_sentence",
]

logger = logging.getLogger(__name__)

DEFAULT_CAMERA = "operatorview"
"""The camera rendered unless another is asked for: the tasks' operator view."""
DEFAULT_SIZE = 128
"""The frames' width and height unless another is asked for, pixels."""
SIZE_RANGE = (64, 2048)
"""Allowed frame sides, pixels (the apps' ``--size`` range)."""
ACTION_NAMES = ("x", "y", "z", "ax", "ay", "az", "gripper")
"""The elements of a 7-value OSC_POSE delta action: translation (base frame), axis-angle
rotation, gripper (-1 open, +1 close)."""
INSTALL_HINT = (
    "pip install -e '.[lerobot]' && pip install --no-deps -r requirements/lerobot-no-deps.txt"
)
"""How to install what the LeRobot export needs (README, Demonstrations)."""


class MissingLeRobot(RobosuiteSAError, ImportError):
    """lerobot (the ``[lerobot]`` extra) is not installed."""


@dataclass(frozen=True)
class LeRobotExportResult:
    """What a LeRobot export wrote."""

    root: Path
    repo_id: str
    episodes: int
    frames: int
    camera: str
    size: int


def load_lerobot_dataset_class() -> type:
    """lerobot's ``LeRobotDataset``.

    lerobot's dataset module imports torchvision, whose PyPI builds are made against CUDA
    builds of torch: beside a CPU build its compiled operators do not load, and two of its
    fake-kernel registrations (``nms``, ``qnms``) then fail the import. Those two operators'
    schemas are declared (without kernels: nothing here calls them) so the import succeeds;
    with a matching torchvision nothing is declared.

    Raises:
        MissingLeRobot: if lerobot or torch is not installed, saying how to install them.
    """
    try:
        import torch
    except ImportError as exc:
        raise MissingLeRobot(f"the LeRobot export needs torch and lerobot: {INSTALL_HINT}") from exc
    with warnings.catch_warnings():
        # its image codecs (image.so) do not load either; lerobot writes images with PIL
        warnings.filterwarnings("ignore", message="Failed to load image Python extension")
        try:
            import torchvision
        except RuntimeError as exc:
            if "torchvision::" not in str(exc):
                raise
            for name in [m for m in sys.modules if m.split(".")[0] == "torchvision"]:
                del sys.modules[name]  # the half-imported package
            _declare_torchvision_ops(torch)
            import torchvision  # noqa: F401
        except ImportError as exc:
            raise MissingLeRobot(f"the LeRobot export needs torchvision: {INSTALL_HINT}") from exc
    try:
        from lerobot.datasets.lerobot_dataset import LeRobotDataset
    except ImportError as exc:
        raise MissingLeRobot(f"the LeRobot export needs lerobot: {INSTALL_HINT}") from exc
    return LeRobotDataset


_TORCHVISION_LIBRARY: Any = None  # kept alive: the declarations last as long as it does


def _declare_torchvision_ops(torch: Any) -> None:
    """Declare torchvision's ``nms`` and ``qnms`` schemas (as its C++ code does)."""
    global _TORCHVISION_LIBRARY
    if _TORCHVISION_LIBRARY is not None:
        return
    library = torch.library.Library("torchvision", "DEF")
    library.define("nms(Tensor dets, Tensor scores, float iou_threshold) -> Tensor")
    library.define("qnms(Tensor dets, Tensor scores, float iou_threshold) -> Tensor")
    _TORCHVISION_LIBRARY = library
    logger.debug("declared torchvision::nms and qnms for a torchvision without its operators")


def task_sentence(env: Any) -> str:
    """The task of ``env``'s current episode as a sentence.

    A kitchen task names its item and place (``"bring the salt to the plate and put it back"``,
    ``"put the fork left of the plate"``); the reach task names its cube.
    """
    target = getattr(env, "target", None)
    places = getattr(env, "CARRY_PLACE", None)
    if target and places and target in places:
        place = str(places[target])
        side = {"plate_left": "left of the plate", "plate_right": "right of the plate"}
        if place in side:
            return f"put the {target} {side[place]}"
        sentence = f"bring the {target} to the {place}"
        return sentence + (" and put it back" if getattr(env, "RETURNS", False) else "")
    return f"reach the {env.intended_goal} cube"


def check_output_dataset(out: str | Path, flag: str = "--lerobot") -> Path:
    """``out`` as the directory a LeRobot export creates, checked before any work starts: a
    new path (or an empty directory) in an existing, writable directory.

    Raises:
        InvalidConfig: for an empty path, a file, a directory that holds something, or a
            missing or unwritable parent; the message names ``flag``.
    """
    out = _check_path_text(out, flag)
    if out.exists():
        if not out.is_dir():
            raise InvalidConfig(f"{flag} {out} is a file; give a new directory")
        if any(out.iterdir()):
            raise InvalidConfig(
                f"{flag} {out} already holds files; give a new (or empty) directory"
            )
    _check_parent(out, flag)
    return out


def _check_frame_args(env: Any, camera: str, size: int) -> None:
    cameras = tuple(env.sim.model.camera_names)
    if camera not in cameras:
        raise InvalidConfig(f"unknown camera {camera!r}; allowed: {', '.join(cameras)}")
    lo, hi = SIZE_RANGE
    if isinstance(size, bool) or not isinstance(size, int) or not lo <= size <= hi:
        raise InvalidConfig(f"the frame size must be an integer in [{lo}, {hi}], got {size!r}")


@dataclass
class _Plan:
    """What every frame needs: the env, the feature layout, the dataset's goal names."""

    env: Any
    features: dict[str, dict[str, Any]]
    goals: tuple[str, ...]
    camera: str
    size: int


def _text(value: Any) -> str:
    return value.decode() if isinstance(value, bytes) else str(value)


def _goal_names(path: Path, demos: tuple[str, ...]) -> tuple[str, ...]:
    """Every goal name of the demos, in order of first appearance."""
    seen: dict[str, None] = {}
    with h5py.File(path, "r") as f:
        for name in demos:
            for row in f["data"][name]["goal_names"][()]:
                for goal in row:
                    text = _text(goal)
                    if text:
                        seen.setdefault(text, None)
    return tuple(seen)


def _features(env: Any, camera: str, size: int, goals: tuple[str, ...]) -> dict[str, Any]:
    """lerobot's feature dict of the export (see the module docstring)."""
    raw = env._get_observations(force_update=True)
    proprio = f"{env.robots[0].robot_model.naming_prefix}proprio"
    names = state_names(env, raw, (proprio, OBJECT_MODALITY))
    action = list(ACTION_NAMES) if env.action_dim == len(ACTION_NAMES) else None
    vector = "float32"
    return {
        "observation.state": {"dtype": vector, "shape": (len(names),), "names": names},
        f"observation.images.{camera}": {
            "dtype": "video",
            "shape": (size, size, 3),
            "names": ["height", "width", "channels"],
        },
        "action": {"dtype": vector, "shape": (env.action_dim,), "names": action},
        "human_action": {"dtype": vector, "shape": (env.action_dim,), "names": action},
        "robot_action": {"dtype": vector, "shape": (3,), "names": ["x", "y", "z"]},
        "alpha": {"dtype": vector, "shape": (1,), "names": ["alpha"]},
        "belief": {"dtype": vector, "shape": (len(goals),), "names": list(goals)},
        "phase": {"dtype": "string", "shape": (1,), "names": None},
        "intended_goal": {"dtype": "string", "shape": (1,), "names": None},
        "next.reward": {"dtype": vector, "shape": (1,), "names": None},
        "next.done": {"dtype": "bool", "shape": (1,), "names": None},
    }


def observation_state(env: Any) -> np.ndarray:
    """``observation.state`` of the current (forwarded) simulation state: robosuite's
    proprio concatenation of the first robot, then ``object-state``."""
    raw = env._get_observations(force_update=True)
    proprio = f"{env.robots[0].robot_model.naming_prefix}proprio-state"
    return np.concatenate([raw[proprio], raw["object-state"]]).astype(np.float32)


def _belief_by_name(names: np.ndarray, belief: np.ndarray, goals: tuple[str, ...]) -> np.ndarray:
    """One step's belief (over that step's goals) scattered onto the dataset's goals."""
    out = np.zeros(len(goals), dtype=np.float32)
    index = {g: i for i, g in enumerate(goals)}
    for name, value in zip(names, belief, strict=True):
        text = _text(name)
        if text:
            out[index[text]] = value
    return out


def _frames(plan: _Plan, group: Any, where: str) -> Iterator[dict[str, Any]]:
    """The frames of one demo, in order (see the module docstring)."""
    from robosuite_sa.render import EnvCamera

    env = plan.env
    reset_to_model(env, group.attrs["model_file"], group.attrs.get("ep_meta"))
    task = task_sentence(env)
    camera = EnvCamera(env)
    data = {k: group[k][()] for k in ("states", "actions", "human_actions", "robot_actions")}
    alpha, belief = group["alpha"][()], group["belief"][()]
    goal_names, phase = group["goal_names"][()], group["phase"][()]
    intended = group["intended_goal"][()]
    rewards, dones = group["rewards"][()], group["dones"][()]
    for t in range(len(data["actions"])):
        set_state(env, data["states"][t])
        state = observation_state(env)
        if not np.isfinite(state).all():
            raise DemoFileError(
                f"{where}: the recorded state of step {t} gives a non-finite observation; "
                "the demo is damaged"
            )
        yield {
            "observation.state": state,
            f"observation.images.{plan.camera}": camera.frame(plan.camera, plan.size, plan.size),
            "action": data["actions"][t].astype(np.float32),
            "human_action": data["human_actions"][t].astype(np.float32),
            "robot_action": data["robot_actions"][t].astype(np.float32),
            "alpha": np.array([alpha[t]], dtype=np.float32),
            "belief": _belief_by_name(goal_names[t], belief[t], plan.goals),
            "phase": _text(phase[t]),
            "intended_goal": _text(intended[t]),
            "next.reward": np.array([rewards[t]], dtype=np.float32),
            "next.done": np.array([bool(dones[t])]),
            "task": task,
        }


@contextlib.contextmanager
def _quiet_writers() -> Iterator[None]:
    """While lerobot writes: no progress bars from Hugging Face's datasets, and FFmpeg's own
    messages from warnings up (lerobot restores FFmpeg's default logging, which prints every
    mp4's "moving the moov atom" at INFO)."""
    import av.logging
    from datasets.utils.logging import disable_progress_bar, enable_progress_bar

    level = av.logging.get_level()
    disable_progress_bar()
    av.logging.set_level(av.logging.WARNING)
    try:
        yield
    finally:
        av.logging.set_level(level)
        enable_progress_bar()


def export_lerobot(
    source: str | Path,
    out: str | Path,
    *,
    camera: str = DEFAULT_CAMERA,
    size: int = DEFAULT_SIZE,
    repo_id: str | None = None,
) -> LeRobotExportResult:
    """Write the LeRobot dataset of ``source`` (a ``demo.hdf5``) into the new directory ``out``.

    Args:
        source: the collected file.
        out: the dataset's root, created by the export (a new path or an empty directory).
        camera: the camera rendered into ``observation.images.<camera>``.
        size: the frames' width and height, pixels, in [64, 2048].
        repo_id: the dataset's name in its metadata; None: ``robosuite-sa/<out's name>``.

    Raises:
        DemoFileError: for a source that is not a demo file of this package, or a demo that
            is damaged or does not fit its env (nothing is written then).
        InvalidConfig: for a bad ``out``, ``camera`` or ``size``.
        MissingLeRobot: without the ``[lerobot]`` extra.
        DiskFull: if the disk filled while writing (nothing is left behind).
    """
    source = _check_path_text(source, "the demo file")
    out = check_output_dataset(out)
    src = open_source(source)
    repo_id = repo_id or f"robosuite-sa/{out.resolve().name}"
    # No render context yet: the checks reset the env to every demo's model, and each reset
    # would make one; the frames' resets (to each demo's model) make them.
    env = make_env_from_env_args(src.env_args, offscreen=False)
    tmp = out.parent / f".{out.name}.tmp"
    try:
        check_demos_fit(env, src)
        _check_frame_args(env, camera, size)
        goals = _goal_names(src.path, src.demos)
        plan = _Plan(env, _features(env, camera, size, goals), goals, camera, size)
        env.has_offscreen_renderer = True  # the next reset (a demo's frames') makes a context
        # lerobot (torch with it, about 5 s to import) once the source is known to fit
        dataset_class = load_lerobot_dataset_class()
        shutil.rmtree(tmp, ignore_errors=True)  # what an earlier, killed export left
        frames = _write(dataset_class, plan, src, tmp, repo_id)
        if out.exists():
            out.rmdir()  # empty (checked): the rename needs it gone
        os.replace(tmp, out)
    except BaseException as exc:
        shutil.rmtree(tmp, ignore_errors=True)
        if isinstance(exc, Exception) and is_no_space(exc):
            raise disk_full(out.parent, f"{out} not written (from {source})") from None
        raise
    finally:
        env.close()
    logger.info("exported %d episodes (%d frames) to %s", len(src.demos), frames, out)
    return LeRobotExportResult(out, repo_id, len(src.demos), frames, camera, size)


def _check_frame_written(dataset: Any, image_key: str, root: Path) -> None:
    """lerobot's ``add_frame`` saved the frame's image, where its episode buffer says.

    lerobot prints a failed image write and goes on (a full disk then shows only as a missing
    file when the episode is encoded): make it an error here, a full disk ``ENOSPC``.
    """
    path = Path(dataset.episode_buffer[image_key][-1])
    if path.is_file():
        return
    stat = os.statvfs(root)
    if stat.f_bavail * stat.f_frsize < _FULL_BELOW:
        raise OSError(errno.ENOSPC, "No space left on device", str(path))
    raise OSError(errno.EIO, "lerobot could not write the frame's image", str(path))


_FULL_BELOW = 1 << 20
"""Free bytes below which a failed write is taken for a full disk."""


def _write(dataset_class: type, plan: _Plan, src: DemoSource, root: Path, repo_id: str) -> int:
    """Every demo as an episode of a new dataset at ``root``; the number of frames."""
    # SVT-AV1 (lerobot's encoder) prints its configuration to stderr for every episode;
    # errors only, unless the caller asked for more.
    os.environ.setdefault("SVT_LOG", "1")
    fps = int(src.env_args["env_kwargs"].get("control_freq", 20))
    robot = src.env_args["env_kwargs"].get("robots", ["robot"])
    dataset = dataset_class.create(
        repo_id,
        fps=fps,
        features=plan.features,
        root=root,
        robot_type=str(robot[0] if isinstance(robot, list) else robot),
        use_videos=True,
    )
    frames = 0
    image_key = f"observation.images.{plan.camera}"
    try:
        with _quiet_writers(), h5py.File(src.path, "r") as f:
            for name in sorted(src.demos, key=demo_sort_key):
                where = f"{src.path}: data/{name}"
                for frame in _frames(plan, f["data"][name], where):
                    dataset.add_frame(frame)
                    _check_frame_written(dataset, image_key, root)
                    frames += 1
                dataset.save_episode()
    finally:
        dataset.finalize()  # closes its parquet writers, also after an error
    (root / "meta" / "robosuite_sa.json").write_text(
        json.dumps({"source": str(src.path), "env_args": src.env_args}, indent=1)
    )
    return frames
