"""Where a study's episodes run: in this process, in a local process pool, or on Ray.

An :class:`Executor` takes a list of
:class:`~robosuite_sa.study.participant_episode.EpisodeSpec` and yields
``(index, (row, trace))`` as episodes finish, in any order; the runner sorts the rows, so the
episodes CSV is the same whichever executor runs them and with however many workers (every
episode depends on its spec alone:
:func:`~robosuite_sa.study.participant_episode.run_episode` re-seeds the env).

- :class:`LocalExecutor` (the default, no Ray needed): ``workers == 1`` runs in this process;
  more start a :class:`concurrent.futures.ProcessPoolExecutor` of at most as many processes as
  there are episodes to run, capped at the CPU count unless ``force``. Each worker keeps one env
  per task; with the ``fork`` start method they are built once, in this process, before the
  pool starts, and every worker inherits them. A worker that dies (``kill -9``, out of memory)
  stops the run with :class:`WorkerDied`; the episodes already finished are kept by the
  caller. A worker never outlives the process that started it: it ends within
  :data:`ORPHAN_POLL_S` of that process's death (even by ``kill -9``), and it holds none of its
  directory locks (:mod:`robosuite_sa.locking`), so ``--resume`` works at once.
- :class:`RayExecutor` (``pip install 'robosuite-sa[ray]'``): one Ray actor per worker, each
  keeping one env per task as a pool worker does; the actors are restartable and their tasks
  retried (``max_restarts=-1``, ``max_task_retries=-1``), so a dead worker's episode runs
  again on a restarted actor instead of being lost. A local Ray instance that the executor
  started ends with it, also when its process is killed (:mod:`robosuite_sa.study.reaper`).
"""

from __future__ import annotations

import gc
import logging
import multiprocessing
import os
import signal
import threading
import time
from collections.abc import Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from typing import TYPE_CHECKING, Any, Protocol

from robosuite_sa.checks import check_int
from robosuite_sa.errors import InvalidConfig, RobosuiteSAError, unknown_name
from robosuite_sa.locking import process_alive

if TYPE_CHECKING:
    from robosuite_sa.study.participant_episode import EpisodeSpec, EpisodeTrace

__all__ = [
    "EXECUTORS",
    "MAX_WORKERS",
    "EpisodeResult",
    "Executor",
    "LocalExecutor",
    "RayExecutor",
    "WorkerDied",
    "cap_workers",
    "make_executor",
]

logger = logging.getLogger(__name__)

EXECUTORS = ("process", "ray")
MAX_WORKERS = 4096
"""Workers at most, even when forced (a typo such as 100000 must not fork-bomb a machine)."""

EpisodeResult = tuple[dict[str, Any], "EpisodeTrace"]

ORPHAN_POLL_S = 0.2
"""Seconds between a pool worker's checks that the process that started it still runs."""


class WorkerDied(RobosuiteSAError, RuntimeError):
    """A worker process died (killed, out of memory) while the study ran."""


class Executor(Protocol):
    """Runs episodes and yields their results as they finish."""

    name: str
    workers: int | None
    """Workers asked for (None: as many as the Ray cluster has CPUs)."""

    def run(self, episodes: Sequence[EpisodeSpec]) -> Iterator[tuple[int, EpisodeResult]]:
        """Yield ``(index into episodes, (row, trace))`` as each episode finishes."""
        ...

    def close(self) -> None:
        """Release the workers (idempotent)."""
        ...


def cap_workers(workers: int, *, force: bool = False) -> int:
    """``workers`` capped at the CPU count (unless ``force``) and at :data:`MAX_WORKERS`.

    Raises:
        InvalidConfig: if ``workers`` is below 1 or not an integer.
    """
    check_int("workers", workers, 1)
    cpus = os.cpu_count() or 1
    if workers > cpus and not force:
        logger.warning(
            "%d workers capped at %d, the CPU count (--force-workers runs more)", workers, cpus
        )
        workers = cpus
    if workers > MAX_WORKERS:
        logger.warning("%d workers capped at %d", workers, MAX_WORKERS)
        workers = MAX_WORKERS
    return workers


def _worker_init(driver: int) -> None:
    # The parent handles Ctrl-C and SIGTERM and then ends the workers itself: no traceback from
    # every worker, no wait for their episodes.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    threading.Thread(
        target=_exit_with_parent, args=(driver,), name="exit-with-parent", daemon=True
    ).start()


def _exit_with_parent(driver: int) -> None:
    """End this worker once the process that started the pool (``driver``) is gone, even by
    kill -9: a worker of a dead pool would wait on its pipe forever. Its parent is the driver
    with the ``fork`` start method, a fork server with the others: either going is enough."""
    parent = os.getppid()
    while os.getppid() == parent and process_alive(driver):
        time.sleep(ORPHAN_POLL_S)
    os._exit(1)


def run_episode(spec: EpisodeSpec) -> EpisodeResult:
    """:func:`robosuite_sa.study.participant_episode.run_episode`, imported on first use: this
    module (and a driver that only starts Ray) does not import robosuite until an episode runs
    here."""
    from robosuite_sa.study.participant_episode import run_episode as run

    return run(spec)


def _build_envs_before_fork(episodes: Sequence[EpisodeSpec]) -> None:
    """Build each task's env once in this process before the pool forks, so that every worker starts
    with it (its per-process cache, :func:`~robosuite_sa.study.participant_episode.make_env`)
    instead of each building its own. Only with the ``fork`` start method, where workers inherit it;
    an episode re-seeds and resets the env, so it does not matter which process built it. At most as
    many as the cache keeps (the first ones the episodes need): more would only be built to be
    closed again."""
    if multiprocessing.get_start_method(allow_none=False) != "fork":
        return
    from robosuite_sa.study.participant_episode import ENV_CACHE_SIZE, make_env

    needed = dict.fromkeys((e.task, e.env_options, e.horizon) for e in episodes)
    for task, options, horizon in list(needed)[:ENV_CACHE_SIZE]:
        make_env(task, options, horizon)


class LocalExecutor:
    """This process (one worker) or a local process pool started as episodes need it."""

    name = "process"

    def __init__(self, workers: int = 1, *, force: bool = False) -> None:
        """Args:
        workers: processes at most; 1 runs the episodes in this process.
        force: allow more workers than CPUs.
        """
        self.workers: int | None = cap_workers(workers, force=force)
        self._pool: ProcessPoolExecutor | None = None

    def run(self, episodes: Sequence[EpisodeSpec]) -> Iterator[tuple[int, EpisodeResult]]:
        """Yield ``(index, (row, trace))`` as episodes finish (see :class:`Executor`)."""
        workers = min(self.workers or 1, len(episodes))
        if workers <= 1:
            for i, ep in enumerate(episodes):
                yield i, run_episode(ep)
            return
        # Garbage first: forking needs the kernel to commit all of this process's private
        # memory again (an env's model and data, about 130 MB of address space; robosuite's
        # own envs reserve 1.33 GB for the arena of each data), so envs that were dropped but
        # sit in reference cycles (robosuite's do) could fail the fork with ENOMEM although
        # they are garbage. One collection, under a second.
        gc.collect()
        _build_envs_before_fork(episodes)
        self._pool = ProcessPoolExecutor(
            max_workers=workers, initializer=_worker_init, initargs=(os.getpid(),)
        )
        futures: dict[Future[EpisodeResult], int] = {}
        try:
            futures = {self._pool.submit(run_episode, ep): i for i, ep in enumerate(episodes)}
            pending = set(futures)
            while pending:
                done, pending = wait(pending, return_when=FIRST_COMPLETED)
                broken = [f for f in done if isinstance(f.exception(), BrokenProcessPool)]
                for fut in done:  # every episode that did finish is handed on first
                    if fut not in broken:
                        yield futures[fut], fut.result()
                if broken:
                    raise WorkerDied(
                        "a worker process died (killed or out of memory); the episodes it and "
                        "the other workers were running are lost"
                    ) from broken[0].exception()
        finally:
            self.close()

    def close(self) -> None:
        """End the pool's processes now (they may be mid-episode) and forget the pool."""
        pool, self._pool = self._pool, None
        if pool is None:
            return
        processes = list(getattr(pool, "_processes", {}).values())  # no public handle
        pool.shutdown(wait=False, cancel_futures=True)
        for proc in processes:
            if proc.is_alive():
                proc.kill()
        for proc in processes:
            proc.join(timeout=5)


class RayExecutor:
    """Episodes as Ray tasks on restartable actors that keep one env per task."""

    name = "ray"

    def __init__(
        self, workers: int | None = None, *, address: str | None = None, force: bool = False
    ) -> None:
        """Args:
        workers: actors; None: one per CPU of the cluster.
        address: ``auto``, ``HOST:PORT`` or ``ray://HOST:PORT`` of a running cluster; None
            starts a local Ray instance with ``workers`` CPUs (default: this machine's).
        force: allow more actors than the cluster has CPUs (they then share CPUs).

        Raises:
            InvalidConfig: if Ray is not installed or cannot be reached.
        """
        try:
            import ray
        except ImportError as exc:
            raise InvalidConfig(
                "--executor ray needs Ray: pip install 'robosuite-sa[ray]'"
            ) from exc
        self._ray = ray
        self.address = address
        self.force = force
        self.workers = None if workers is None else cap_workers(workers, force=True)
        self._actors: list[Any] = []
        self._pids: list[int] = []
        self.last_workers = 0
        """Actors the last :meth:`run` started."""
        self._started = False
        self._reaper: Any = None
        if not ray.is_initialized():
            kwargs: dict[str, Any] = {"include_dashboard": False, "configure_logging": False}
            if address is None:
                kwargs["num_cpus"] = self.workers or os.cpu_count() or 1
                from robosuite_sa.study.reaper import start_reaper

                # before init: a kill during Ray's start-up is followed too
                self._reaper = start_reaper(os.path.dirname(ray.__file__))
            else:
                _probe(address)  # Ray itself retries an unreachable GCS for minutes
                # A cluster's workers were started by its own raylets: they get this
                # process's renderer settings through the job's runtime environment. A local
                # instance's workers inherit them from this process, and there a runtime
                # environment only added Ray's set-up of it (about 1 s of a 12 s study).
                env_vars = {
                    k: os.environ[k]
                    for k in ("MUJOCO_GL", "PYOPENGL_PLATFORM", "PYNPUT_BACKEND")
                    if k in os.environ
                }
                if env_vars:
                    kwargs["runtime_env"] = {"env_vars": env_vars}
            try:
                ray.init(address=address, **kwargs)
            except (ConnectionError, RuntimeError, ValueError) as exc:
                self._close_reaper()
                raise InvalidConfig(f"cannot reach a Ray cluster at {address!r}: {exc}") from exc
            except BaseException:
                self._close_reaper()
                raise
            self._started = True

    def cluster_cpus(self) -> int:
        """CPUs of the Ray cluster."""
        return max(1, int(self._ray.cluster_resources().get("CPU", 1)))

    def worker_pids(self) -> list[int]:
        """Process ids of the actors as they started (for tests and diagnostics)."""
        return list(self._pids)

    def run(self, episodes: Sequence[EpisodeSpec]) -> Iterator[tuple[int, EpisodeResult]]:
        """Yield ``(index, (row, trace))`` as episodes finish (see :class:`Executor`)."""
        if not episodes:
            return
        ray = self._ray
        cpus = self.cluster_cpus()
        n = self.workers if self.workers is not None else cpus
        if n > cpus and not self.force:
            logger.warning("%d Ray workers capped at %d, the cluster's CPUs", n, cpus)
            n = cpus
        n = min(n, len(episodes))
        self.last_workers = n
        actor_cls = ray.remote(num_cpus=1, max_restarts=-1, max_task_retries=-1)(_EpisodeActor)
        self._actors = [actor_cls.remote() for _ in range(n)]
        self._pids = list(ray.get([a.pid.remote() for a in self._actors]))
        # Ray's own ActorPool hands each actor the next episode as it finishes one.
        pool = ray.util.ActorPool(self._actors)
        jobs = list(enumerate(episodes))
        try:
            yield from pool.map_unordered(lambda actor, job: actor.run.remote(*job), jobs)
        finally:
            self._kill_actors()

    def _kill_actors(self) -> None:
        for actor in self._actors:
            try:
                self._ray.kill(actor)
            except Exception:  # an actor already gone: nothing to release
                logger.debug("actor already gone", exc_info=True)
        self._actors = []

    def close(self) -> None:
        """Kill the actors; shut Ray down if this executor started it (and end whatever of
        its processes Ray leaves running)."""
        self._kill_actors()
        if self._started and self._ray.is_initialized():
            self._ray.shutdown()
        self._started = False
        self._close_reaper()

    def _close_reaper(self) -> None:
        reaper, self._reaper = self._reaper, None
        if reaper is not None:
            reaper.close()


def _probe(address: str, timeout_s: float = 5.0) -> None:
    """Fail fast, with a clear message, if ``HOST:PORT`` (or ``ray://HOST:PORT``) is closed."""
    import socket

    if address == "auto":
        return  # Ray answers at once when no local cluster runs
    host, sep, port = address.removeprefix("ray://").rpartition(":")
    if not sep or not port.isdigit() or not host:
        raise InvalidConfig(f"--address {address!r}: give auto, HOST:PORT or ray://HOST:PORT")
    try:
        with socket.create_connection((host, int(port)), timeout=timeout_s):
            pass
    except OSError as exc:
        raise InvalidConfig(
            f"cannot reach a Ray cluster at {address} ({exc.strerror or exc}); start one with "
            "`ray start --head` (docs/study.md)"
        ) from exc


class _EpisodeActor:
    """A Ray actor: a worker process whose env cache lives as long as the actor."""

    def run(self, index: int, spec: EpisodeSpec) -> tuple[int, EpisodeResult]:
        return index, run_episode(spec)

    def pid(self) -> int:
        return os.getpid()


def make_executor(
    name: str = "process",
    *,
    workers: int | None = None,
    address: str | None = None,
    force: bool = False,
) -> Executor:
    """The executor called ``name`` (one of :data:`EXECUTORS`).

    Raises:
        UnknownName: for another name.
        InvalidConfig: for ``address`` with the process pool, or Ray missing.
    """
    if name == "process":
        if address is not None:
            raise InvalidConfig("--address is for --executor ray; the process pool is local")
        return LocalExecutor(1 if workers is None else workers, force=force)
    if name == "ray":
        return RayExecutor(workers, address=address, force=force)
    raise unknown_name("executor", name, EXECUTORS)
