"""robosuite-sa-collect: collect demonstrations under shared autonomy into DIR/demo.hdf5.

Usage::

    robosuite-sa-collect --task seasoning --mode aligned --device gamepad --directory DIR
    robosuite-sa-collect --device sim --task reachcube --directory DIR --episodes 20
    robosuite-sa-collect --directory DIR --resume [--episodes N]   # continue a session
    robosuite-sa-collect gather DIR [--keep all]                   # rebuild demo.hdf5
    robosuite-sa-collect export DIR/demo.hdf5 --robomimic OUT.hdf5 # robomimic's dataset
    robosuite-sa-collect export DIR/demo.hdf5 --lerobot OUT_DIR    # a LeRobot dataset

Every finished episode is durable in DIR/episodes/ before the next starts; a crash or
``kill -9`` loses at most the episode in progress, and ``gather`` (or ``--resume``) rebuilds
demo.hdf5 from the episode files. Gamepad: Back stops and saves the episode, Start discards
it and restarts; keyboard (window): Enter saves, R discards, Esc quits. Ctrl-C ends the
session, discarding the episode in progress (a finished episode being written is kept);
SIGTERM does the same, also while the env is being built. The directory is locked while a
collector or ``gather`` uses it: a second one is refused with the holder's pid. ``gather``
refuses a damaged episode file, naming it; ``--skip-damaged`` leaves it out and reports it.
Exit codes: 0 demo.hdf5 written, 1 none written (no episode qualified), 2 a bad option,
directory or file, 4 no gamepad, 74 no space left on the disk (the episodes saved before are
kept, no temporary file is left), 130 interrupted.
"""

from __future__ import annotations

import argparse
import logging
import signal
import sys
from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path
from typing import Any

from robosuite.controllers import load_composite_controller_config
from robosuite.controllers.composite import ALL_COMPOSITE_CONTROLLERS

from robosuite_sa.assist.config import MODES, PRESETS
from robosuite_sa.checks import check_output_dir
from robosuite_sa.collection import (
    DEVICES,
    KEEP_POLICIES,
    CollectionReport,
    CollectionSettings,
    Collector,
    DemoFileError,
    gather,
    load_settings,
)
from robosuite_sa.collection.export import check_output_file, export_robomimic
from robosuite_sa.collection.gather import describe
from robosuite_sa.collection.lerobot_export import (
    DEFAULT_CAMERA,
    DEFAULT_SIZE,
    MissingLeRobot,
    check_output_dataset,
    export_lerobot,
)
from robosuite_sa.errors import EXIT_NO_SPACE, DiskFull, InvalidConfig
from robosuite_sa.locking import DirectoryLocked
from robosuite_sa.scripts._common import (
    CAMERAS,
    ROBOTS,
    TASKS,
    check_size,
    configure_logging,
    path_argument,
    resolve_name,
    seed_argument,
    skip_final_collection,
)

__all__ = ["main", "parse_collect_args", "parse_export_args", "parse_gather_args"]

logger = logging.getLogger(__name__)


def _collect_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="robosuite-sa-collect",
        description=__doc__.split("\n")[0],
        epilog="`robosuite-sa-collect gather DIR [--keep success|all]` rebuilds DIR/demo.hdf5 "
        "from DIR/episodes; `robosuite-sa-collect export DIR/demo.hdf5 --robomimic OUT.hdf5` "
        "writes robomimic's dataset.",
    )
    # None defaults: with --resume, unset flags come from the session's collection.json.
    parser.add_argument(
        "--directory", type=path_argument, required=True, help="collection directory"
    )
    parser.add_argument("--task", "--environment", dest="task", help=f"one of {', '.join(TASKS)}")
    parser.add_argument("--mode", help=f"one of {', '.join(MODES)} (default aligned)")
    parser.add_argument(
        "--robots", nargs="+", help=f"robot, one of {', '.join(ROBOTS)} (default Panda)"
    )
    parser.add_argument("--controller", help="robosuite controller name or JSON file")
    parser.add_argument("--preset", help=f"assistance preset, one of {', '.join(PRESETS)}")
    parser.add_argument("--device", help="gamepad, keyboard or sim (default gamepad)")
    parser.add_argument(
        "--episodes", type=int, default=None, help="demos to keep (default: until you quit)"
    )
    parser.add_argument(
        "--keep", help="success (default, robosuite's rule) or all: which episodes demo.hdf5 holds"
    )
    parser.add_argument("--max-attempts", type=int, default=None, help="episodes at most (sim)")
    parser.add_argument(
        "--seed", type=seed_argument, help="base seed of the env's placements (default 0)"
    )
    parser.add_argument("--horizon", type=int, help="control steps at most per episode")
    parser.add_argument(
        "--max_fr", type=float, help="steps per second (default 20 with a person, unpaced sim)"
    )
    parser.add_argument("--pos-sensitivity", type=float, help="scale of translation inputs")
    parser.add_argument("--rot-sensitivity", type=float, help="scale of rotation inputs")
    parser.add_argument("--camera", help=f"camera shown, one of {', '.join(CAMERAS)}")
    parser.add_argument("--size", type=int, help="window width and height (default 512)")
    parser.add_argument("--no-window", action="store_true", help="no window, even with a display")
    parser.add_argument("--resume", action="store_true", help="continue the session in DIR")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    return parser


#: The names the collect flags take, each checked against its allowed values.
_NAMES: dict[str, tuple[str, ...]] = {
    "task": TASKS,
    "mode": MODES,
    "preset": PRESETS,
    "device": DEVICES,
    "keep": KEEP_POLICIES,
    "camera": CAMERAS,
}


def parse_collect_args(argv: Sequence[str] | None = None) -> tuple[Any, Any]:
    """``(settings, args)`` for a collection run; names are matched case-insensitively.

    With ``--resume``, flags not given come from the session's ``collection.json``.
    """
    parser = _collect_parser()
    args = parser.parse_args(argv)
    base = CollectionSettings(device="gamepad")
    if args.resume:
        try:
            base = load_settings(args.directory)
        except DemoFileError as exc:
            parser.error(str(exc))
    _check_counts(parser, args)
    try:
        settings = replace(base, **_flag_changes(parser, args))
    except ValueError as exc:
        parser.error(str(exc))
    _check_settings(parser, settings, args)
    return settings, args


def _flag_changes(parser: argparse.ArgumentParser, args: argparse.Namespace) -> dict[str, Any]:
    """The settings the command line gives (flags left out are not in it)."""
    changes: dict[str, Any] = {}
    for key, allowed in _NAMES.items():
        value = getattr(args, key)
        if value is not None:
            changes[key] = resolve_name(parser, key, value, allowed)
    if args.robots is not None:
        changes["robots"] = tuple(resolve_name(parser, "robot", r, ROBOTS) for r in args.robots)
    for key in ("controller", "seed", "horizon", "max_fr", "pos_sensitivity", "rot_sensitivity"):
        if getattr(args, key) is not None:
            changes[key] = getattr(args, key)
    if args.size is not None:
        changes["size"] = check_size(parser, args.size)
    if args.no_window:
        changes["window"] = False
    return changes


def _check_counts(parser: argparse.ArgumentParser, args: argparse.Namespace) -> None:
    """Exit unless --episodes and --max-attempts are counts the run can use."""
    if args.episodes is not None and args.episodes < (0 if args.resume else 1):
        parser.error(f"--episodes must be at least {0 if args.resume else 1}, got {args.episodes}")
    if args.max_attempts is not None and args.max_attempts < 1:
        parser.error(f"--max-attempts must be at least 1, got {args.max_attempts}")


def _check_settings(
    parser: argparse.ArgumentParser, settings: CollectionSettings, args: argparse.Namespace
) -> None:
    """Exit unless the merged settings name known values (those read back from a hand-edited
    collection.json are checked like the flags)."""
    where = f" (in {args.directory}/collection.json)" if args.resume else ""
    for key, allowed in _NAMES.items():
        value = getattr(settings, key)
        if value not in allowed:
            parser.error(f"unknown {key} {value!r}{where}; allowed: {', '.join(allowed)}")
    for robot in settings.robots:
        if robot not in ROBOTS:
            parser.error(f"unknown robot {robot!r}{where}; allowed: {', '.join(ROBOTS)}")
    if len(settings.robots) != 1:
        parser.error(f"one single-arm robot, got {list(settings.robots)}{where}")
    if settings.controller is not None:
        _check_controller(parser, settings.controller, settings.robots[0])


def _check_controller(parser: argparse.ArgumentParser, controller: str, robot: str) -> None:
    """Exit with a clear message unless robosuite can load ``controller`` for ``robot``."""
    if controller.lower().endswith(".json") or "/" in controller:
        if not Path(controller).is_file():
            parser.error(f"--controller {controller}: no such controller JSON file")
    elif controller not in ALL_COMPOSITE_CONTROLLERS:
        parser.error(
            f"unknown controller {controller!r}; allowed: "
            f"{', '.join(sorted(ALL_COMPOSITE_CONTROLLERS))} or a controller JSON file"
        )
    try:
        load_composite_controller_config(controller=controller, robot=robot)
    except Exception as exc:  # robosuite raises bare exceptions of several kinds here
        parser.error(f"--controller {controller}: robosuite cannot load it ({exc})")


def parse_gather_args(argv: Sequence[str]) -> argparse.Namespace:
    """Arguments of ``robosuite-sa-collect gather DIR [--keep success|all]``."""
    parser = argparse.ArgumentParser(
        prog="robosuite-sa-collect gather",
        description="Rebuild DIR/demo.hdf5 from the episode files in DIR/episodes.",
    )
    parser.add_argument("directory", type=path_argument, help="collection directory")
    parser.add_argument("--keep", help="success or all (default: the session's policy)")
    parser.add_argument(
        "--skip-damaged",
        action="store_true",
        help="leave damaged episode files out (and report them) instead of refusing",
    )
    args = parser.parse_args(argv)
    if args.keep is not None:
        args.keep = resolve_name(parser, "keep", args.keep, KEEP_POLICIES)
    return args


def _gather_main(argv: Sequence[str]) -> int:
    args = parse_gather_args(argv)
    keep = args.keep
    if keep is None:
        try:
            keep = load_settings(args.directory).keep
        except DemoFileError:
            keep = "success"
    try:
        result = gather(args.directory, keep, skip_damaged=args.skip_damaged)
    except DiskFull as exc:
        print(f"robosuite-sa-collect gather: {exc}; demo.hdf5 is unchanged", file=sys.stderr)
        return EXIT_NO_SPACE
    except (DemoFileError, DirectoryLocked) as exc:
        print(f"robosuite-sa-collect gather: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("robosuite-sa-collect gather: interrupted; demo.hdf5 is unchanged", file=sys.stderr)
        return 130
    for line in describe(result):
        print(line)
    return 0 if result.path is not None else 1


def _path(text: str) -> Path:
    """A command-line path; an empty one (which would mean the working directory) is refused."""
    if not text.strip():
        raise argparse.ArgumentTypeError("an empty path; give a file or directory name")
    return Path(text)


def parse_export_args(argv: Sequence[str]) -> argparse.Namespace:
    """Arguments of ``robosuite-sa-collect export DEMO (--robomimic OUT | --lerobot DIR)``."""
    parser = argparse.ArgumentParser(
        prog="robosuite-sa-collect export",
        description="Write a robomimic dataset (obs/, next_obs/, rewards, dones, train/valid "
        "masks, the shared-autonomy streams) or a LeRobot dataset (states, rendered videos, "
        "actions, the shared-autonomy streams) from a collected demo.hdf5.",
        epilog=f"Exit codes: 0 written, 2 a bad option or input (nothing written), "
        f"{EXIT_NO_SPACE} the disk filled (nothing written, no temporary file left), "
        "130 interrupted (nothing written).",
    )
    parser.add_argument("demo", type=_path, help="the collected DIR/demo.hdf5")
    target = parser.add_mutually_exclusive_group(required=True)
    target.add_argument("--robomimic", type=_path, metavar="OUT.hdf5", help="the file to write")
    target.add_argument(
        "--lerobot", type=_path, metavar="OUT_DIR", help="the LeRobot dataset directory to create"
    )
    robomimic = parser.add_argument_group("robomimic")
    robomimic.add_argument(
        "--valid-fraction", type=float, default=0.1, help="share of demos in mask/valid"
    )
    robomimic.add_argument(
        "--seed", type=seed_argument, default=0, help="seed of the train/valid split"
    )
    robomimic.add_argument(
        "--sparse", action="store_true", help="sparse rewards (default: as collected)"
    )
    lerobot = parser.add_argument_group("LeRobot")
    lerobot.add_argument(
        "--camera", default=None, help=f"camera of the videos (default {DEFAULT_CAMERA})"
    )
    lerobot.add_argument(
        "--size", type=int, default=None, help=f"frame width and height (default {DEFAULT_SIZE})"
    )
    args = parser.parse_args(argv)
    if args.lerobot is None and (args.camera is not None or args.size is not None):
        parser.error("--camera and --size are for --lerobot")
    if args.lerobot is not None:
        args.camera = resolve_name(parser, "camera", args.camera or DEFAULT_CAMERA, CAMERAS)
        args.size = check_size(parser, DEFAULT_SIZE if args.size is None else args.size)
    return args


def _export_main(argv: Sequence[str]) -> int:
    args = parse_export_args(argv)
    previous = signal.signal(signal.SIGTERM, _terminate_as_interrupt)  # as Ctrl-C: no debris
    try:
        return _run_export(args)
    finally:
        signal.signal(signal.SIGTERM, previous)


def _run_export(args: argparse.Namespace) -> int:
    prog = "robosuite-sa-collect export"
    try:
        out, flag = (
            (args.lerobot, "--lerobot")
            if args.lerobot is not None
            else (
                args.robomimic,
                "--robomimic",
            )
        )
        check_output_dir(out.parent, f"{flag} in")  # created now, as the other apps do
        if args.lerobot is not None:
            check_output_dataset(out, flag)
        else:
            check_output_file(out, args.demo, flag)
        if args.lerobot is not None:
            result = export_lerobot(args.demo, args.lerobot, camera=args.camera, size=args.size)
            print(
                f"{result.root}: {result.episodes} episode(s), {result.frames} frames, "
                f"{result.camera} {result.size}x{result.size}; load it with "
                f"LeRobotDataset({result.repo_id!r}, root={str(result.root)!r})"
            )
            return 0
        result = export_robomimic(
            args.demo,
            args.robomimic,
            valid_fraction=args.valid_fraction,
            seed=args.seed,
            reward_shaping=False if args.sparse else None,
        )
    except (DemoFileError, InvalidConfig, MissingLeRobot) as exc:
        print(f"{prog}: error: {exc}", file=sys.stderr)
        return 2
    except DiskFull as exc:
        print(f"{prog}: error: {exc}", file=sys.stderr)
        return EXIT_NO_SPACE
    except KeyboardInterrupt:
        print(f"{prog}: interrupted; nothing was written", file=sys.stderr)
        return 130
    print(
        f"{result.path}: {result.demos} demo(s), {result.samples} samples, "
        f"{len(result.train)} train / {len(result.valid)} valid"
    )
    return 0


def _terminate_as_interrupt(signum: int, frame: Any) -> None:
    raise KeyboardInterrupt(f"signal {signum}")


def main(argv: Sequence[str] | None = None) -> int:
    """Console entry point: ``robosuite-sa-collect --help``."""
    configure_logging(logging.WARNING)
    skip_final_collection()
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv and argv[0] == "gather":
        return _gather_main(argv[1:])
    if argv and argv[0] == "export":
        return _export_main(argv[1:])
    settings, args = parse_collect_args(argv)
    # SIGTERM as Ctrl-C from here on: also while the env is built, which takes seconds
    previous = signal.signal(signal.SIGTERM, _terminate_as_interrupt)
    try:
        try:
            collector = _open_collector(settings, args)
        except KeyboardInterrupt:
            print(
                "robosuite-sa-collect: interrupted while starting; nothing was collected",
                file=sys.stderr,
            )
            return 130
        if isinstance(collector, int):
            return collector
        print(
            f"robosuite-sa collect: {settings.task} on {', '.join(settings.robots)}, mode "
            f"{settings.mode}, device {settings.device}, keep {settings.keep} -> {args.directory}"
        )
        if settings.device in _HINTS:
            print(_HINTS[settings.device])
        report = _run_session(collector, settings, args)
    finally:
        signal.signal(signal.SIGTERM, previous)
    return report if isinstance(report, int) else _summarise(collector, report)


#: The keys that end an episode, printed when a person collects.
_HINTS = {
    "gamepad": "Back: stop and save; Start: discard and restart; Ctrl-C: quit",
    "keyboard": "Enter: stop and save; R: discard and restart; Esc: quit",
}


def _open_collector(settings: CollectionSettings, args: argparse.Namespace) -> Collector | int:
    """The session's collector, or the exit code (and a message) when it cannot start."""
    not_found: tuple[type[BaseException], ...] = ()
    if settings.device == "gamepad":
        from robosuite_sa.devices import GamepadNotFound  # pygame: only with a pad

        not_found = (GamepadNotFound,)
    try:
        return Collector(args.directory, settings, resume=args.resume)
    except DiskFull as exc:
        print(f"robosuite-sa-collect: {exc}; nothing was collected", file=sys.stderr)
        return EXIT_NO_SPACE
    except (DemoFileError, InvalidConfig, DirectoryLocked) as exc:
        print(f"robosuite-sa-collect: error: {exc}", file=sys.stderr)
        return 2
    except not_found as exc:  # its message lists what SDL sees
        print(f"robosuite-sa-collect: {exc}\nUse --device keyboard or sim.", file=sys.stderr)
        return 4


def _run_session(
    collector: Collector, settings: CollectionSettings, args: argparse.Namespace
) -> CollectionReport | int:
    """Run the session, closing the collector; the report, or the exit code (and a message)
    of an error or a second interrupt."""
    max_attempts = args.max_attempts
    if max_attempts is None and settings.device == "sim" and args.episodes is not None:
        max_attempts = 3 * args.episodes  # a failing simulated operator must not loop forever
    try:
        return collector.run(
            args.episodes,
            max_attempts=max_attempts,
            progress=settings.device == "sim" and not args.quiet,
        )
    except (DemoFileError, InvalidConfig) as exc:
        print(f"robosuite-sa-collect: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:  # a second interrupt while the session was closing
        print(
            f"robosuite-sa-collect: interrupted; the finished episodes are in "
            f"{collector.episodes_dir}; `robosuite-sa-collect gather {args.directory}` "
            "rebuilds demo.hdf5",
            file=sys.stderr,
        )
        return 130
    finally:
        collector.close()


def _summarise(collector: Collector, report: CollectionReport) -> int:
    """Print what the session did; its exit code."""
    print(
        f"{report.attempts} episode(s), {report.successes} successful, {len(report.saved)} saved "
        f"to {collector.episodes_dir}, {report.kept} kept"
    )
    if report.durable_s:
        slowest = max(report.durable_s) * 1e3
        print(f"each episode durable before the next began (slowest write {slowest:.0f} ms)")
    if report.gathered is not None:
        for line in describe(report.gathered):
            print(line)
    if report.no_space is not None:
        print(
            f"robosuite-sa-collect: {report.no_space}; free some space, then "
            f"`robosuite-sa-collect gather {collector.directory}` (or --resume)",
            file=sys.stderr,
        )
        return EXIT_NO_SPACE
    if report.interrupted:
        if report.discarded:
            print("interrupted: the episode in progress was discarded")
        else:
            print("interrupted: no episode was in progress; every finished one is saved")
        return 130
    if report.gathered is None or report.gathered.path is None:
        return 1  # no demo.hdf5: `describe` said why
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
