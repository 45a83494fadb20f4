"""A collection session in one directory: its set-up, its episodes, the run.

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
the episode files at any time (:func:`~robosuite_sa.collection.gather.gather`). Each episode
runs through the one loop, :func:`robosuite_sa.loop.run`. The settings and manifest are in
:mod:`~robosuite_sa.collection.settings`, the env in :mod:`~robosuite_sa.collection.env`, the
directory's policy and lock in :mod:`~robosuite_sa.collection.directory`, the action sources
in :mod:`robosuite_sa.sources`, the window in :mod:`robosuite_sa.render.window`.

Why this module is a little over 400 lines: it is one class, the session, whose set-up,
episodes, saving and run share the session's state (its env, recorder, counters and lock);
every job that does not need that state has moved to the modules above.
"""

from __future__ import annotations

import json
import logging
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import robosuite
from tqdm import tqdm

from robosuite_sa import loop as episode_loop
from robosuite_sa.assist import AssistConfig
from robosuite_sa.checks import check_int, has_display
from robosuite_sa.collection.directory import (
    attempt_seed,
    check_directory,
    check_resumed_env,
    lock_collection,
    next_attempt,
)
from robosuite_sa.collection.env import build_env, env_make_kwargs, prebuilt_env_kwargs
from robosuite_sa.collection.episode_file import (
    Episode,
    EpisodeBuffer,
    episode_path,
    interrupts_deferred,
    list_episode_files,
    write_episode,
)
from robosuite_sa.collection.gather import GatherResult, Keep, check_keep, gather
from robosuite_sa.collection.recording import RecordingWrapper
from robosuite_sa.collection.schema import EPISODES_DIR, DemoFileError
from robosuite_sa.collection.settings import MANIFEST, CollectionSettings
from robosuite_sa.durable import write_json
from robosuite_sa.errors import DiskFull, InvalidConfig, disk_full, is_no_space
from robosuite_sa.render.live import leave_a_core_to_control, live_view
from robosuite_sa.render.window import Window
from robosuite_sa.sources import (
    ActionSource,
    EndReason,
    GamepadSource,
    SimSource,
    keyboard_source,
    make_sim_operator,
)
from robosuite_sa.wrappers import SharedAutonomyWrapper

__all__ = [
    "CollectionReport",
    "CollectionSettings",
    "Collector",
    "EpisodeOutcome",
    "build_env",
    "lock_collection",
]

logger = logging.getLogger(__name__)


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
    discarded: bool = False
    """Whether the interrupt discarded an episode in progress (not one between episodes, in a
    save, which finishes first, or in the final assembly)."""
    no_space: str | None = None
    """Set when the disk filled: what could not be written (the session stopped there; every
    episode saved before is durable)."""

    def count(self, outcome: EpisodeOutcome, durable_s: float, kept: bool) -> None:
        """Add one episode's outcome (``durable_s``: its save's seconds, if saved)."""
        self.attempts += 1
        self.successes += outcome.success
        if outcome.path is not None:
            self.saved.append(outcome.path)
            self.durable_s.append(durable_s)
        self.kept += kept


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
        settings = self.settings
        check_directory(self.directory, settings, resume=resume)
        try:
            self.episodes_dir.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            if is_no_space(exc):
                raise disk_full(self.directory, f"cannot create {self.episodes_dir}") from None
            raise DemoFileError(f"cannot create {self.episodes_dir}: {exc.strerror}") from exc
        want_window = settings.device != "sim" and settings.window and has_display()
        if settings.device == "gamepad" and settings.window and not want_window:
            logger.warning("no display (DISPLAY, WAYLAND_DISPLAY): collecting without a window")
        env_kwargs: dict[str, Any] | None = None
        if env is None:
            if want_window:
                leave_a_core_to_control()
            env, env_info = build_env(settings, offscreen=want_window)
            env_kwargs = env_make_kwargs(settings, offscreen=want_window)
        elif env_info is None:
            raise InvalidConfig("`env_info` is required with a prebuilt `env`")
        else:
            env_kwargs = prebuilt_env_kwargs(env, str(env_info))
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
        check_resumed_env(self.directory, self.session_attrs["env"], self.env_info)
        self.assist_config = AssistConfig.preset(settings.preset, settings.mode)
        self.recorder = RecordingWrapper(env, str(self.episodes_dir))
        listeners = []
        self.source = source if source is not None else self._make_source(listeners)
        self.wrapper = SharedAutonomyWrapper(
            self.recorder, self.assist_config, belief_listeners=listeners
        )
        if want_window:  # the window shows the latest state, drawn off the control loop
            window = Window(settings.size, f"robosuite-sa collect: {settings.task}")
            self._display = live_view(self.wrapper, window, camera=settings.camera)
        self._write_manifest()
        existing = list_episode_files(self.episodes_dir)
        self.next_index = (existing[-1][0] + 1) if existing else 1
        self.next_attempt = next_attempt(existing, settings.seed)
        self.last_save_s = 0.0
        """Seconds the last :meth:`save` took to make its episode durable."""
        self._unreported: EpisodeOutcome | None = None
        """The outcome of an episode saved while an interrupt was held (it arrives after the
        save, before :meth:`run_episode` returns): :meth:`run` counts it all the same."""

    # ------------------------------------------------------------------ set-up
    def _write_manifest(self) -> None:
        write_json(
            self.directory / MANIFEST,
            {
                "settings": self.settings.to_dict(),
                "env": self.session_attrs["env"],
                "env_info": self.env_info,
                "repository_version": self.session_attrs["repository_version"],
                "assist_config": self.assist_config.to_dict(),
            },
        )

    def _make_source(self, listeners: list[Any]) -> ActionSource:
        device = self.settings.device
        if device == "sim":
            assisted = self.assist_config.assists
            return SimSource(
                make_sim_operator(self.env, seed=self.settings.seed, assisted=assisted)
            )
        if device == "gamepad":
            # pygame and SDL: only a session with a pad loads them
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
        seed = attempt_seed(self.settings.seed, attempt)
        self.next_attempt += 1
        buffer = EpisodeBuffer()

        def record(step: episode_loop.StepRecord) -> None:
            buffer.record(step.action, step.phase, step.intended_goal, step.reward, step.info)

        result = episode_loop.run(
            self.wrapper,
            self.source,
            horizon=self.horizon,
            seed=seed,
            success_hold=self.settings.success_hold,
            rate_hz=self.max_fr,
            on_step=record,
            idle=self._display.idle if self._display is not None else None,
        )
        if self._display is not None:
            self._display.flush()  # the episode's last state stays on screen
        reason: EndReason = result.ended if result.ended in ("discard", "quit") else "save"
        if reason != "save" or result.steps == 0:
            return EpisodeOutcome(
                "discard" if reason == "save" else reason, result.steps, result.success
            )
        path = self.save(self._finish(buffer, seed, result.success))
        outcome, self._unreported = EpisodeOutcome("save", result.steps, result.success, path), None
        return outcome

    def _finish(self, buffer: EpisodeBuffer, seed: int, success: bool) -> Episode:
        """The finished episode: the buffer's streams and what the recorder kept."""
        return buffer.finish(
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

    def save(self, episode: Episode) -> Path:
        """Write ``episode`` durably as the next episode file.

        Raises:
            DiskFull: if the disk filled: that episode is lost (no temporary file is left),
                every one saved before stays.
        """
        started = time.perf_counter()
        path = episode_path(self.episodes_dir, self.next_index)
        with interrupts_deferred():  # Ctrl-C or SIGTERM now: the finished episode is kept
            try:
                write_episode(path, episode, self.session_attrs)
            except DiskFull as exc:
                raise DiskFull(
                    exc.errno,
                    f"{exc}; that episode ({episode.num_samples} steps) is lost, the ones "
                    "saved before are kept",
                ) from None
            self.last_save_s = time.perf_counter() - started
            self.next_index += 1
            self._unreported = EpisodeOutcome("save", episode.num_samples, episode.success, path)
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

        A full disk ends the run too (``report.no_space`` says what could not be written):
        every episode saved before is durable, and ``demo.hdf5`` is assembled if it fits.
        """
        check_int("episodes", episodes, 1, none_ok=True)
        check_int("max_attempts", max_attempts, 1, none_ok=True)
        self.lock.acquire()  # held since __init__, or taken again for a second run
        report = CollectionReport()
        bar = self._progress(episodes) if progress else None
        in_episode = False
        try:
            for _ in self._attempts(max_attempts):
                if episodes is not None and report.kept >= episodes:
                    break
                in_episode = True
                outcome = self.run_episode()
                in_episode = False
                self._count(report, outcome)
                if bar is not None:
                    bar.update(int(self.kept(outcome)))
                    bar.set_postfix(attempts=report.attempts, steps=outcome.steps)
                if on_episode is not None:
                    on_episode(outcome)
                if outcome.reason == "quit":
                    break
        except KeyboardInterrupt:
            report.interrupted = True
            saved = self._unreported  # saved to its end, the interrupt held until then
            if saved is not None:
                self._count(report, saved)
            report.discarded = in_episode and saved is None
            if report.discarded:
                logger.warning("interrupted: the episode in progress is discarded")
        except DiskFull as exc:
            report.no_space = str(exc)
        finally:
            if bar is not None:
                bar.close()
            try:
                with interrupts_deferred():  # the assembly finishes; the signal follows
                    report.gathered = self.gather()
            except KeyboardInterrupt:
                report.interrupted = True
            except DiskFull as exc:
                report.no_space = report.no_space or str(exc)
            finally:
                self.lock.release()  # the session is over: gather or --resume may follow
        return report

    def _count(self, report: CollectionReport, outcome: EpisodeOutcome) -> None:
        report.count(outcome, self.last_save_s if outcome.path else 0.0, self.kept(outcome))
        self._unreported = None

    def _attempts(self, max_attempts: int | None) -> Iterator[int]:
        count = 0
        while max_attempts is None or count < max_attempts:
            yield count
            count += 1

    def _progress(self, episodes: int | None) -> Any:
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
                self._display.window.close()
            if self.env is not None:
                self.env.close()
        finally:
            self.lock.release()
