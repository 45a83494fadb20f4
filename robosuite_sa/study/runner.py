"""The study runner: a paired design over simulated participants, in worker processes.

Every participant runs every condition (task variant x mode) once, in an order shuffled per
participant. A participant's episodes of one task variant share the env seed (same
placements and intent: salt or pepper, spoon or fork) and the operator's noise seed across
modes, so the pairs compare like with like (common random numbers). Everything follows from
``StudySpec.seed`` through :class:`numpy.random.SeedSequence`, so the same seed gives the same
rows in any number of workers; rows are sorted by participant, condition and mode.
"""

from __future__ import annotations

import logging
import time
import zlib
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Any

import numpy as np

from robosuite_sa.assist.config import MODES
from robosuite_sa.checks import check_int, check_seed
from robosuite_sa.errors import DiskFull, InvalidConfig, RobosuiteSAError, unknown_name
from robosuite_sa.operators.participant_model import OperatorParams, ParticipantDistribution
from robosuite_sa.study.executor import Executor, LocalExecutor, WorkerDied
from robosuite_sa.study.participant_episode import ARMS, Arm, EpisodeSpec, EpisodeTrace

if TYPE_CHECKING:
    from robosuite_sa.study.journal import StudyJournal

__all__ = [
    "ARMS",
    "STUDIES",
    "Arm",
    "Condition",
    "StudyInterrupted",
    "StudyResult",
    "StudySpec",
    "build_episodes",
    "condition_key",
    "participant_params",
    "participant_seed",
    "run_studies",
    "run_study",
    "study_preset",
]

logger = logging.getLogger(__name__)

KITCHEN_TASKS = ("Seasoning", "Drink", "Utensil")
STUDIES = ("study1", "study2")


@dataclass(frozen=True)
class Condition:
    """One task variant: the env and its options (e.g. ReachCube layout 1)."""

    label: str
    task: str
    env_options: tuple[tuple[str, Any], ...] = ()


@dataclass(frozen=True, kw_only=True)
class StudySpec:
    """A study: conditions, modes, participants and how they are drawn.

    Attributes:
        name: label in the outputs.
        conditions: the task variants every participant runs.
        modes: the assistance modes every participant runs on every variant.
        participants: number of simulated participants.
        seed: the master seed.
        horizon: control steps per episode at most.
        preset: AssistConfig preset.
        distribution: where the participants' parameters come from.
        participants_fixed: per participant, the parameters pinned for them (a fitted
            participant of ``robosuite-sa-study --participants-from``); the others are drawn
            from ``distribution`` as before (:func:`participant_params`).
        record_dir: write every episode in the collection format under this directory
            (``--record``; :mod:`robosuite_sa.study.record`); None: nothing is recorded.
        arm: the arm and robot every participant steers (:class:`Arm`; :data:`ARMS`).
    """

    name: str
    conditions: tuple[Condition, ...]
    modes: tuple[str, ...]
    participants: int
    seed: int = 0
    horizon: int = 1000
    preset: str = "paper"
    distribution: ParticipantDistribution = field(default_factory=ParticipantDistribution)
    participants_fixed: tuple[tuple[tuple[str, float], ...], ...] = ()
    record_dir: str | None = None
    arm: Arm = field(default_factory=Arm)

    def __post_init__(self) -> None:
        for name in ("participants", "horizon"):
            check_int(name, getattr(self, name), 1)
        check_seed(self.seed)
        if not self.conditions or not self.modes:
            raise InvalidConfig("a study needs at least one condition and one mode")
        for mode in self.modes:
            if mode not in MODES:
                raise unknown_name("mode", mode, MODES)
        _refuse_duplicates("modes", self.modes)
        _refuse_duplicates("conditions", [c.label for c in self.conditions])
        _check_participants_fixed(self)


def _refuse_duplicates(field: str, names: Sequence[str]) -> None:
    """InvalidConfig naming the names given more than once (a mode run twice is no pair)."""
    seen: set[str] = set()
    twice = []
    for name in names:
        if name.lower() in seen and name not in twice:
            twice.append(name)
        seen.add(name.lower())
    if twice:
        raise InvalidConfig(f"`{field}` gives {', '.join(map(repr, twice))} twice; give each once")


def _check_participants_fixed(spec: StudySpec) -> None:
    """As many pinned participants as the study has (or none), each naming known fields."""
    if spec.participants_fixed and spec.participants > len(spec.participants_fixed):
        raise InvalidConfig(
            f"`participants` is {spec.participants} but only {len(spec.participants_fixed)} "
            "participants are given (--participants-from)"
        )
    for pinned in spec.participants_fixed:
        ParticipantDistribution(fixed=tuple(pinned))  # unknown field names fail here


def participant_seed(seed: int, p: int, *stream: int) -> np.random.SeedSequence:
    """The seeds of participant ``p``'s ``stream`` under the master ``seed``.

    ``SeedSequence(seed, spawn_key=(p, *stream))``: every random number of a study comes from
    one of these, each stream named by the entries after ``p``:

    - ``(0,)``: the participant's parameters (:func:`participant_params`);
    - ``(1,)``: their order of conditions (:func:`build_episodes`);
    - ``(2, condition_key(label))``: a condition's env and operator seeds, the same in every
      mode (:func:`build_episodes`);
    - ``(3, condition_key(task), k)``: a session's practice trials
      (:data:`robosuite_sa.session.design.PRACTICE_KEY`).

    Never change this recipe, its streams or their numbers: every study, sweep and session
    already run drew its participants, orders and placements from it, so a change gives the
    same seed other episodes. Committed results would no longer reproduce, and ``--resume``
    would refuse every journal written before (its episodes' seeds differ).
    """
    return np.random.SeedSequence(seed, spawn_key=(p, *stream))


def participant_params(spec: StudySpec, p: int) -> OperatorParams:
    """Participant ``p``'s parameters.

    Drawn from ``spec.distribution`` with the generator of ``SeedSequence(seed, spawn_key=(p,
    0))``; a participant of ``spec.participants_fixed`` (a fitted one) has its fields pinned
    and the others drawn as they would be for participant ``p`` (the draws keep their order,
    and the slow radius its stability floor under the pinned delay and thumb lag).
    """
    rng = np.random.default_rng(participant_seed(spec.seed, p, 0))
    speed = spec.arm.speed
    if not spec.participants_fixed:
        return spec.distribution.sample(rng, arm_speed=speed)
    pinned = {**dict(spec.distribution.fixed), **dict(spec.participants_fixed[p])}
    pinned_dist = replace(spec.distribution, fixed=tuple(sorted(pinned.items())))
    return pinned_dist.sample(rng, arm_speed=speed)


def study_preset(
    name: str,
    *,
    participants: int | None = None,
    tasks: Sequence[str] | None = None,
    modes: Sequence[str] | None = None,
    **kwargs: Any,
) -> StudySpec:
    """The paper's studies.

    - ``study1``: ReachCube in its three layouts, ``teleop`` (no assistance), ``learning``
      (no interface) and ``communication`` (interface), 10 participants (the in-person
      study).
    - ``study2``: Seasoning, Drink and Utensil in ``teleop``, ``learning``,
      ``communication`` and ``aligned``, 12 participants.

    ``teleop`` is the reference every claim of help is measured against.

    ``tasks`` filters the conditions by task name (or condition label, e.g. ``ReachCube/1``).
    """
    if name == "study1":
        conditions = tuple(
            Condition(f"ReachCube/{i}", "ReachCube", (("layout", i),)) for i in range(3)
        )
        default_modes, default_n = ("teleop", "learning", "communication"), 10
    elif name == "study2":
        conditions = tuple(Condition(t, t) for t in KITCHEN_TASKS)
        default_modes, default_n = ("teleop", "learning", "communication", "aligned"), 12
    else:
        raise unknown_name("study", name, STUDIES)
    if isinstance(tasks, str) or isinstance(modes, str):
        field, value = ("tasks", tasks) if isinstance(tasks, str) else ("modes", modes)
        raise InvalidConfig(f"`{field}` must be a list of names, got the string {value!r}")
    if tasks:
        allowed = list(dict.fromkeys([c.task for c in conditions] + [c.label for c in conditions]))
        for t in tasks:
            if not isinstance(t, str) or t.lower() not in {a.lower() for a in allowed}:
                raise unknown_name(f"task of {name}", t, allowed)
        _refuse_duplicates("tasks", tasks)
        _refuse_overlaps(tasks, conditions)
        wanted = {t.lower() for t in tasks}
        conditions = tuple(
            c for c in conditions if c.task.lower() in wanted or c.label.lower() in wanted
        )
    return StudySpec(
        name=name,
        conditions=conditions,
        modes=tuple(modes) if modes else default_modes,
        participants=participants if participants is not None else default_n,
        **kwargs,
    )


def _refuse_overlaps(tasks: Sequence[str], conditions: Sequence[Condition]) -> None:
    """InvalidConfig for a task variant given beside its whole task (``ReachCube ReachCube/1``)."""
    whole = {t.lower() for t in tasks}
    for t in tasks:
        for c in conditions:
            if (
                c.label.lower() == t.lower()
                and c.task.lower() != t.lower()
                and c.task.lower() in whole
            ):
                raise InvalidConfig(
                    f"`tasks` gives {t!r} and {c.task!r}, which already holds it; give one"
                )


def condition_key(label: str) -> int:
    """A stable 32-bit key of a condition's label (CRC-32 of its UTF-8 bytes), for seeding."""
    return zlib.crc32(label.encode("utf-8"))


def build_episodes(spec: StudySpec) -> list[EpisodeSpec]:
    """Every participant x condition x mode, with seeds and the participant's order.

    Participant ``p`` draws its parameters from ``SeedSequence(seed, spawn_key=(p, 0))`` and
    its condition order from ``(p, 1)``; the env and operator seeds of a condition come from
    ``(p, 2, condition_key(label))``, keyed by the condition's label, not its position, and do
    not depend on the mode: a study run on a subset of tasks (``--tasks Utensil``) or modes
    reproduces the full study's episodes of that subset.
    """
    episodes: list[EpisodeSpec] = []
    cells = [(c, m) for c in range(len(spec.conditions)) for m in spec.modes]
    for p in range(spec.participants):
        params = participant_params(spec, p)
        order = np.random.default_rng(participant_seed(spec.seed, p, 1)).permutation(len(cells))
        position = {int(cell): i for i, cell in enumerate(order)}
        for idx, (c, mode) in enumerate(cells):
            cond = spec.conditions[c]
            seeds = participant_seed(spec.seed, p, 2, condition_key(cond.label)).generate_state(2)
            episodes.append(
                EpisodeSpec(
                    participant=p,
                    task=cond.task,
                    condition=cond.label,
                    env_options=cond.env_options,
                    mode=mode,
                    order=position[idx],
                    env_seed=int(seeds[0]),
                    operator_seed=int(seeds[1]),
                    params=params,
                    horizon=spec.horizon,
                    preset=spec.preset,
                    arm=spec.arm,
                )
            )
    return [_with_record(spec, ep) for ep in episodes] if spec.record_dir else episodes


def _with_record(spec: StudySpec, ep: EpisodeSpec) -> EpisodeSpec:
    """``ep`` with the file it is recorded to (``spec.record_dir``; see study.record)."""
    import dataclasses

    from robosuite_sa.study.record import record_path

    assert spec.record_dir is not None
    path = record_path(spec.record_dir, spec.name, ep)
    return dataclasses.replace(ep, record_to=str(path), study=spec.name)


@dataclass
class StudyResult:
    """Rows (one per episode, sorted), traces (same order), participants and timing.

    ``wall_time_s`` is this run's: after a resume it covers only the ``episodes_run``
    episodes run in it (the others were read from the journal).
    """

    spec: StudySpec
    rows: list[dict[str, Any]]
    traces: list[EpisodeTrace]
    participants: list[OperatorParams]
    wall_time_s: float
    workers: int
    executor: str = "process"
    episodes_run: int | None = None  # None: every episode of ``rows`` ran in this run


def _sort_key(row: dict[str, Any], spec: StudySpec) -> tuple[int, int, int]:
    labels = [c.label for c in spec.conditions]
    return (row["participant"], labels.index(row["condition"]), spec.modes.index(row["mode"]))


def run_study(
    spec: StudySpec,
    *,
    workers: int = 1,
    progress: bool = True,
    on_episode: Callable[[dict[str, Any]], None] | None = None,
    executor: Executor | None = None,
    journal: StudyJournal | None = None,
) -> StudyResult:
    """Run every episode of ``spec``, in ``workers`` processes (1: in this process).

    Episodes are submitted in the participants' randomised orders; each worker keeps one env
    per task. A tqdm bar counts finished episodes unless ``progress`` is False.

    Args:
        spec: the study.
        workers: local processes (ignored when ``executor`` is given).
        progress: show a tqdm bar.
        on_episode: called with each new episode's row as it finishes.
        executor: where episodes run (default: :class:`LocalExecutor` of ``workers``).
        journal: the durable record: episodes already in it are skipped, each new one is
            appended as it finishes, and the result is read from it.

    Raises:
        StudyInterrupted: on Ctrl-C (or SIGTERM raised as KeyboardInterrupt), a dead worker or
            a full disk (:class:`~robosuite_sa.errors.DiskFull`) while a journal records the
            study; every finished episode is in it, and ``__cause__`` says which it was.
    """
    return run_studies(
        [spec],
        workers=workers,
        progress=progress,
        on_episode=on_episode,
        executor=executor,
        journal=journal,
    )[0]


class StudyInterrupted(RobosuiteSAError, RuntimeError):
    """A journalled study stopped early; ``saved`` of ``total`` episodes are on disk."""

    def __init__(self, message: str, *, saved: int, total: int) -> None:
        super().__init__(message)
        self.saved = saved
        self.total = total


def run_studies(
    specs: Sequence[StudySpec],
    *,
    workers: int = 1,
    progress: bool = True,
    on_episode: Callable[[dict[str, Any]], None] | None = None,
    executor: Executor | None = None,
    journal: StudyJournal | None = None,
) -> list[StudyResult]:
    """Run several studies' episodes through one executor (a sweep's cells), one result each.

    See :func:`run_study` for the arguments. Study names must differ (they key the journal).
    """
    from tqdm import tqdm

    names = [s.name for s in specs]
    if len(set(names)) != len(names):
        raise InvalidConfig(f"study names must differ, got {names}")
    own_executor = executor is None
    if executor is None:
        executor = LocalExecutor(workers)
    jobs = _jobs(specs)
    todo = jobs
    if journal is not None:
        for _, key, ep in jobs:
            journal.check(key, ep)
        todo = [j for j in jobs if j[1] not in journal.done]
    started = time.perf_counter()
    bar = tqdm(
        total=len(jobs),
        initial=len(jobs) - len(todo),
        desc=specs[0].name if len(specs) == 1 else "studies",
        unit="ep",
        disable=not progress,
    )
    try:
        fresh = _run_jobs(executor, todo, journal, on_episode, bar.update)
    except (KeyboardInterrupt, WorkerDied, DiskFull) as exc:
        if journal is None:
            raise
        saved = sum(1 for _, key, _ in jobs if key in journal.done)
        cause = {KeyboardInterrupt: "interrupted", WorkerDied: "a worker died"}.get(
            type(exc), str(exc).split(":")[0]
        )
        raise StudyInterrupted(
            f"{cause}: {saved} of {len(jobs)} episodes are saved in {journal.path}",
            saved=saved,
            total=len(jobs),
        ) from exc
    finally:
        bar.close()
        if own_executor:
            executor.close()
    wall = time.perf_counter() - started
    ran = [sum(1 for kk, _, _ in todo if kk == k) for k in range(len(specs))]
    return [
        _study_result(k, spec, jobs, journal, fresh, wall, executor, ran[k])
        for k, spec in enumerate(specs)
    ]


#: One episode to run: the index of its study, its journal key, its spec.
_Job = tuple[int, str, EpisodeSpec]


def _jobs(specs: Sequence[StudySpec]) -> list[_Job]:
    """Every study's episodes, each study's in its order of runs."""
    from robosuite_sa.study.journal import episode_key

    jobs: list[_Job] = []
    for k, spec in enumerate(specs):
        for ep in sorted(build_episodes(spec), key=lambda e: (e.order, e.participant)):
            jobs.append((k, episode_key(spec.name, ep), ep))
    return jobs


def _run_jobs(
    executor: Executor,
    todo: Sequence[_Job],
    journal: StudyJournal | None,
    on_episode: Callable[[dict[str, Any]], None] | None,
    tick: Callable[[], Any],
) -> dict[str, tuple[dict[str, Any], EpisodeTrace]]:
    """Run ``todo`` and keep each result: in the journal if any, else in the dict returned."""
    fresh: dict[str, tuple[dict[str, Any], EpisodeTrace]] = {}
    for i, (row, trace) in executor.run([ep for _, _, ep in todo]):
        _, key, ep = todo[i]
        if journal is not None:
            journal.append(key, ep, row, trace)
        else:
            fresh[key] = (row, trace)
        if on_episode is not None:
            on_episode(row)
        tick()
    return fresh


def _study_result(
    k: int,
    spec: StudySpec,
    jobs: Sequence[_Job],
    journal: StudyJournal | None,
    fresh: dict[str, tuple[dict[str, Any], EpisodeTrace]],
    wall: float,
    executor: Executor,
    ran: int,
) -> StudyResult:
    """Study ``k``'s rows and traces (from the journal if any, else ``fresh``), sorted."""
    from robosuite_sa.study.journal import trace_from_entry

    mine: list[tuple[dict[str, Any], EpisodeTrace]] = []
    for kk, key, _ in jobs:
        if kk != k:
            continue
        if journal is not None:
            entry = journal.done[key]
            mine.append((entry["row"], trace_from_entry(entry)))
        else:
            mine.append(fresh[key])
    mine.sort(key=lambda rt: _sort_key(rt[0], spec))
    params = [participant_params(spec, p) for p in range(spec.participants)]
    logger.info("%s: %d episodes in %.1f s", spec.name, len(mine), wall)
    return StudyResult(
        spec=spec,
        rows=[r for r, _ in mine],
        traces=[t for _, t in mine],
        participants=params,
        wall_time_s=wall,
        workers=executor.workers or getattr(executor, "last_workers", 0),
        executor=executor.name,
        episodes_run=ran,
    )
