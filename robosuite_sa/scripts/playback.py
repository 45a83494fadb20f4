"""robosuite-sa-playback: play the demos of a demo.hdf5 back, headless, and check them.

Usage::

    robosuite-sa-playback DIR/demo.hdf5 [--demo N] [--use-actions] [--video out.mp4]

Each demo is restored from its ``model_file`` and ``states`` (or, with ``--use-actions``, its
executed actions are replayed open loop from the first state); the largest state divergence
is reported per demo. ``--video`` writes the offscreen camera with the HUD rebuilt from the
recorded belief, alpha, mode and phase (all chosen demos, one after the other).
"""

from __future__ import annotations

import argparse
import logging
import sys
from collections.abc import Sequence
from typing import Any

from robosuite_sa.errors import EXIT_NO_SPACE, DiskFull
from robosuite_sa.scripts._common import (
    CAMERAS,
    check_output_file,
    check_size,
    configure_logging,
    path_argument,
    resolve_name,
    skip_final_collection,
)

__all__ = ["main", "parse_args", "run_playback"]

logger = logging.getLogger(__name__)

#: Divergence above which playback exits with status 1: far above MuJoCo's round-off, far
#: below anything a person would see.
TOLERANCE = 1e-6


def _demo_number(text: str) -> int:
    """``N`` of ``--demo N`` or ``--demo demo_N`` (the group's name, as the file lists it)."""
    number = text.removeprefix("demo_")
    if not number.lstrip("-").isdigit():
        raise argparse.ArgumentTypeError(f"{text!r} is not N or demo_N (N a number)")
    return int(number)


def parse_args(argv: Sequence[str] | None = None) -> argparse.Namespace:
    """Parse the command line."""
    parser = argparse.ArgumentParser(
        prog="robosuite-sa-playback", description=__doc__.split("\n")[0]
    )
    parser.add_argument(
        "file", type=path_argument, help="a demo.hdf5 (or the directory holding one)"
    )
    parser.add_argument(
        "--demo", type=_demo_number, default=None, help="only demo_N: N or demo_N (default: all)"
    )
    parser.add_argument(
        "--use-actions", action="store_true", help="replay the actions instead of the states"
    )
    parser.add_argument("--video", type=path_argument, default=None, help="write an mp4 here")
    parser.add_argument("--camera", default="frontview", help=f"one of {', '.join(CAMERAS)}")
    parser.add_argument("--size", type=int, default=256, help="video width and height")
    parser.add_argument("--no-overlay", action="store_true", help="video without the HUD")
    args = parser.parse_args(argv)
    args.camera = resolve_name(parser, "camera", args.camera, CAMERAS)
    check_size(parser, args.size)
    if args.demo is not None and args.demo < 1:
        parser.error(f"--demo must be at least 1, got {args.demo}")
    if args.file.is_dir():
        args.file = args.file / "demo.hdf5"
    if args.video is not None:
        check_output_file(parser, args.video, "--video")
    return args


def run_playback(args: argparse.Namespace) -> list[Any]:
    """Play back what ``args`` chose; returns one PlaybackResult per demo.

    Raises:
        DemoFileError: for a corrupt or foreign file, or a ``--demo`` it does not hold.
    """
    import h5py

    from robosuite_sa.collection import DemoFileError
    from robosuite_sa.collection.demo_playback import make_playback_env, playback_demo

    demos = _chosen_demos(args)
    results = []
    with h5py.File(args.file, "r") as f:
        env = make_playback_env(f["data"].attrs, offscreen=args.video is not None)
        video = overlay = None
        try:
            if args.video is not None:
                from robosuite_sa.render import BeliefOverlay, VideoRecorder

                video = VideoRecorder(args.video, fps=env.control_freq)
                overlay = None if args.no_overlay else BeliefOverlay()
            for name in demos:
                group = f["data"][name]
                sink = None if video is None else _frame_sink(args, group, video, overlay)
                try:
                    result = playback_demo(
                        env, group, use_actions=args.use_actions, frame_sink=sink, name=name
                    )
                except DemoFileError as exc:
                    raise DemoFileError(f"{args.file}: {exc}") from exc
                results.append(result)
        finally:
            if video is not None:
                video.close()
            env.close()
    return results


def _chosen_demos(args: argparse.Namespace) -> list[str]:
    """The demos of ``args.file`` to play back: all, or the one ``--demo`` names.

    Raises:
        DemoFileError: for a corrupt file, or a ``--demo`` it does not hold.
    """
    from robosuite_sa.collection import DemoFileError, check_hdf5

    demos = list(check_hdf5(args.file).demos)
    if args.demo is None:
        return demos
    name = f"demo_{args.demo}"
    if name not in demos:
        raise DemoFileError(f"{args.file} has no {name}; it holds {', '.join(demos)}")
    return [name]


def _frame_sink(args: argparse.Namespace, group: Any, video: Any, overlay: Any) -> Any:
    """A frame sink that renders the camera, draws the HUD of ``group`` at that step (unless
    ``overlay`` is None) and adds the frame to ``video``."""
    from robosuite_sa.collection.demo_playback import hud_at, waiting_flags
    from robosuite_sa.render import context as render_context

    waiting = waiting_flags(group)

    def sink(t: int, sim_env: Any) -> None:
        frame = render_context.render(sim_env.sim, args.camera, args.size, args.size)
        if overlay is not None:
            overlay.draw_into(frame, hud_at(group, t, waiting))
        video.add_frame(frame)

    return sink


def main(argv: Sequence[str] | None = None) -> int:
    """Console entry point: ``robosuite-sa-playback --help``.

    Exit status: 0 if every demo played back within the tolerance, 1 if one diverged, 2 for
    a corrupt or foreign file, 74 when the disk filled writing ``--video`` (the partial video
    is removed).
    """
    configure_logging(logging.WARNING)
    skip_final_collection()
    args = parse_args(argv)
    from robosuite_sa.collection import DemoFileError

    try:
        results = run_playback(args)
    except DemoFileError as exc:
        print(f"robosuite-sa-playback: error: {exc}", file=sys.stderr)
        return 2
    except DiskFull as exc:  # the video's disk, not the input
        print(f"robosuite-sa-playback: error: {exc}", file=sys.stderr)
        return EXIT_NO_SPACE
    except OSError as exc:  # h5py on a dataset damaged past the checks, or the video
        where = "" if str(exc).startswith("the video") else f"{args.file}: "
        print(f"robosuite-sa-playback: error: {where}{exc}", file=sys.stderr)
        return 2
    how = "actions replayed" if args.use_actions else "states restored"
    print(f"{args.file}: {len(results)} demo(s), {how}")
    for r in results:
        print(
            f"{r.demo}: {r.steps} steps, largest state divergence {r.max_divergence:.3g} "
            f"(step {r.worst_step}), success recorded {r.recorded_success}, "
            f"replayed {r.replayed_success}"
        )
    if args.video is not None:
        print(f"video: {args.video}")
    worst = max(r.max_divergence for r in results)
    return 0 if worst <= TOLERANCE else 1


if __name__ == "__main__":
    raise SystemExit(main())
