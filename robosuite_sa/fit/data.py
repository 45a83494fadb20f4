"""Reading recorded episodes for the fitting: one path for human and simulated data.

Whatever recorded them (``robosuite-sa-collect``, a session of ``robosuite-sa-session``, a
study run with ``robosuite-sa-study --record``), episodes are in the collection format
(:mod:`robosuite_sa.collection.schema`): a ``demo.hdf5`` holds ``data/demo_N`` groups, an
episode file holds one group ``episode``. :func:`find_episodes` finds them in what the command
line names:

- a file: every demo of a ``demo.hdf5``, or the episode of an episode file;
- a directory (a collection, a session, a recorded study): every ``.hdf5`` file under it. A
  ``demo.hdf5`` is assembled from episode files (each demo's ``episode`` attribute names its
  source): a demo whose source file is under the same directories is skipped as a copy, and
  counted so. In a session directory (``robosuite-sa-session --out``) the episodes the
  session's own report leaves out are skipped with their reason: practice trials, and
  attempts the researcher marked invalid.

:func:`read_episode` checks each demo with the collection's own check
(:func:`~robosuite_sa.collection.schema.check_demo`, as playback, gather and the exports do:
every stream present, one row per action, no NaN, the checksums, states that fit the model),
then restores every recorded state in the env rebuilt from the file
(:func:`~robosuite_sa.collection.demo_playback.make_playback_env`,
:func:`~robosuite_sa.collection.demo_playback.reset_to_model`) to read what the file does not hold:
the end effector, the goals and the approach targets the assistance inferred over. What the
operator saw is the collection's own definition too
(:func:`~robosuite_sa.collection.demo_playback.hud_at`: before step ``t`` the belief after step
``t - 1``).

Who the participant is: the ``participant`` attribute of the demo or of the episode file's
root (prefixed with the ``study`` attribute when there is one; ``--record`` writes both), else
a session's participant (``session/pNNN``, from its ``session.json``), else the directory named
on the command line (a collection directory is one person's), else the file's stem.

Bad input is an error naming the file, the demo and the dataset (:class:`FitDataError`); with
``skip_bad`` the episode is skipped instead, and every skipped episode is listed with its
reason (:class:`Skipped`), never dropped silently.
"""

from __future__ import annotations

import json
import logging
import math
from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from robosuite_sa.assist.config import INTERFACE_MODES, MODES
from robosuite_sa.errors import RobosuiteSAError

__all__ = [
    "EpisodeData",
    "EpisodeRef",
    "FitDataError",
    "ReadResult",
    "Skipped",
    "find_episodes",
    "read_episode",
    "read_episodes",
]

logger = logging.getLogger(__name__)

FloatArray = NDArray[np.float64]


class FitDataError(RobosuiteSAError, ValueError):
    """Recorded episodes that cannot be fitted: the message names the file, demo and dataset."""


@dataclass(frozen=True)
class EpisodeRef:
    """Where one recorded episode is.

    Attributes:
        path: the HDF5 file.
        group: the demo group in it (``data/demo_3``, or ``episode`` in an episode file).
        root: the directory or file named on the command line that led to it.
        participant: who operated, where the directory says (a session's participant).
    """

    path: Path
    group: str
    root: Path
    participant: str | None = None  # a session's participant, from its session.json

    @property
    def where(self) -> str:
        """``file: group``, as messages name it."""
        return f"{self.path}: {self.group}"


@dataclass(frozen=True)
class Skipped:
    """An episode left out, and why."""

    where: str
    reason: str


@dataclass
class EpisodeData:
    """One episode's per-step arrays, in the world frame (``T`` steps).

    Attributes:
        where: ``file: group``.
        participant: who operated (see the module docstring).
        task: the env's name.
        mode: the assistance mode.
        success: the recorded success.
        config: the episode's ``assist_config`` (JSON fields: ``k``, ``input_threshold``,
            ``yield_cos``, ``beta``, ...).
        control_freq: control steps per second.
        human: ``(T, 6)`` the operator's stick (translation and rotation), as recorded (the
            controller's frame), what :mod:`robosuite_sa.study.metrics` counts.
        gripper: ``(T,)`` the operator's gripper command (the action's last value).
        human_world: ``(T, 3)`` the operator's translation in the world frame, clipped to
            [-1, 1] per axis as the assistance reads it.
        robot_world: ``(T, 3)`` the robot's translation action, world frame.
        alpha: ``(T,)`` the arbitration weight.
        eef: ``(T, 3)`` the end effector before each step (m).
        phase: ``(T,)`` the task phase before each step.
        intended: ``(T,)`` the goal the task wanted.
        goal_names: ``(T, G)`` the goals of each step (``""`` padding).
        goals: ``(T, G, 3)`` where they are (the items, the places; NaN padding).
        targets: ``(T, G, 3)`` the approach to each, where the assistance inferred and steered.
        own: ``(T,)`` index of the intended goal among the step's goals (-1 if absent).
        shown_names: per step, the goals the interface showed before the step.
        shown_belief: per step, the belief it showed over them.
        belief_after: ``(T, G)`` the belief after each step (NaN padding).
        controller_frame: ``(3, 3)`` world-from-controller rotation of the actions.
        operator_params: the simulated participant's parameters, when the file says
            (``--record``); None for people.
        active: ``(T,)`` the steps in which the operator was at work (a robot log: from the
            first input to the arm's arrival; before it people sit and watch, after it the arm
            stands at the goal), or None: every step.
    """

    where: str
    participant: str
    task: str
    mode: str
    success: bool
    config: dict[str, Any]
    control_freq: float
    human: FloatArray
    gripper: FloatArray
    human_world: FloatArray
    robot_world: FloatArray
    alpha: FloatArray
    eef: FloatArray
    phase: NDArray[Any]
    intended: NDArray[Any]
    goal_names: NDArray[Any]
    goals: FloatArray
    targets: FloatArray
    own: NDArray[np.int64]
    shown_names: list[tuple[str, ...]]
    shown_belief: list[FloatArray]
    belief_after: FloatArray
    controller_frame: FloatArray = field(default_factory=lambda: np.eye(3))
    operator_params: dict[str, float] | None = None
    active: NDArray[np.bool_] | None = None

    @property
    def steps(self) -> int:
        """``T``."""
        return len(self.alpha)

    @property
    def shows_belief(self) -> bool:
        """Whether the interface showed the belief (``communication``, ``aligned``)."""
        return self.mode in INTERFACE_MODES

    def own_goals(self) -> FloatArray:
        """``(T, 3)`` where the operator's own goal is at each step (NaN where not known)."""
        pos = self.goals[np.arange(self.steps), np.maximum(self.own, 0)]
        pos[self.own < 0] = np.nan
        return pos

    def active_steps(self) -> NDArray[np.bool_]:
        """``(T,)`` :attr:`active`, or every step where it is None."""
        return np.ones(self.steps, dtype=bool) if self.active is None else self.active

    def shown_own(self) -> tuple[FloatArray, NDArray[np.bool_], FloatArray]:
        """Per step: the belief shown in the operator's own goal (NaN where the interface did
        not show that goal, e.g. the first step of a phase), whether the shown leader was it,
        and the shown leader's lead over it (0 when it leads)."""
        own = np.full(self.steps, np.nan)
        top = np.zeros(self.steps, dtype=bool)
        lead = np.full(self.steps, np.nan)
        for t, (names, b) in enumerate(zip(self.shown_names, self.shown_belief, strict=True)):
            goal = str(self.intended[t])
            if goal not in names or b.size == 0:
                continue
            i = names.index(goal)
            own[t] = b[i]
            top[t] = int(np.argmax(b)) == i
            lead[t] = float(b.max() - b[i])
        return own, top, lead


@dataclass
class ReadResult:
    """The episodes read, and those skipped with their reasons.

    Attributes:
        episodes: every episode, at its control rate (a robot log's resampled to 20 Hz).
        skipped: what was left out, and why.
        logs: the episodes of robot logs (:mod:`robosuite_sa.fit.logs`) at their own rate, in
            the order of their entries in ``episodes`` (for the behaviour metrics).
    """

    episodes: list[EpisodeData]
    skipped: list[Skipped]
    logs: list[Any] = field(default_factory=list)

    @property
    def participants(self) -> list[str]:
        """Every participant, in order of first appearance."""
        return list(dict.fromkeys(e.participant for e in self.episodes))


# ----------------------------------------------------------------------------- discovery


def _open(path: Path) -> Any:
    import h5py

    try:
        return h5py.File(path, "r")
    except OSError as exc:
        raise FitDataError(
            f"{path} is not a readable HDF5 file (corrupt or truncated): {exc}"
        ) from exc


def _groups_of(path: Path) -> tuple[list[str], dict[str, str]]:
    """The demo groups of one file and, per demo of a ``demo.hdf5``, its source episode file."""
    from robosuite_sa.collection.episode_file import EPISODE_GROUP
    from robosuite_sa.collection.schema import demo_sort_key

    with _open(path) as f:
        if "data" in f:
            demos = sorted((k for k in f["data"] if k.startswith("demo_")), key=demo_sort_key)
            if not demos:
                raise FitDataError(f"{path}: `data` holds no demo_N groups")
            sources = {
                f"data/{d}": str(f["data"][d].attrs["episode"])
                for d in demos
                if "episode" in f["data"][d].attrs
            }
            return [f"data/{d}" for d in demos], sources
        if EPISODE_GROUP in f:
            return [EPISODE_GROUP], {}
        top = ", ".join(sorted(f.keys())) or "nothing"
        raise FitDataError(
            f"{path} holds no recorded episode: neither a `data` group (demo.hdf5) nor an "
            f"`{EPISODE_GROUP}` group (an episode file); its top level holds {top}"
        )


def find_episodes(
    paths: Sequence[str | Path], *, skip_bad: bool = False
) -> tuple[list[EpisodeRef], list[Skipped]]:
    """Every recorded episode in ``paths`` (files or directories), and the copies skipped;
    with ``skip_bad``, also the files that cannot be opened (empty, truncated, not HDF5 or
    holding no episode), each skipped with its reason.

    Raises:
        FitDataError: for a path that does not exist, a directory with no ``.hdf5`` file under
            it, or a file that is not a demonstration or episode file.
    """
    if not paths:
        raise FitDataError("give at least one collection or session directory or .hdf5 file")
    refs: list[EpisodeRef] = []
    skipped: list[Skipped] = []
    for raw in paths:
        root = Path(raw)
        if root.is_dir():
            files = sorted(p for p in root.rglob("*.hdf5") if not p.name.startswith("."))
            if not files:
                raise FitDataError(
                    f"{root} holds no recorded episodes: no .hdf5 file under it (a collection "
                    "has demo.hdf5 or episodes/ep_*.hdf5; a recorded study has recorded/)"
                )
        elif root.is_file():
            files = [root]
        else:
            raise FitDataError(f"{root}: no such file or directory")
        found = {p.resolve() for p in files}
        session = _session_trials(root) if root.is_dir() else None
        for path in files:
            who = None
            if session is not None:
                who, skip = session.get(path.resolve(), (session[None][0], None))
                if skip is not None:
                    skipped.append(Skipped(f"{path}: episode", skip))
                    continue
            try:
                groups, sources = _groups_of(path)
            except FitDataError as exc:
                if not skip_bad:
                    raise
                logger.warning("skipping %s", exc)
                skipped.append(Skipped(str(path), str(exc)))
                continue
            for group in groups:
                source = sources.get(group)
                if source is not None:
                    copy = (path.parent / "episodes" / source).resolve()
                    if copy in found:
                        skipped.append(
                            Skipped(f"{path}: {group}", f"a copy of {copy}, taken on its own")
                        )
                        continue
                refs.append(EpisodeRef(path, group, root, who))
    seen: set[tuple[Path, str]] = set()
    unique = []
    for ref in refs:  # the same file named twice on the command line
        key = (ref.path.resolve(), ref.group)
        if key in seen:
            skipped.append(Skipped(ref.where, "named twice on the command line"))
            continue
        seen.add(key)
        unique.append(ref)
    return unique, skipped


def _session_trials(root: Path) -> dict[Any, tuple[str, str | None]] | None:
    """For a session directory (``robosuite-sa-session --out``): per episode file, its
    participant and why it is left out (None: it counts), by the session's own rule
    (:attr:`robosuite_sa.session.report.SessionData.counted`: no practice trial, no attempt
    the researcher marked invalid); key None holds the participant. None for any other
    directory."""
    from robosuite_sa.session.record import SESSION_KIND, read_run_file

    try:
        run = read_run_file(root)
    except Exception:  # not JSON or unreadable: not a session's run.json
        return None
    if not isinstance(run, dict) or run.get("kind") != SESSION_KIND:
        return None
    from robosuite_sa.session.report import read_session

    try:
        session = read_session(root)
    except RobosuiteSAError as exc:
        raise FitDataError(f"{root}: {exc}") from exc
    who = f"session/p{session.participant:03d}"
    out: dict[Any, tuple[str, str | None]] = {None: (who, None)}
    counted = {id(e) for e in session.counted}
    for e in session.entries:
        demo = e["row"].get("demo")
        if not demo:
            continue
        reason = None
        if e["row"].get("practice"):
            reason = "a practice trial (the session's episodes.jsonl)"
        elif id(e) not in counted:
            reason = "an attempt the researcher marked invalid (the session's invalid.jsonl)"
        out[(root / demo).resolve()] = (who, reason)
    return out


# ----------------------------------------------------------------------------- reading


class _EnvCache:
    """One playback env per ``env_info`` (building one costs about a second)."""

    def __init__(self) -> None:
        self._envs: dict[str, Any] = {}

    def get(self, attrs: dict[str, str], where: str) -> Any:
        from robosuite_sa.collection.demo_playback import make_playback_env
        from robosuite_sa.collection.schema import DemoFileError

        key = attrs.get("env_info", "")
        env = self._envs.get(key)
        if env is None:
            try:
                env = make_playback_env(attrs)
            except DemoFileError as exc:
                raise FitDataError(f"{where}: {exc}") from exc
            self._envs[key] = env
        return env

    def close(self) -> None:
        for env in self._envs.values():
            env.close()
        self._envs.clear()


def _text(value: Any) -> str:
    return value.decode() if isinstance(value, bytes) else str(value)


def _participant(ref: EpisodeRef, group_attrs: Any, root_attrs: Any) -> str:
    if ref.participant is not None:
        return ref.participant
    for attrs in (group_attrs, root_attrs):
        if "participant" in attrs:
            who = _text(attrs["participant"])
            study = _text(attrs["study"]) if "study" in attrs else ""
            if who.isdigit():
                who = f"p{int(who):03d}"
            return f"{study}/{who}" if study else who
    return ref.root.name if ref.root.is_dir() else ref.path.stem


def _controller_frame(env: Any) -> FloatArray:
    """World-from-controller rotation of the recorded actions (the wrapper's frame)."""
    robot = env.robots[0]
    arm = robot.arms[0]
    composite = robot.composite_controller
    ctrl = composite.part_controllers.get(arm)
    if ctrl is None or getattr(ctrl, "input_ref_frame", "base") != "base":
        return np.eye(3)
    return np.asarray(composite.get_controller_base_pose(controller_name=arm)[1], dtype=float)


def _check_mode(group: Any, where: str) -> str:
    mode = _text(group.attrs["mode"])
    if mode not in MODES:
        raise FitDataError(
            f"{where}: attribute `mode` is {mode!r}, not one of {', '.join(MODES)}; the fit "
            "reads each episode by the mode it was recorded in"
        )
    return mode


def _config(group: Any, where: str) -> dict[str, Any]:
    config = json.loads(_text(group.attrs["assist_config"]))
    for key in ("k", "input_threshold", "yield_cos"):
        if not isinstance(config.get(key), int | float) or isinstance(config.get(key), bool):
            raise FitDataError(
                f"{where}: attribute `assist_config` has no number `{key}`; the fit needs the "
                "assistance's k, input_threshold and yield_cos"
            )
    for key, lo, hi, closed in (
        ("k", 0.0, 1.0, False),
        ("input_threshold", 0.0, 1.0, True),
        ("yield_cos", -1.0, 1.0, True),
    ):
        value = float(config[key])
        ok = math.isfinite(value) and (lo <= value if closed else lo < value)
        ok = ok and (value < hi if key == "input_threshold" else value <= hi)
        if not ok:
            kind = "[" if closed else "("
            end = ")" if key == "input_threshold" else "]"
            raise FitDataError(
                f"{where}: attribute `assist_config` has `{key}` = {value!r}; it must be in "
                f"{kind}{lo:g}, {hi:g}{end} (AssistConfig's range)"
            )
    return config


def read_episode(ref: EpisodeRef, envs: _EnvCache | None = None) -> EpisodeData:
    """Read and check one episode, restoring its states for the end effector and the goals.

    Raises:
        FitDataError: naming the file, demo and dataset or attribute that is wrong.
    """
    from robosuite_sa.collection.schema import DemoFileError, check_demo

    own_cache = envs is None
    envs = envs if envs is not None else _EnvCache()
    try:
        with _open(ref.path) as f:
            if ref.group not in f:
                raise FitDataError(f"{ref.where}: no such group")
            group = f[ref.group]
            root_attrs = f["data"].attrs if ref.group.startswith("data/") else f.attrs
            try:
                check_demo(group, ref.where)  # what playback, gather and export check
            except DemoFileError as exc:
                raise FitDataError(str(exc)) from exc
            _check_mode(group, ref.where)  # before the env is built: a bad file fails at once
            _config(group, ref.where)
            attrs = {k: _text(v) for k, v in root_attrs.items() if k in ("env", "env_info")}
            if "env_info" not in attrs:
                raise FitDataError(f"{ref.where}: the file has no attribute `env_info`")
            return _read_group(ref, group, root_attrs, envs.get(attrs, ref.where))
    finally:
        if own_cache:
            envs.close()


class _LoadedGroup(dict):
    """A demo group read into memory (datasets as arrays, strings decoded, ``.attrs`` a dict),
    for the collection's per-step readers (``hud_at``), which index it step by step: h5py
    costs milliseconds per indexing, this microseconds."""

    def __init__(self, group: Any) -> None:
        super().__init__()
        for name, dataset in group.items():
            if dataset.dtype.kind in "SO":
                self[name] = np.asarray(dataset.asstr()[()], dtype=object)
            else:
                self[name] = np.asarray(dataset[()])
        self.attrs = {
            k: (_text(v) if isinstance(v, bytes | str) else v) for k, v in group.attrs.items()
        }


def _read_group(ref: EpisodeRef, h5_group: Any, root_attrs: Any, env: Any) -> EpisodeData:
    from robosuite_sa.collection.demo_playback import (
        hud_at,
        reset_to_model,
        set_state,
        waiting_flags,
    )

    where = ref.where
    group = _LoadedGroup(h5_group)
    mode = _check_mode(group, where)
    config = _config(group, where)
    states = np.asarray(group["states"][()], dtype=np.float64)
    human = np.asarray(group["human_actions"][()], dtype=np.float64)
    if human.shape[1] < 3:
        raise FitDataError(
            f"{where}: `human_actions` has {human.shape[1]} columns; the operator's "
            "translation needs the first 3"
        )
    try:
        reset_to_model(env, _text(group.attrs["model_file"]), group.attrs.get("ep_meta"))
    except Exception as exc:  # MuJoCo's and robosuite's errors on a model they cannot load
        raise FitDataError(
            f"{where}: `model_file` does not load in the env of `env_info`: "
            f"{type(exc).__name__}: {exc}"
        ) from exc
    size = len(env.sim.get_state().flatten())
    if states.shape[1] != size:
        raise FitDataError(f"{where}: `states` has {states.shape[1]} columns, the env's {size}")
    steps = len(states)
    names = group["goal_names"]
    width = names.shape[1]
    eef = np.zeros((steps, 3))
    goals = np.full((steps, width, 3), np.nan)
    targets = np.full((steps, width, 3), np.nan)
    own = np.full(steps, -1, dtype=np.int64)
    intended = group["intended_goal"]
    for t in range(steps):
        set_state(env, states[t])
        eef[t] = env.eef_pos()
        now, aim = env.goals(), env.assist_targets()
        step_names = [n for n in names[t] if n]
        if list(now.names) != step_names:
            raise FitDataError(
                f"{where}: `goal_names` at step {t} are {step_names}, but the restored state's "
                f"goals are {list(now.names)}: the states and the streams disagree"
            )
        goals[t, : len(now.names)] = now.positions
        targets[t, : len(aim.names)] = aim.positions
        if intended[t] in step_names:
            own[t] = step_names.index(intended[t])
    frame = _controller_frame(env)
    waiting = waiting_flags(group)
    shown_names, shown_belief = [], []
    for t in range(steps):
        hud = hud_at(group, t, waiting)
        shown_names.append(tuple(hud.goal_names))
        shown_belief.append(np.asarray(hud.belief, dtype=np.float64))
    params = None
    if "operator_params" in root_attrs:
        params = json.loads(_text(root_attrs["operator_params"]))
    translation = np.clip(human[:, :3], -1.0, 1.0)
    return EpisodeData(
        where=where,
        participant=_participant(ref, group.attrs, root_attrs),
        task=str(type(env).__name__),
        mode=mode,
        success=bool(group.attrs["success"]),
        config=config,
        control_freq=float(env.control_freq),
        human=np.pad(human[:, :6], ((0, 0), (0, max(0, 6 - human.shape[1])))),
        gripper=human[:, -1].copy(),
        human_world=translation @ frame.T,
        robot_world=np.asarray(group["robot_actions"][()], dtype=np.float64) @ frame.T,
        alpha=np.asarray(group["alpha"][()], dtype=np.float64),
        eef=eef,
        phase=group["phase"],
        intended=intended,
        goal_names=names,
        goals=goals,
        targets=targets,
        own=own,
        shown_names=shown_names,
        shown_belief=shown_belief,
        belief_after=np.asarray(group["belief"][()], dtype=np.float64),
        controller_frame=frame,
        operator_params=params,
    )


def _practice(ref: EpisodeRef) -> bool:
    """Whether a session marked the trial as practice (left out of the analysis)."""
    with _open(ref.path) as f:
        for attrs in (f[ref.group].attrs, f.attrs):
            if "practice" in attrs:
                return bool(attrs["practice"]) and _text(attrs["practice"]).lower() not in (
                    "false",
                    "0",
                )
    return False


def read_episodes(
    paths: Sequence[str | Path], *, skip_bad: bool = False, progress: bool = False
) -> ReadResult:
    """Find and read every episode in ``paths`` (see the module docstring).

    Args:
        paths: collection, session or recorded-study directories, demo or episode files.
        skip_bad: skip an episode that cannot be read (listed in ``skipped`` with the
            error) instead of raising.
        progress: a tqdm bar over the episodes.

    A directory holding an ``episodes.json`` is a robot log directory
    (:mod:`robosuite_sa.fit.logs`): its episodes carry no MuJoCo state and are read from their
    CSVs, resampled to the model's control rate.

    Raises:
        FitDataError: for bad input (unless ``skip_bad``), and when no episode is left.
    """
    from robosuite_sa.fit.logs import is_log_directory, read_log_directory

    logs = [p for p in paths if Path(p).is_dir() and is_log_directory(p)]
    episodes: list[EpisodeData] = []
    skipped: list[Skipped] = []
    raw_logs = []
    for path in logs:
        found, bad = read_log_directory(path, skip_bad=skip_bad)
        skipped += [Skipped(where, reason) for where, reason in bad]
        raw_logs += found
        episodes += [log.to_episode() for log in found]
    rest = [p for p in paths if p not in logs]
    refs, copies = find_episodes(rest, skip_bad=skip_bad) if rest else ([], [])
    skipped += copies
    envs = _EnvCache()
    try:
        for ref in _bar(refs, progress):
            if _practice(ref):
                skipped.append(Skipped(ref.where, "a practice trial"))
                continue
            try:
                episodes.append(read_episode(ref, envs))
            except FitDataError as exc:
                if not skip_bad:
                    raise
                logger.warning("skipping %s", exc)
                skipped.append(Skipped(ref.where, str(exc)))
    finally:
        envs.close()
    if not episodes:
        reasons = "; ".join(f"{s.where}: {s.reason}" for s in skipped) or "none found"
        raise FitDataError(f"no episode to fit in {', '.join(map(str, paths))} ({reasons})")
    return ReadResult(episodes, skipped, raw_logs)


def _bar(items: Iterable[EpisodeRef], progress: bool) -> Iterator[EpisodeRef]:
    items = list(items)
    if not progress or not items:
        yield from items
        return
    from tqdm import tqdm

    yield from tqdm(list(items), desc="read", unit="ep")
