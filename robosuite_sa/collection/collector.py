"""Collect demonstrations under shared autonomy: the session, the episode loop, the sources.

The stack, from the outside in::

    SharedAutonomyWrapper            blends the operator's action with the robot's
      RecordingWrapper               robosuite's DataCollectionWrapper: XML-reloaded resets,
                                     the executed (blended) actions and the states
        robosuite env (Seasoning, ...)

One collection directory holds one session::

    DIR/collection.json              the settings (env, env_info, mode, keep policy, ...)
    DIR/episodes/ep_000001.hdf5      one durable file per finished episode
    DIR/demo.hdf5                    assembled from the episode files (gather)

Every finished episode is written durably before the next one starts; ``demo.hdf5`` is
assembled when the session ends (normally, on Ctrl-C or on an error) and can be rebuilt from
the episode files at any time (:func:`~robosuite_sa.collection.gather.gather`).
"""

from __future__ import annotations

import json
import logging
import os
import time
from collections.abc import Callable, Iterator
from dataclasses import asdict, dataclass, field, fields
from pathlib import Path
from typing import Any, Literal, Protocol

import numpy as np
from numpy.typing import NDArray

from robosuite_sa.checks import has_display, is_number
from robosuite_sa.collection.episode import (
    EPISODE_GROUP,
    Episode,
    EpisodeBuffer,
    episode_path,
    interrupts_deferred,
    list_episode_files,
    write_episode,
)
from robosuite_sa.collection.gather import GatherResult, Keep, check_keep, gather
from robosuite_sa.collection.layout import DEMO_FILE, EPISODES_DIR, DemoFileError
from robosuite_sa.errors import InvalidConfig
from robosuite_sa.locking import DirectoryLock, DirectoryLocked

__all__ = [
    "DEVICES",
    "MANIFEST",
    "ActionSource",
    "CollectionReport",
    "CollectionSettings",
    "Collector",
    "EpisodeOutcome",
    "GamepadSource",
    "SimSource",
    "build_env",
    "env_make_kwargs",
    "keyboard_source",
    "load_settings",
    "lock_collection",
    "make_sim_operator",
]

logger = logging.getLogger(__name__)

MANIFEST = "collection.json"
"""The session's settings file in the collection directory."""
DEVICES: tuple[str, ...] = ("gamepad", "keyboard", "sim")
"""Where the operator's actions come from; stored as each demo's ``operator`` attribute."""
EndReason = Literal["save", "discard", "quit"]


@dataclass(frozen=True, kw_only=True)
class CollectionSettings:
    """What a collection session records; stored in ``DIR/collection.json``.

    The fields above ``device`` decide the env and the assistance: a resumed session must keep
    them. The others may change between runs of the same session.
    """

    task: str = "Seasoning"
    """robosuite env name of the task (Seasoning, Drink, Utensil, ReachCube)."""
    mode: str = "aligned"
    """Assistance mode: teleop, learning, communication or aligned."""
    robots: tuple[str, ...] = ("Panda",)
    """robosuite robot names (one single-arm robot)."""
    controller: str | None = None
    """robosuite composite controller name or JSON file; None: the robot's default."""
    preset: str = "paper"
    """AssistConfig preset: paper or reference."""
    device: str = "sim"
    """gamepad, keyboard or sim (simulated operator)."""
    keep: str = "success"
    """Episodes that go into demo.hdf5: success (robosuite's rule) or all."""
    seed: int = 0
    """Base seed: attempt k of the session resets the env's rng with seed + k."""
    horizon: int | None = None
    """Control steps at most per episode; None: the env's horizon with sim, unlimited else."""
    success_hold: int = 10
    """Steps recorded after the task first succeeds (robosuite's 10), then the episode ends.
    Unlike robosuite's loop the count does not restart if success lapses (ReachCube's reach
    is a moment; the simulated operator rises off the cube once it succeeded)."""
    max_fr: float | None = None
    """Pace the loop to this many steps per second; None: the control rate with a person,
    as fast as possible with sim."""
    pos_sensitivity: float = 1.0
    """Scale of the device's translation command."""
    rot_sensitivity: float = 1.0
    """Scale of the device's rotation command."""
    camera: str = "operatorview"
    """Camera shown in the window (``operatorview``: every item distinct, clear of the HUD)."""
    size: int = 512
    """Window width and height in pixels."""
    window: bool = True
    """Show a window with the camera and the HUD (gamepad and keyboard, if a display exists)."""

    ENV_FIELDS = ("task", "mode", "robots", "controller", "preset")

    def __post_init__(self) -> None:
        if self.device not in DEVICES:
            raise InvalidConfig(f"unknown device {self.device!r}; allowed: {', '.join(DEVICES)}")
        check_keep(self.keep)
        if self.horizon is not None and self.horizon < 1:
            raise InvalidConfig(f"`horizon` must be at least 1, got {self.horizon}")
        if self.success_hold < 0:
            raise InvalidConfig(f"`success_hold` must be >= 0, got {self.success_hold}")
        if self.max_fr is not None and not (is_number(self.max_fr) and 0 < self.max_fr < 1e6):
            raise InvalidConfig(
                f"`max_fr` must be a positive number of steps/s, got {self.max_fr!r}"
            )
        for name in ("pos_sensitivity", "rot_sensitivity"):
            value = getattr(self, name)
            if not (is_number(value) and 0 < value <= 10):
                raise InvalidConfig(f"`{name}` must be in the range (0, 10], got {value!r}")
        if not (isinstance(self.seed, int) and not isinstance(self.seed, bool) and self.seed >= 0):
            raise InvalidConfig(f"`seed` must be an integer >= 0, got {self.seed!r}")
        object.__setattr__(self, "robots", tuple(self.robots))

    def to_dict(self) -> dict[str, Any]:
        """JSON-serialisable fields."""
        out = asdict(self)
        out["robots"] = list(self.robots)
        return out

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> CollectionSettings:
        """Inverse of :meth:`to_dict`, ignoring unknown keys of newer versions.

        Raises:
            InvalidConfig: if ``data`` is not a mapping or a value is of the wrong kind.
        """
        if not isinstance(data, dict):
            raise InvalidConfig(f"the settings must be a JSON object, got {data!r}")
        names = {f.name for f in fields(cls)}
        try:
            return cls(**{k: v for k, v in data.items() if k in names})
        except TypeError as exc:  # e.g. a number where the robots' list belongs
            raise InvalidConfig(f"the settings hold a value of the wrong kind: {exc}") from exc


@dataclass(frozen=True)
class EpisodeOutcome:
    """How an episode ended."""

    reason: EndReason
    """save: finished (success hold, horizon, or the operator's "stop and save"); discard:
    the operator reset; quit: the operator ended the session (episode discarded)."""
    steps: int
    success: bool
    path: Path | None = None
    """The episode file, when saved."""


@dataclass
class CollectionReport:
    """What a :meth:`Collector.run` did."""

    saved: list[Path] = field(default_factory=list)
    kept: int = 0
    attempts: int = 0
    successes: int = 0
    durable_s: list[float] = field(default_factory=list)
    """Seconds to make each saved episode durable."""
    gathered: GatherResult | None = None
    interrupted: bool = False


class ActionSource(Protocol):
    """Where the operator's actions come from."""

    operator: str
    """``gamepad``, ``keyboard`` or ``sim`` (the demo's ``operator`` attribute)."""

    def start(self) -> None:
        """Start an episode (after the env's reset)."""

    def action(self, hud: Any) -> NDArray[np.float64] | None:
        """The operator's env action now (``hud``: what the interface shows, or None), or None
        when the operator ends the episode; :meth:`end_reason` then says how."""

    def end_reason(self) -> EndReason:
        """After :meth:`action` returned None: save, discard or quit."""


def make_sim_operator(env: Any, *, seed: int = 0, assisted: bool = True) -> Any:
    """The simulated operator of ``--device sim`` for the (unwrapped) env.

    A :class:`~robosuite_sa.operators.SimulatedOperator` with the default (median) participant
    parameters and its noise seeded by ``seed``; ``assisted`` is False in `teleop`.
    """
    import numpy as np

    from robosuite_sa.operators import SimulatedOperator

    return SimulatedOperator(env, rng=np.random.default_rng(seed), assisted=assisted)


class SimSource:
    """A simulated operator as an :class:`ActionSource`; it never ends an episode itself."""

    operator = "sim"

    def __init__(self, sim_operator: Any) -> None:
        self.sim_operator = sim_operator

    def start(self) -> None:
        self.sim_operator.reset()

    def action(self, hud: Any) -> NDArray[np.float64] | None:
        return np.asarray(self.sim_operator.act(hud), dtype=np.float64)

    def end_reason(self) -> EndReason:
        return "save"


class GamepadSource:
    """A :class:`~robosuite_sa.devices.Gamepad`: Back saves the episode, Start discards it."""

    operator = "gamepad"

    def __init__(self, env: Any, gamepad: Any) -> None:
        self.env = env
        self.gamepad = gamepad

    def start(self) -> None:
        self.gamepad.start_control()

    def action(self, hud: Any) -> NDArray[np.float64] | None:
        from robosuite_sa.devices import device_action_vector

        action_dict = self.gamepad.input2action()
        if action_dict is None:
            return None
        return device_action_vector(self.env, action_dict)

    def end_reason(self) -> EndReason:
        return "save" if self.gamepad.episode_end_requested else "discard"


def keyboard_source(action_dim: int, *, speed: float = 0.8) -> Any:
    """The keyboard in the pygame window: teleop's keys, plus Enter to stop and save.

    R discards the episode and restarts it; Esc (or closing the window) ends the session,
    discarding the episode in progress.
    """
    import pygame

    from robosuite_sa.devices import KeyboardInput

    class KeyboardSource(KeyboardInput):
        operator = "keyboard"

        def __init__(self) -> None:
            super().__init__(action_dim, speed=speed)
            self._save = False

        def start(self) -> None:
            super().start()
            self._save = False

        def process_event(self, event: Any) -> None:
            if event.type == pygame.KEYDOWN and event.key in (pygame.K_RETURN, pygame.K_KP_ENTER):
                self._save = True
                return
            super().process_event(event)

        def action(self, hud: Any = None) -> NDArray[np.float64] | None:  # type: ignore[override]
            action = super().action()
            return None if self._save else action

        def end_reason(self) -> EndReason:
            if self.quit_requested:
                return "quit"
            return "save" if self._save else "discard"

    return KeyboardSource()


def env_make_kwargs(settings: CollectionSettings, *, offscreen: bool = False) -> dict[str, Any]:
    """Every argument :func:`build_env` passes to ``robosuite.make`` (``env_name`` included).

    This is what robomimic's ``env_args`` records as ``env_kwargs``, so that
    ``EnvUtils.create_env_from_metadata`` rebuilds the same env.
    """
    from robosuite.controllers import load_composite_controller_config

    from robosuite_sa.envs import robot_options

    controller = load_composite_controller_config(
        controller=settings.controller, robot=settings.robots[0]
    )
    return {
        "env_name": settings.task,
        "robots": list(settings.robots),
        "controller_configs": controller,
        **robot_options(settings.robots[0]),
        "has_renderer": False,
        "has_offscreen_renderer": offscreen,
        "use_camera_obs": False,
        "ignore_done": True,
        "reward_shaping": True,
        "control_freq": 20,
        "seed": settings.seed,
    }


_ENV_INFO_KEYS = ("env_name", "robots", "controller_configs", "gripper_types")


def build_env(settings: CollectionSettings, *, offscreen: bool = False) -> tuple[Any, str]:
    """The robosuite env of ``settings`` and its ``env_info`` JSON.

    ``env_info`` is what robosuite's own collection script stores: ``env_name``, ``robots``
    and ``controller_configs`` (and the gripper, where the tasks choose one);
    ``robosuite.make(**json.loads(env_info), ...)`` rebuilds the env once ``robosuite_sa`` is
    imported. All the arguments are in :func:`env_make_kwargs`.
    """
    import robosuite as suite

    kwargs = env_make_kwargs(settings, offscreen=offscreen)
    env = suite.make(**kwargs)
    return env, json.dumps({k: kwargs[k] for k in _ENV_INFO_KEYS if k in kwargs})


#: The env attributes that change what a restored state's reward or episode is.
_PREBUILT_KWARGS = ("reward_shaping", "reward_scale", "control_freq", "horizon", "ignore_done")


def _prebuilt_env_kwargs(env: Any, env_info: str) -> dict[str, Any]:
    """robomimic's ``env_kwargs`` for an env made by the caller: ``env_info``'s arguments and
    what the env says of its reward and timing (a shaped reward is lost otherwise)."""
    base = env
    while hasattr(base, "env") and not hasattr(base, "reward_shaping"):
        base = base.env
    kwargs = dict(json.loads(env_info))
    for name in _PREBUILT_KWARGS:
        if hasattr(base, name):
            kwargs[name] = getattr(base, name)
    return kwargs


def _read_manifest(path: Path) -> dict[str, Any]:
    try:
        data = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError) as exc:
        raise DemoFileError(f"{path} is not a readable collection manifest: {exc}") from exc
    missing = [k for k in ("settings", "env", "env_info") if k not in data]
    if missing:
        raise DemoFileError(f"{path} is missing {', '.join(missing)}")
    return data


def _write_json_durably(path: Path, data: dict[str, Any]) -> None:
    import os

    from robosuite_sa.collection.episode import fsync_directory

    tmp = path.with_name(f".{path.name}.tmp")
    with open(tmp, "w") as f:
        json.dump(data, f, indent=2)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)
    fsync_directory(path.parent)


def load_settings(directory: str | Path) -> CollectionSettings:
    """The settings of the session in ``directory`` (from its ``collection.json``)."""
    path = Path(directory) / MANIFEST
    if not path.is_file():
        raise DemoFileError(f"{path}: no such file; {directory} holds no collection session")
    try:
        return CollectionSettings.from_dict(_read_manifest(path)["settings"])
    except InvalidConfig as exc:
        raise DemoFileError(f"{path}: {exc}") from exc


class Collector:
    """One collection session in one directory.

    Args:
        directory: the collection directory (created if missing).
        settings: what to collect.
        resume: continue the session already in ``directory`` (its settings must agree on
            :attr:`CollectionSettings.ENV_FIELDS`); without it, a directory that holds a
            session, episode files or a ``demo.hdf5`` is refused.
        source: the operator; None builds one from ``settings.device``.
        env: a prebuilt env (tests, benchmarks); None builds it from ``settings``.
        env_info: ``env_info`` of a prebuilt env (required with ``env``).

    Raises:
        DemoFileError: for a directory that holds a session without ``resume``, settings
            that disagree with the resumed session, or a directory that is a file or cannot
            be written.
        DirectoryLocked: while another live process (collector or gather) holds the
            directory's lock; this collector holds it from here until :meth:`run` ends (or
            :meth:`close`).
    """

    def __init__(
        self,
        directory: str | Path,
        settings: CollectionSettings,
        *,
        resume: bool = False,
        source: ActionSource | None = None,
        env: Any = None,
        env_info: str | None = None,
    ) -> None:
        self.directory = Path(directory)
        self.episodes_dir = self.directory / EPISODES_DIR
        self.settings = settings
        self._display: Any = None
        self.env = None
        self.lock = lock_collection(self.directory, "resume" if resume else "collect")
        try:
            self._setup(resume, source, env, env_info)
        except BaseException:
            self.lock.release()
            raise

    def _setup(self, resume: bool, source: Any, env: Any, env_info: str | None) -> None:
        import robosuite

        from robosuite_sa import AssistConfig, SharedAutonomyWrapper
        from robosuite_sa.collection.recording import RecordingWrapper

        settings = self.settings
        self._check_directory(resume)
        try:
            self.episodes_dir.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise DemoFileError(f"cannot create {self.episodes_dir}: {exc.strerror}") from exc
        want_window = settings.device != "sim" and settings.window and has_display()
        if settings.device == "gamepad" and settings.window and not want_window:
            logger.warning("no display (DISPLAY, WAYLAND_DISPLAY): collecting without a window")
        env_kwargs: dict[str, Any] | None = None
        if env is None:
            env, env_info = build_env(settings, offscreen=want_window)
            env_kwargs = env_make_kwargs(settings, offscreen=want_window)
        elif env_info is None:
            raise InvalidConfig("`env_info` is required with a prebuilt `env`")
        else:
            env_kwargs = _prebuilt_env_kwargs(env, str(env_info))
        self.env = env
        self.env_info = str(env_info)
        self.session_attrs = {
            "env": type(env).__name__,
            "env_info": self.env_info,
            "repository_version": robosuite.__version__,
        }
        if env_kwargs is not None:  # robomimic's env_kwargs: every robosuite.make argument
            env_kwargs.pop("env_name", None)
            self.session_attrs["env_kwargs"] = json.dumps(env_kwargs)
        self._check_resumed_env()
        self.assist_config = AssistConfig.preset(settings.preset, settings.mode)
        self.recorder = RecordingWrapper(env, str(self.episodes_dir))
        listeners = []
        self.source = source if source is not None else self._make_source(listeners)
        self.wrapper = SharedAutonomyWrapper(
            self.recorder, self.assist_config, belief_listeners=listeners
        )
        if want_window:
            self._display = _Window(settings.size, f"robosuite-sa collect: {settings.task}")
        self._write_manifest()
        existing = list_episode_files(self.episodes_dir)
        self.next_index = (existing[-1][0] + 1) if existing else 1
        self.next_attempt = self._next_attempt(existing)
        self.last_save_s = 0.0
        """Seconds the last :meth:`save` took to make its episode durable."""

    # ------------------------------------------------------------------ set-up
    def _check_directory(self, resume: bool) -> None:
        manifest = self.directory / MANIFEST
        if resume:
            if not manifest.is_file() and not list_episode_files(self.episodes_dir):
                raise DemoFileError(
                    f"--resume: {self.directory} holds no collection session ({MANIFEST} "
                    "and episode files are missing)"
                )
            if manifest.is_file():
                previous = CollectionSettings.from_dict(_read_manifest(manifest)["settings"])
                differ = [
                    f"{name} {getattr(previous, name)!r} (now {getattr(self.settings, name)!r})"
                    for name in CollectionSettings.ENV_FIELDS
                    if getattr(previous, name) != getattr(self.settings, name)
                ]
                if differ:
                    raise DemoFileError(
                        f"--resume: the session in {self.directory} was collected with "
                        f"{', '.join(differ)}; one demo.hdf5 holds one env and mode"
                    )
            return
        found = []
        if (self.directory / DEMO_FILE).exists():
            found.append(DEMO_FILE)
        if manifest.exists():
            found.append(MANIFEST)
        episodes = list_episode_files(self.episodes_dir)
        if episodes:
            found.append(f"{len(episodes)} episode file(s)")
        if found:
            raise DemoFileError(
                f"{self.directory} holds a collection already ({', '.join(found)}); continue it "
                "with --resume, rebuild demo.hdf5 with `robosuite-sa-collect gather "
                f"{self.directory}`, or choose another --directory"
            )

    def _check_resumed_env(self) -> None:
        manifest = self.directory / MANIFEST
        if not manifest.is_file():
            return
        data = _read_manifest(manifest)
        if data["env_info"] != self.env_info or data["env"] != self.session_attrs["env"]:
            raise DemoFileError(
                f"--resume: {manifest} records env {data['env']} with other env_info than "
                f"this run's ({self.session_attrs['env']}); one demo.hdf5 holds one env"
            )

    def _write_manifest(self) -> None:
        _write_json_durably(
            self.directory / MANIFEST,
            {
                "settings": self.settings.to_dict(),
                "env": self.session_attrs["env"],
                "env_info": self.env_info,
                "repository_version": self.session_attrs["repository_version"],
                "assist_config": self.assist_config.to_dict(),
            },
        )

    def _next_attempt(self, existing: list[tuple[int, Path]]) -> int:
        import h5py

        largest = -1
        for _, path in existing:
            try:
                with h5py.File(path, "r") as f:
                    largest = max(largest, int(f[EPISODE_GROUP].attrs["seed"]) - self.settings.seed)
            except (OSError, KeyError):
                logger.warning("cannot read the seed of %s", path)
        return largest + 1

    def _make_source(self, listeners: list[Any]) -> ActionSource:
        device = self.settings.device
        if device == "sim":
            assisted = self.settings.mode != "teleop"
            return SimSource(
                make_sim_operator(self.env, seed=self.settings.seed, assisted=assisted)
            )
        if device == "gamepad":
            from robosuite_sa.devices import Gamepad, GamepadConfig

            gamepad = Gamepad(
                self.env,
                GamepadConfig(
                    pos_sensitivity=self.settings.pos_sensitivity,
                    rot_sensitivity=self.settings.rot_sensitivity,
                ),
            )
            listeners.append(gamepad.notify_belief)
            return GamepadSource(self.env, gamepad)
        if not has_display() or not self.settings.window:
            raise InvalidConfig(
                "--device keyboard reads keys from the pygame window, which needs a display "
                "(DISPLAY or WAYLAND_DISPLAY); use --device gamepad or sim headless"
            )
        return keyboard_source(int(self.env.action_dim), speed=0.8 * self.settings.pos_sensitivity)

    # ------------------------------------------------------------------ episodes
    @property
    def horizon(self) -> int | None:
        """Steps at most per episode."""
        if self.settings.horizon is not None:
            return self.settings.horizon
        return int(self.env.horizon) if self.settings.device == "sim" else None

    @property
    def max_fr(self) -> float | None:
        """Steps per second the loop is paced to (None: unpaced)."""
        if self.settings.max_fr is not None:
            return self.settings.max_fr
        return None if self.settings.device == "sim" else float(self.env.control_freq)

    def run_episode(self) -> EpisodeOutcome:
        """Reset, run one episode, and save it durably if it finished.

        It ends when the task has succeeded for ``success_hold`` more steps, at the horizon,
        or when the operator ends it (save, discard or quit).
        """
        attempt = self.next_attempt
        self.next_attempt += 1
        seed = self.settings.seed + attempt
        self.env.reseed(seed)
        self.wrapper.reset()
        self.source.start()
        buffer = EpisodeBuffer()
        shows = self.assist_config.shows_belief
        hold = -1
        success = False
        reason: EndReason = "save"
        period = 1.0 / self.max_fr if self.max_fr else 0.0
        horizon = self.horizon
        while horizon is None or len(buffer) < horizon:
            started = time.perf_counter()
            hud = self.wrapper.hud_state() if shows else None
            action = self.source.action(hud)
            if action is None:
                reason = self.source.end_reason()
                break
            phase, intended = self.env.task_phase, self.env.intended_goal
            _, reward, _, info = self.wrapper.step(action)
            buffer.record(action, phase, intended, reward, info)
            if self._display is not None:
                self._display.show(self.wrapper.render_frame(self.settings.camera, *self._size))
            if hold < 0 and self.env._check_success():
                success = True
                hold = self.settings.success_hold
            elif hold > 0:
                hold -= 1
            if hold == 0:
                break
            if period:
                rest = period - (time.perf_counter() - started)
                if rest > 0:
                    time.sleep(rest)
        if reason != "save" or len(buffer) == 0:
            return EpisodeOutcome("discard" if reason == "save" else reason, len(buffer), success)
        episode = buffer.finish(
            states=self.recorder.recorded_states(),
            actions=self.recorder.recorded_actions(),
            model_file=self.recorder.model_xml,
            ep_meta=self.recorder.ep_meta,
            mode=self.assist_config.mode,
            assist_config=self.assist_config.to_dict(),
            success=success,
            operator=self.source.operator,
            seed=seed,
        )
        path = self.save(episode)
        return EpisodeOutcome("save", len(buffer), success, path)

    @property
    def _size(self) -> tuple[int, int]:
        return self.settings.size, self.settings.size

    def save(self, episode: Episode) -> Path:
        """Write ``episode`` durably as the next episode file."""
        started = time.perf_counter()
        with interrupts_deferred():  # Ctrl-C or SIGTERM now: the finished episode is kept
            path = write_episode(
                episode_path(self.episodes_dir, self.next_index), episode, self.session_attrs
            )
            self.last_save_s = time.perf_counter() - started
            self.next_index += 1
        return path

    def kept(self, outcome: EpisodeOutcome) -> bool:
        """Whether a saved episode goes into demo.hdf5 under the keep policy."""
        return outcome.reason == "save" and (outcome.success or self.settings.keep == "all")

    def run(
        self,
        episodes: int | None,
        *,
        max_attempts: int | None = None,
        progress: bool = False,
        on_episode: Callable[[EpisodeOutcome], None] | None = None,
    ) -> CollectionReport:
        """Collect until ``episodes`` demos are kept (None: until the operator quits), then
        gather ``demo.hdf5``, also on Ctrl-C or an error.

        The directory's lock, taken in ``__init__``, is held until the run ends.

        Args:
            episodes: demos to keep under the keep policy in this run.
            max_attempts: stop after this many episodes even if fewer were kept.
            progress: show a tqdm bar of kept demos.
            on_episode: called after every episode (logging, tests).
        """
        self.lock.acquire()  # held since __init__, or taken again for a second run
        report = CollectionReport()
        bar = self._progress(episodes) if progress else None
        first_index = self.next_index
        try:
            for _ in self._attempts(max_attempts):
                if episodes is not None and report.kept >= episodes:
                    break
                outcome = self.run_episode()
                report.attempts += 1
                report.successes += outcome.success
                if outcome.path is not None:
                    report.saved.append(outcome.path)
                    report.durable_s.append(self.last_save_s)
                if self.kept(outcome):
                    report.kept += 1
                    if bar is not None:
                        bar.update(1)
                if bar is not None:
                    bar.set_postfix(attempts=report.attempts, steps=outcome.steps)
                if on_episode is not None:
                    on_episode(outcome)
                if outcome.reason == "quit":
                    break
        except KeyboardInterrupt:
            report.interrupted = True
            logger.warning("interrupted: the episode in progress is discarded")
        finally:
            if bar is not None:
                bar.close()
            # an interrupt held during a save arrives after it: count that file too
            for index in range(first_index + len(report.saved), self.next_index):
                report.saved.append(episode_path(self.episodes_dir, index))
            try:
                with interrupts_deferred():  # the assembly finishes; the signal follows
                    report.gathered = self.gather()
            except KeyboardInterrupt:
                report.interrupted = True
            finally:
                self.lock.release()  # the session is over: gather or --resume may follow
        return report

    def _attempts(self, max_attempts: int | None) -> Iterator[int]:
        count = 0
        while max_attempts is None or count < max_attempts:
            yield count
            count += 1

    def _progress(self, episodes: int | None) -> Any:
        from tqdm import tqdm

        return tqdm(total=episodes, unit="demo", desc=f"collect {self.settings.task}")

    def gather(self) -> GatherResult:
        """Rebuild ``demo.hdf5`` from the episode files (under this collector's lock)."""
        keep: Keep = check_keep(self.settings.keep)
        if not self.lock.held:
            self.lock.acquire()
            try:
                return gather(self.directory, keep, lock=False)
            finally:
                self.lock.release()
        return gather(self.directory, keep, lock=False)

    def close(self) -> None:
        """Close the window and the env; release the directory's lock."""
        try:
            if self._display is not None:
                self._display.close()
            if self.env is not None:
                self.env.close()
        finally:
            self.lock.release()


def lock_collection(directory: Path, purpose: str) -> DirectoryLock:
    """Create ``directory`` if needed and take its lock for ``purpose``.

    Raises:
        DemoFileError: if it is a file, cannot be created or written (unwritable, immutable).
        DirectoryLocked: if a live collector or gather holds it, naming its pid.
    """
    if directory.exists() and not directory.is_dir():
        raise DemoFileError(f"--directory {directory} is a file; give a directory")
    lock = DirectoryLock(directory, purpose)
    try:
        directory.mkdir(parents=True, exist_ok=True)
        lock.acquire()
        # an immutable or read-only directory may still let the lock file be opened: probe it
        probe = directory / f".write-test-{os.getpid()}"
        probe.write_bytes(b"")
        probe.unlink()
        return lock
    except DirectoryLocked:
        raise
    except OSError as exc:
        lock.release()
        raise DemoFileError(
            f"--directory {directory} is not writable ({exc.strerror}); give a directory you "
            "can write"
        ) from exc


class _Window:
    """A pygame window showing the camera frame with the HUD."""

    def __init__(self, size: int, caption: str) -> None:
        import pygame

        self._pg = pygame
        pygame.display.init()
        self.surface = pygame.display.set_mode((size, size))
        pygame.display.set_caption(caption)

    def show(self, frame: NDArray[np.uint8]) -> None:
        self._pg.surfarray.blit_array(self.surface, frame.swapaxes(0, 1))
        self._pg.display.flip()

    def close(self) -> None:
        self._pg.display.quit()
