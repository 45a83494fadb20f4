"""robosuite-sa-study: the paper's user studies with simulated participants, headless.

``robosuite-sa-study study2 --workers 2 --out out/study2`` runs Study 2 (Seasoning, Drink,
Utensil; learning, communication, aligned; 12 participants) and writes episodes.csv,
summary.json, total_inputs.png, input_magnitude_over_time.png and report.md.
``study1`` runs ReachCube's three layouts with and without the interface (10 participants).
``sweep`` runs the sensitivity sweep over two operator parameters (docs/study.md).
Every finished episode is appended to ``OUT/episodes.jsonl`` as it ends; after a crash, a kill
(``kill -9`` included: the workers end with the study), Ctrl-C or a full disk,
``robosuite-sa-study --resume OUT`` finishes the rest. ``--executor ray`` runs the episodes on a
Ray cluster (``pip install 'robosuite-sa[ray]'``).

Exit status: 0 done; 1 a worker died; 2 a bad option, output directory or file to resume
(nothing run); 74 no space left on the disk; 130 interrupted (Ctrl-C or SIGTERM). In every case
but 2 the finished episodes are kept and ``--resume OUT`` finishes the study.
"""

from __future__ import annotations

import argparse
import logging
import os
import shutil
import signal
import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, NoReturn

from robosuite_sa.assist.config import MODES, PRESETS
from robosuite_sa.checks import check_seed
from robosuite_sa.errors import (
    EXIT_NO_SPACE,
    DiskFull,
    InvalidConfig,
    RobosuiteSAError,
    disk_full,
    is_no_space,
    unknown_name,
)
from robosuite_sa.scripts._common import (
    configure_logging,
    path_argument,
    resolve_name,
    skip_final_collection,
)

if TYPE_CHECKING:
    from robosuite_sa.study.executor import Executor
    from robosuite_sa.study.journal import StudyJournal

__all__ = ["main", "parse_args"]

logger = logging.getLogger(__name__)


_STUDY_OUTPUTS = (
    "episodes.csv",
    "summary.json",
    "total_inputs.png",
    "input_magnitude_over_time.png",
    "report.md",
)
_SWEEP_OUTPUTS = ("sweep.csv", "sweep.json", "sweep.png", "sweep.md")
#: Options that define what runs; with --resume they come from OUT/run.json.
_RUN_OPTIONS = (
    "study",
    "participants",
    "tasks",
    "modes",
    "seed",
    "horizon",
    "preset",
    "grid",
    "arm",
)


def _parser() -> argparse.ArgumentParser:
    from robosuite_sa.study.executor import EXECUTORS
    from robosuite_sa.study.sweep import DEFAULT_MODES, DEFAULT_PARTICIPANTS, DEFAULT_TASKS

    parser = argparse.ArgumentParser(prog="robosuite-sa-study", description=__doc__.split("\n")[0])
    parser.add_argument(
        "study", nargs="?", choices=("study1", "study2", "sweep"), help="what to run"
    )
    # the sweep's defaults named from where they are defined, so the help cannot drift from them
    parser.add_argument(
        "--participants",
        type=int,
        default=None,
        help=f"simulated participants (default: the study's; the sweep's {DEFAULT_PARTICIPANTS})",
    )
    sweep_tasks, sweep_modes = " ".join(DEFAULT_TASKS), " ".join(DEFAULT_MODES)
    parser.add_argument(
        "--tasks",
        nargs="+",
        default=None,
        help=f"task names (or ReachCube/1; default: the study's; the sweep's {sweep_tasks})",
    )
    parser.add_argument(
        "--modes",
        nargs="+",
        default=None,
        help=f"of {', '.join(MODES)} (default: the study's; the sweep's {sweep_modes})",
    )
    parser.add_argument("--seed", type=int, default=None, help="master seed (default 0)")
    parser.add_argument("--out", type=path_argument, default=None, help="output directory")
    parser.add_argument(
        "--resume", type=path_argument, default=None, metavar="OUT", help="finish the study in OUT"
    )
    parser.add_argument(
        "--executor", default="process", help=f"one of {', '.join(EXECUTORS)} (default process)"
    )
    parser.add_argument(
        "--address", default=None, help="ray: auto or HOST:PORT of a running cluster"
    )
    parser.add_argument(
        "--workers",
        type=int,
        default=None,
        help="worker processes (default 1) or Ray actors (default: the cluster's CPUs)",
    )
    parser.add_argument("--force-workers", action="store_true", help="allow more workers than CPUs")
    parser.add_argument("--horizon", type=int, default=None, help="control steps at most")
    parser.add_argument("--preset", default=None, help=f"one of {', '.join(PRESETS)}")
    parser.add_argument(
        "--arm",
        default=None,
        help="sim (robosuite's Panda at its own speed; default) or paper (the paper's real "
        "robot as its logs show it: 0.031 m/s per unit of stick, the robot up to 3.3 times a "
        "full push, its belief rising as the logged one; docs/people.md)",
    )
    parser.add_argument("--no-progress", action="store_true", help="no tqdm bar")
    parser.add_argument(
        "--grid",
        nargs="+",
        default=None,
        metavar="FIELD=V1,V2,...",
        help="sweep: two operator parameters and their values (default "
        + " ".join(_default_grid())
        + ")",
    )
    _add_fit_arguments(parser)
    return parser


def _add_fit_arguments(parser: argparse.ArgumentParser) -> None:
    """``--record`` and ``--participants-from`` (issue 20: the fitting's data and its result)."""
    parser.add_argument(
        "--record",
        action="store_true",
        default=None,
        help="write every episode in the collection format under OUT/recorded/ "
        "(robosuite-sa-fit reads it)",
    )
    parser.add_argument(
        "--participants-from",
        type=Path,
        default=None,
        metavar="FILE",
        help="run the participants of FILE (robosuite-sa-fit's participants.json) instead of "
        "drawing them",
    )
    parser.add_argument(
        "--population",
        default=None,
        metavar="NAME|FILE",
        help="draw the participants from this population: default (the package's draws), "
        "people (fitted to the paper's Study 1 participants, docs/people.md) or a population "
        "file (robosuite-sa-fit's population.json)",
    )


class _Where:
    """How the checks name a value: ``--seed`` on the command line, ``OUT/run.json: `seed```
    when ``--resume OUT`` read it from the run file."""

    def __init__(self, parser: argparse.ArgumentParser, run_file: Path | None) -> None:
        self.parser = parser
        self.run_file = run_file

    def __call__(self, name: str) -> str:
        return f"--{name}" if self.run_file is None else f"`{name}`"

    def error(self, message: str) -> NoReturn:
        """Exit 2 with ``message``, after the run file's name when it comes from there."""
        prefix = "" if self.run_file is None else f"{self.run_file}: "
        self.parser.error(prefix + message)


def parse_args(argv: Sequence[str] | None = None) -> argparse.Namespace:
    """Parse and check the command line; every bad value exits 2 with the allowed ones.

    With ``--resume OUT`` the study's options come from ``OUT/run.json`` (only the executor
    options may be given), checked as the command line's are; a bad one is named by the file
    and its field. ``args.run`` holds the options that define the run, ``args.specs`` the
    checked studies (one per sweep cell) and ``args.outputs`` the files to be written.
    """
    from robosuite_sa.study.executor import EXECUTORS

    parser = _parser()
    args = parser.parse_args(argv)
    args.executor = resolve_name(parser, "executor", args.executor, EXECUTORS)
    where = _Where(parser, None)
    if args.resume is not None:
        where = _take_run_options(parser, args)
        _take_fit_options(where, args)
    elif args.study is None:
        parser.error("give the study (study1, study2 or sweep), or --resume OUT")
    _check_numbers(where, args)
    args.preset = _resolve(where, "preset", args.preset or "paper", PRESETS)
    from robosuite_sa.study.runner import ARMS

    args.arm = _resolve(where, "arm", args.arm or "sim", tuple(ARMS))
    if args.study == "sweep" and args.arm != "sim":
        where.error(f"{where('arm')} is for study1 and study2")
    if args.modes:
        args.modes = [_resolve(where, "mode", m, MODES) for m in args.modes]
        _refuse_twice(where, "modes", args.modes)
    if args.tasks:
        _refuse_twice(where, "tasks", args.tasks)
    if args.study == "sweep":
        args.grid = _grid_strings(where, args.grid)
    elif args.grid is not None:
        where.error(f"{where('grid')} is for the sweep")
    if args.out is None:
        args.out = Path("out") / args.study
    args.run = {k: getattr(args, k) for k in _RUN_OPTIONS}
    args.run.update(_fit_run_options(where, args))
    if args.study == "sweep" and args.modes is not None and len(args.modes) < 2:
        where.error(f"the sweep compares two modes: give {where('modes')} A B")
    try:
        args.specs = _specs(args)
    except RobosuiteSAError as exc:
        where.error(str(exc))
    args.outputs = _SWEEP_OUTPUTS if args.study == "sweep" else _STUDY_OUTPUTS
    return args


def _resolve(where: _Where, kind: str, value: str, allowed: Sequence[str]) -> str:
    """``value`` matched case-insensitively against ``allowed``, else exit listing them."""
    for name in allowed:
        if name.lower() == value.lower():
            return name
    where.error(str(unknown_name(kind, value, allowed)))


def _refuse_twice(where: _Where, field: str, names: Sequence[str]) -> None:
    """Exit naming the names given twice (case-insensitively): a mode run twice is no pair, a
    sweep of a mode against itself has no test."""
    seen: set[str] = set()
    twice: list[str] = []
    for name in names:
        if name.lower() in seen and name not in twice:
            twice.append(name)
        seen.add(name.lower())
    if twice:
        where.error(f"{where(field)} gives {', '.join(twice)} twice; give each once")


def _check_numbers(where: _Where, args: argparse.Namespace) -> None:
    """The counts, the seed and the horizon in range (seed and horizon defaulted)."""
    if args.participants is not None and args.participants < 1:
        where.error(f"{where('participants')} must be at least 1, got {args.participants}")
    if args.workers is not None and args.workers < 1:
        where.parser.error(f"--workers must be at least 1, got {args.workers}")
    if args.address is not None and args.executor != "ray":
        where.parser.error("--address is for --executor ray")
    if args.seed is None:
        args.seed = 0
    try:
        check_seed(args.seed, where("seed"))
    except InvalidConfig as exc:
        where.error(str(exc))
    if args.horizon is None:
        args.horizon = 1000
    if args.horizon < 1:
        where.error(f"{where('horizon')} must be at least 1, got {args.horizon}")


#: What each option of ``run.json`` holds: ``int``, ``str``, or ``list`` (of strings).
_RUN_KINDS = {
    "study": "str",
    "participants": "int",
    "tasks": "list",
    "modes": "list",
    "seed": "int",
    "horizon": "int",
    "preset": "str",
    "grid": "list",
    "arm": "str",
}


def _take_run_options(parser: argparse.ArgumentParser, args: argparse.Namespace) -> _Where:
    """``--resume OUT``: the study's options from ``OUT/run.json``, none given beside it, each
    of the kind the command line gives (a hand-edited file fails naming the field)."""
    from robosuite_sa.study.journal import RUN_FILE, read_run

    given = [
        f"--{k}" if k != "study" else "the study"
        for k in _RUN_OPTIONS
        if getattr(args, k) is not None
    ]
    if given or args.out is not None:
        parser.error(
            f"--resume takes the study's options from {args.resume}/run.json; do not give "
            f"{', '.join(given + (['--out'] if args.out is not None else []))}"
        )
    if not args.resume.is_dir():
        parser.error(f"--resume {args.resume}: no such directory")
    try:
        run = read_run(args.resume)
    except InvalidConfig as exc:
        parser.error(f"--resume {args.resume}: {exc}")
    where = _Where(parser, args.resume / RUN_FILE)
    if run.get("study") not in ("study1", "study2", "sweep"):
        where.error(f"`study` must be study1, study2 or sweep, got {run.get('study')!r}")
    for k in _RUN_OPTIONS:
        value = run.get(k)
        if value is not None and not _of_kind(value, _RUN_KINDS[k]):
            what = {"int": "an integer", "str": "a string", "list": "a list of strings"}
            got = f"the string {value!r}" if isinstance(value, str) else repr(value)
            where.error(f"`{k}` must be {what[_RUN_KINDS[k]]}, got {got}")
        setattr(args, k, value)
    args.out = args.resume
    return where


def _take_fit_options(where: _Where, args: argparse.Namespace) -> None:
    """``--resume OUT``: ``--record`` and ``--participants-from`` from ``OUT/run.json``, checked
    as the other options are (a hand-edited field fails naming it)."""
    from robosuite_sa.study.journal import read_run

    if args.record is not None or args.participants_from is not None or args.population:
        where.parser.error(
            f"--resume takes the study's options from {args.resume}/run.json; do not give "
            "--record, --participants-from or --population"
        )
    run = read_run(args.resume)
    args.record = run.get("record")
    population = run.get("population")
    if population is not None:
        if not (isinstance(population, dict) and isinstance(population.get("name"), str)):
            where.error(
                f"`population` must be an object with the string `name`, got {population!r}"
            )
        args.population = population.get("path") or population["name"]
        if "sha256" in population and _file_digest(Path(args.population)) != population["sha256"]:
            where.error(
                f"{args.population} changed or went since the run started (its participants "
                "would differ); restore it or start a new --out"
            )
    if args.record is not None and not isinstance(args.record, bool):
        where.error(f"`record` must be true or false, got {args.record!r}")
    fitted = run.get("participants_from")
    if fitted is None:
        return
    if not (
        isinstance(fitted, dict)
        and isinstance(fitted.get("path"), str)
        and isinstance(fitted.get("sha256"), str)
    ):
        where.error(
            "`participants_from` must be an object with the strings `path` and `sha256`, "
            f"got {fitted!r}"
        )
    args.participants_from = Path(fitted["path"])
    if _file_digest(args.participants_from) != fitted["sha256"]:
        where.error(
            f"{args.participants_from} changed or went since the run started (its participants "
            "would differ); restore it or start a new --out"
        )


def _fit_run_options(where: _Where, args: argparse.Namespace) -> dict:
    """The run options of ``--record`` and ``--participants-from``, when given (a run.json
    without them is an older run's, which resumes as before)."""
    extra: dict = {}
    if (args.record or args.participants_from is not None or args.population) and (
        args.study == "sweep"
    ):
        where.error("--record, --participants-from and --population are for study1 and study2")
    if args.record:
        extra["record"] = True
    if args.population:
        extra["population"] = _population_option(where, args)
    if args.participants_from is not None:
        from robosuite_sa.fit.participants import load_participants

        try:
            args.fitted = load_participants(args.participants_from)
        except RobosuiteSAError as exc:
            where.error(f"--participants-from {args.participants_from}: {exc}")
        if args.participants is None:
            args.participants = len(args.fitted)
            args.run["participants"] = args.participants
        extra["participants_from"] = {
            "path": str(args.participants_from.resolve()),
            "sha256": _file_digest(args.participants_from),
        }
    return extra


def _population_option(where: _Where, args: argparse.Namespace) -> dict:
    """``--population NAME|FILE``: ``args.distribution`` and what run.json records of it."""
    from robosuite_sa.operators.populations import population_from

    value = str(args.population)
    try:
        args.distribution, path = population_from(value)
    except RobosuiteSAError as exc:
        where.error(f"{where('population')} {value}: {exc}")
    if path is None:
        return {"name": value.lower()}
    path = path.resolve()
    return {"name": path.stem, "path": str(path), "sha256": _file_digest(path)}


def _file_digest(path: Path) -> str:
    import hashlib

    try:
        return hashlib.sha256(path.read_bytes()).hexdigest()
    except OSError:
        return ""


def _of_kind(value: Any, kind: str) -> bool:
    if kind == "int":
        return isinstance(value, int) and not isinstance(value, bool)
    if kind == "str":
        return isinstance(value, str)
    return isinstance(value, list) and all(isinstance(v, str) for v in value)


def _grid_strings(where: _Where, spec: Sequence[str] | None) -> list[str]:
    """``--grid`` checked (fields known, values numbers in the field's range), as given."""
    from dataclasses import fields

    from robosuite_sa.operators.participant_model import OperatorParams

    if not spec:
        return _default_grid()
    allowed = sorted(f.name for f in fields(OperatorParams))
    grid = where("grid")
    seen: set[str] = set()
    for item in spec:
        name, eq, values = item.partition("=")
        if not eq:
            where.error(f"{grid} {item!r}: expected FIELD=V1,V2,... (e.g. rationality=5,20,80)")
        if name not in allowed:
            where.error(
                f"{grid}: unknown operator parameter {name!r}; allowed: " + ", ".join(allowed)
            )
        if name in seen:
            where.error(f"{grid}: {name} is given twice")
        seen.add(name)
        parts = [v.strip() for v in values.split(",")]
        if not values.strip() or any(not v for v in parts):
            where.error(f"{grid} {item!r}: give one or more numbers after '=', comma-separated")
        numbers: list[float] = []
        for v in parts:
            try:
                x = float(v)
            except ValueError:
                where.error(f"{grid} {item!r}: {v!r} is not a number")
            if x in numbers:
                where.error(f"{grid} {item!r}: {v} is given twice (one cell each)")
            numbers.append(x)
            try:
                OperatorParams(**{name: x})
            except InvalidConfig as exc:
                where.error(f"{grid} {item!r}: {exc}")
    return list(spec)


def _default_grid() -> list[str]:
    """The sweep's default grid as ``--grid`` strings."""
    from robosuite_sa.study.sweep import DEFAULT_GRID

    return [f"{k}={','.join(f'{v:g}' for v in vs)}" for k, vs in DEFAULT_GRID.items()]


def _grid(spec: Sequence[str]) -> dict[str, list[float]]:
    """The checked ``--grid`` strings as ``{field: values}``."""
    grid: dict[str, list[float]] = {}
    for item in spec:
        name, _, values = item.partition("=")
        grid[name] = [float(v) for v in values.split(",")]
    return grid


def _specs(args: argparse.Namespace) -> list:
    """The studies the run consists of (a sweep: one per cell), checked."""
    from robosuite_sa.study.runner import ARMS, build_episodes, study_preset

    if args.study != "sweep":
        spec = study_preset(
            args.study,
            participants=args.participants,
            tasks=args.tasks,
            modes=args.modes,
            seed=args.seed,
            horizon=args.horizon,
            preset=args.preset,
            arm=ARMS[args.arm],
            **_fit_spec_options(args),
        )
        build_episodes(spec)  # draws every participant: a bad parameter fails here
        return [spec]
    from robosuite_sa.study.sweep import sweep_specs

    specs = sweep_specs(
        _grid(args.grid),
        **_sweep_options(args),
        seed=args.seed,
        horizon=args.horizon,
        preset=args.preset,
    )
    for spec in specs:
        build_episodes(spec)  # draws every participant: a pinned value out of range fails here
    return specs


def _sweep_options(args: argparse.Namespace) -> dict[str, Any]:
    """The sweep's participants, tasks (their names matched) and modes, where given; those not
    given are left out, so that :func:`~robosuite_sa.study.sweep.sweep_specs` gives its
    defaults.

    Raises:
        UnknownName: a task that does not exist.
    """
    from robosuite_sa.envs import TASKS

    options: dict[str, Any] = {}
    if args.participants:
        options["participants"] = args.participants
    if args.tasks:
        options["tasks"] = [resolve_task(t, TASKS) for t in args.tasks]
    if args.modes:
        options["modes"] = args.modes
    return options


def _fit_spec_options(args: argparse.Namespace) -> dict:
    """StudySpec's ``record_dir`` and ``participants_fixed`` from ``--record`` and
    ``--participants-from``."""
    from robosuite_sa.study.record import RECORD_DIR

    options: dict = {}
    if args.record:
        options["record_dir"] = str(args.out / RECORD_DIR)
    if getattr(args, "fitted", None):
        options["participants_fixed"] = tuple(p.pinned() for p in args.fitted)
    if getattr(args, "distribution", None) is not None:
        options["distribution"] = args.distribution
    return options


def resolve_task(name: str, allowed: Sequence[str]) -> str:
    """``name`` matched case-insensitively against ``allowed`` tasks.

    Raises:
        UnknownName: listing them.
    """
    for task in allowed:
        if task.lower() == name.lower():
            return task
    raise unknown_name("task", name, allowed)


def _resume_hint(out: Path) -> str:
    return f"finish it with: robosuite-sa-study --resume {out}"


def _as_interrupt(signum: int, frame: object) -> None:
    raise KeyboardInterrupt(f"signal {signum}")


#: The exit status of a study stopped early, by what stopped it (``StudyInterrupted``'s cause).
_STOPPED_STATUS: dict[type[BaseException], int] = {KeyboardInterrupt: 130, DiskFull: EXIT_NO_SPACE}


def main(argv: Sequence[str] | None = None) -> int:
    """Console entry point: ``robosuite-sa-study --help``.

    Exit codes: 0 done; 1 a worker died (finished episodes kept); 2 a bad option, output
    directory or file to resume (nothing run); 74 no space left on the disk (finished episodes
    kept, no temporary file left); 130 interrupted (Ctrl-C or SIGTERM; finished episodes kept).
    """
    if (sys.argv[1:] if argv is None else list(argv))[:1] == ["report"]:  # people's sessions
        from robosuite_sa.scripts.study_report import main as report_main

        return report_main((sys.argv[1:] if argv is None else list(argv))[1:])
    configure_logging(logging.WARNING)
    skip_final_collection()
    args = parse_args(argv)
    from robosuite_sa.study.runner import StudyInterrupted

    started = time.perf_counter()
    prog = "robosuite-sa-study"
    try:
        executor, journal = _open_run(args)
    except DiskFull as exc:
        print(f"{prog}: error: {exc}; nothing was run", file=sys.stderr)
        return EXIT_NO_SPACE
    except RobosuiteSAError as exc:
        print(f"{prog}: error: {exc}", file=sys.stderr)
        return 2
    previous = signal.signal(signal.SIGTERM, _as_interrupt)
    try:
        if journal.done:
            print(f"resuming {args.out}: {len(journal.done)} episode(s) already done")
        paths = _run(args, executor, journal)
    except StudyInterrupted as exc:
        hint = _resume_hint(args.out)
        if isinstance(exc.__cause__, DiskFull):
            hint = f"free some space, then {hint}"
        print(f"{prog}: {exc}; {hint}", file=sys.stderr)
        return _STOPPED_STATUS.get(type(exc.__cause__), 1)
    except KeyboardInterrupt:
        print(f"{prog}: interrupted; {_resume_hint(args.out)}", file=sys.stderr)
        return 130
    except DiskFull as exc:
        print(f"{prog}: {exc}; free some space, then {_resume_hint(args.out)}", file=sys.stderr)
        return EXIT_NO_SPACE
    except RobosuiteSAError as exc:
        print(f"{prog}: error: {exc}", file=sys.stderr)
        return 2
    finally:
        signal.signal(signal.SIGTERM, previous)
        executor.close()
        journal.close()
    for name, path in paths.items():
        print(f"{name:>14}: {path}")
    print(f"wall time: {time.perf_counter() - started:.1f} s")
    return 0


def _open_run(args: argparse.Namespace) -> tuple[Executor, StudyJournal]:
    """Every output checked, the executor started and the directory locked, before the first
    episode; on an error nothing is left open."""
    from robosuite_sa.study.executor import make_executor
    from robosuite_sa.study.journal import StudyJournal, check_output_dir

    executor = None
    try:
        check_output_dir(args.out, args.outputs)
        executor = make_executor(
            args.executor, workers=args.workers, address=args.address, force=args.force_workers
        )
        # a resume's options came from the directory's run.json: nothing to compare
        journal = StudyJournal(args.out, {} if args.resume else args.run, resume=bool(args.resume))
    except RobosuiteSAError:
        if executor is not None:
            executor.close()
        raise
    return executor, journal


#: Where the outputs are written before they are moved into OUT, each whole.
_STAGING = ".outputs.tmp"


def _staged(out: Path, write: Callable[[Path], dict[str, Path]]) -> dict[str, Path]:
    """``write(staging)`` in ``OUT/.outputs.tmp``, then each output moved into ``out``.

    A full disk leaves no half-written output and no temporary file: only the journal (every
    episode), from which ``--resume`` writes the outputs again.

    Raises:
        DiskFull: naming ``out``.
    """
    staging = out / _STAGING
    shutil.rmtree(staging, ignore_errors=True)  # left by a kill -9 of an earlier run
    try:
        paths = write(staging)
        moved = {}
        for name, path in paths.items():
            moved[name] = out / path.name
            os.replace(path, moved[name])
        return moved
    except OSError as exc:
        if is_no_space(exc):
            raise disk_full(
                out, "the outputs could not be written; every finished episode is in the journal"
            ) from None
        raise
    finally:
        shutil.rmtree(staging, ignore_errors=True)


def _run(args: argparse.Namespace, executor: Executor, journal: StudyJournal) -> dict[str, Path]:
    """Run the sweep or the study, write its outputs (and print a study's report)."""
    if args.study == "sweep":
        from robosuite_sa.study.sweep import run_sweep

        return _staged(
            args.out,
            lambda staging: run_sweep(
                _grid(args.grid),
                out=staging,
                participants=args.specs[0].participants,
                tasks=[c.task for c in args.specs[0].conditions],
                modes=list(args.specs[0].modes),
                seed=args.seed,
                horizon=args.horizon,
                preset=args.preset,
                progress=not args.no_progress,
                executor=executor,
                journal=journal,
            ),
        )
    from robosuite_sa.study.report import write_outputs
    from robosuite_sa.study.runner import run_study

    spec = args.specs[0]
    print(
        f"robosuite-sa study {spec.name}: {spec.participants} participants, "
        f"{len(spec.conditions)} task variant(s), modes {', '.join(spec.modes)}, "
        f"executor {executor.name}, {executor.workers or 'all'} worker(s)"
    )
    result = run_study(spec, progress=not args.no_progress, executor=executor, journal=journal)
    paths = _staged(args.out, lambda staging: write_outputs(result, staging))
    print((args.out / "report.md").read_text())
    return paths


if __name__ == "__main__":
    raise SystemExit(main())
