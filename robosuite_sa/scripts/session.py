"""robosuite-sa-session: run one participant through one of the paper's studies at the gamepad.

::

    robosuite-sa-session study2 --participant 7 --out sessions/p07 [--device gamepad|keyboard|sim]
        [--tasks ...] [--modes ...] [--practice 1] [--horizon N] [--questionnaire FILE]
        [--size 512] [--answers FILE] [--max-fr HZ] [--no-scene]
    robosuite-sa-session --resume sessions/p07

The design (tasks, modes with teleop, task variants, seeds) is the simulated study's for the
participant's number, in a counterbalanced order (a balanced Latin square over the
conditions); every trial, answer and demo is written durably as it ends, and ``--resume``
continues at the first unfinished trial. The protocol: README, "Running a study with people";
the files: docs/sessions.md. ``robosuite-sa-study report DIR...`` analyses the directories.

Exit codes: 0 done; 2 a bad option or directory (nothing started); 3 no display; 4 no
gamepad; 74 no space left (every finished trial kept); 130 interrupted (Ctrl-C, SIGTERM or the
window closed; every finished trial kept, ``--resume`` continues).
"""

from __future__ import annotations

import argparse
import logging
import os
import signal
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from robosuite_sa.checks import has_display
from robosuite_sa.errors import EXIT_NO_SPACE, DiskFull, RobosuiteSAError
from robosuite_sa.scripts._common import (
    CAMERAS,
    check_size,
    configure_logging,
    path_argument,
    resolve_name,
    seed_argument,
    skip_final_collection,
)

__all__ = ["main", "parse_args"]

PROG = "robosuite-sa-session"
EXIT_NO_DISPLAY, EXIT_NO_GAMEPAD = 3, 4


def _participant(text: str) -> int:
    """argparse ``type`` of ``--participant``: a positive integer."""
    from robosuite_sa.errors import InvalidConfig
    from robosuite_sa.session.design import check_participant

    try:
        number = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"must be a positive integer (1, 2, ...), got {text!r}"
        ) from None
    try:
        return check_participant(number)
    except InvalidConfig as exc:
        raise argparse.ArgumentTypeError(str(exc).removeprefix("--participant ")) from None


def _build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog=PROG,
        description=__doc__.split("\n")[0],
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog="Exit codes: " + __doc__.split("Exit codes: ")[1],
    )
    parser.add_argument("study", nargs="?", help="study1 or study2")
    parser.add_argument(
        "--participant",
        type=_participant,
        help="the participant's number, 1, 2, ... (it picks the order)",
    )
    parser.add_argument("--out", type=path_argument, help="the session's directory (new)")
    parser.add_argument(
        "--resume",
        type=path_argument,
        metavar="OUT",
        help="continue the session in OUT at its first unfinished trial",
    )
    parser.add_argument("--device", default="gamepad", help="gamepad, keyboard or sim")
    parser.add_argument("--tasks", nargs="+", help="task names (or ReachCube/0 ...) to keep")
    parser.add_argument("--modes", nargs="+", help="modes to run (default: the study's)")
    parser.add_argument(
        "--practice",
        type=int,
        default=1,
        help="practice trials per task, recorded but not analysed (0-5)",
    )
    parser.add_argument("--horizon", type=int, default=1000, help="steps at most per trial")
    parser.add_argument("--preset", default="paper", help="the AssistConfig preset")
    parser.add_argument(
        "--seed",
        type=seed_argument,
        default=0,
        help="the simulated study's master seed the seeds come from",
    )
    parser.add_argument(
        "--questionnaire",
        type=path_argument,
        metavar="FILE",
        help="a questionnaire TOML file (default: the package's set)",
    )
    parser.add_argument(
        "--answers",
        type=path_argument,
        metavar="FILE",
        help="--device sim: the answers, TOML or JSON (default: the midpoint)",
    )
    parser.add_argument("--size", type=int, default=512, help="window width and height, pixels")
    parser.add_argument("--camera", default="operatorview", help=f"one of {', '.join(CAMERAS)}")
    parser.add_argument(
        "--max-fr",
        type=float,
        default=None,
        metavar="HZ",
        help="control steps per second (default: the control rate, 20; 0: "
        "unpaced, for dry runs with --device sim)",
    )
    parser.add_argument(
        "--no-scene",
        action="store_true",
        help="show no camera during trials (dry runs: no MuJoCo rendering)",
    )
    return parser


def parse_args(argv: Sequence[str] | None = None) -> tuple[argparse.Namespace, Any]:
    """The command line, checked: ``(args, options)``; ``options`` is None with --resume."""
    from robosuite_sa.assist.config import PRESETS
    from robosuite_sa.session.app import DEVICES, SessionOptions
    from robosuite_sa.study.runner import STUDIES

    parser = _build_parser()
    args = parser.parse_args(argv)
    if args.resume is not None:
        given = [a for a in ("study", "participant", "out") if getattr(args, a) is not None]
        if given:
            parser.error(
                f"--resume continues a session with its own options; drop {', '.join(given)}"
            )
        return args, None
    if args.study is None or args.participant is None or args.out is None:
        parser.error("give the study, --participant and --out (or --resume OUT)")
    study = resolve_name(parser, "study", args.study, STUDIES)
    device = resolve_name(parser, "device", args.device, DEVICES)
    check_size(parser, args.size)
    if args.size < 256:
        parser.error(f"--size must be at least 256 for the screens' type, got {args.size}")
    try:
        options = SessionOptions(
            study=study,
            participant=args.participant,
            device=device,
            tasks=tuple(args.tasks) if args.tasks else None,
            modes=tuple(m.lower() for m in args.modes) if args.modes else None,
            practice=args.practice,
            horizon=args.horizon,
            preset=resolve_name(parser, "preset", args.preset, PRESETS),
            seed=args.seed,
            size=args.size,
            camera=resolve_name(parser, "camera", args.camera, CAMERAS),
            # absolute: a resume may start in another directory
            questionnaire=str(args.questionnaire.resolve()) if args.questionnaire else None,
            answers=str(args.answers.resolve()) if args.answers else None,
            max_fr=args.max_fr,
            scene=not args.no_scene,
        )
        options.design()  # every name, count and seed checked before anything starts
        _check_files(options)
    except RobosuiteSAError as exc:
        parser.error(str(exc))
    return args, options


def _check_files(options: Any) -> None:
    from robosuite_sa.session.app import load_questionnaire
    from robosuite_sa.session.questionnaire import AnswerSheet

    questionnaire = load_questionnaire(options)
    _check_items_fit(questionnaire, options.size, options.questionnaire)
    if options.answers:
        AnswerSheet.from_file(questionnaire, options.answers)


def _check_items_fit(questionnaire: Any, size: int, path: str | None) -> None:
    """Every item's text fits the question screen at ``size`` (before anything starts: an item
    too long used to crash the first questionnaire screen, and every resume after it)."""
    from robosuite_sa.errors import InvalidConfig
    from robosuite_sa.render.screens import ScreenPainter
    from robosuite_sa.session.questionnaire import QuestionnaireError

    painter = ScreenPainter(size)
    for item in questionnaire.items:
        try:
            painter.check_item_fits(item.text, item.id)
        except InvalidConfig as exc:
            raise QuestionnaireError(f"{path or 'the questionnaire'}: {exc}") from None


def _resumed_device(out: Path) -> str:
    """The device of the session in ``out`` (``sim`` when it names none: open_session then
    says what is wrong with the directory)."""
    from robosuite_sa.session.record import read_run_file

    run = read_run_file(out) or {}
    options = run.get("options")
    return str(options.get("device", "sim")) if isinstance(options, dict) else "sim"


def _check_devices(device: str) -> str | None:
    """Why the device cannot be used here (None: it can)."""
    if device == "sim":
        if not has_display():
            os.environ["SDL_VIDEODRIVER"] = "dummy"  # a window no one sees, and its events
        return None
    if not has_display():
        return (
            f"{PROG} needs a display for the participant's window (neither DISPLAY nor "
            "WAYLAND_DISPLAY is set); `--device sim` dry-runs a session headless, with SDL's "
            "dummy video driver"
        )
    if device == "gamepad":
        import pygame

        from robosuite_sa.devices.backends import describe_joysticks, start_sdl

        start_sdl()
        if pygame.joystick.get_count() == 0:
            return (
                f"no gamepad connected: {describe_joysticks()}. Use --device keyboard "
                "to run the session with the keyboard"
            )
    return None


def main(argv: Sequence[str] | None = None) -> int:
    """Console entry point: ``robosuite-sa-session --help``."""
    configure_logging(logging.INFO)
    skip_final_collection()
    args, options = parse_args(argv)
    from robosuite_sa.session.app import Session, SessionQuit, open_session
    from robosuite_sa.session.record import check_new_directory

    out: Path = args.resume if args.resume is not None else args.out
    device = options.device if options is not None else _resumed_device(out)
    problem = _check_devices(device)  # before the directory is touched
    if problem is not None:
        print(f"{PROG}: {problem}", file=sys.stderr)
        return EXIT_NO_DISPLAY if problem.startswith(PROG) else EXIT_NO_GAMEPAD
    try:
        if options is not None:
            check_new_directory(out, options.participant)
        record, options, design, questionnaire = open_session(
            out, options, resume=args.resume is not None
        )
    except DiskFull as exc:
        print(f"{PROG}: error: {exc}; nothing was started", file=sys.stderr)
        return EXIT_NO_SPACE
    except RobosuiteSAError as exc:
        print(f"{PROG}: error: {exc}", file=sys.stderr)
        return 2
    io = None
    previous = signal.signal(signal.SIGTERM, _as_interrupt)
    try:
        from robosuite_sa.render.live import leave_a_core_to_control
        from robosuite_sa.session.io import SessionIO

        leave_a_core_to_control()  # before the first env of the session
        session = Session(record, options, design, questionnaire, None)
        print(f"{PROG}: {out}: {session.describe_start()}", file=sys.stderr)
        io = SessionIO.open(options)
        session.io = io
        session.run()
    except (KeyboardInterrupt, SessionQuit) as exc:
        why = "the window was closed" if isinstance(exc, SessionQuit) else "interrupted"
        print(
            f"{PROG}: {why}; every finished trial is kept in {out}; continue with "
            f"`{PROG} --resume {out}`",
            file=sys.stderr,
        )
        return 130
    except DiskFull as exc:
        print(f"{PROG}: {exc}; free some space, then `{PROG} --resume {out}`", file=sys.stderr)
        return EXIT_NO_SPACE
    except RobosuiteSAError as exc:
        print(f"{PROG}: error: {exc}", file=sys.stderr)
        return 2
    finally:
        signal.signal(signal.SIGTERM, previous)
        if io is not None:
            io.close()
        record.close()
    print(
        f"{PROG}: participant {design.participant}'s session is complete in {out}", file=sys.stderr
    )
    return 0


def _as_interrupt(signum: int, frame: Any) -> None:
    raise KeyboardInterrupt


if __name__ == "__main__":
    raise SystemExit(main())
