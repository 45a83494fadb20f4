"""robosuite-sa-fit: learn the human model from recorded inputs.

``robosuite-sa-fit DIR_OR_FILES... --out fit/`` reads collection directories, session
directories, recorded studies (``robosuite-sa-study --record``) and ``demo.hdf5`` or episode
files, and writes into ``--out``: the communication effect (figure and CSV), beta under both
human models per participant and mode with profile intervals and the held-out comparison, the
paper's hypothesis tested, the simulated operator's parameters fitted per participant as
``participants.json`` (for ``robosuite-sa-study --participants-from``), and ``report.md``.
Details: docs/fit.md.
"""

from __future__ import annotations

import argparse
import logging
import signal
import sys
import time
from collections.abc import Sequence
from pathlib import Path

from robosuite_sa.errors import RobosuiteSAError
from robosuite_sa.scripts._common import configure_logging, skip_final_collection

__all__ = ["main", "parse_args"]

PROG = "robosuite-sa-fit"


#: The most bootstrap resamples: 10**12 was a MemoryError; 10**5 take minutes already.
MAX_RESAMPLES = 100_000


def _path(text: str) -> Path:
    """argparse ``type`` of a path: an empty one would be the current directory."""
    if not text.strip():
        raise argparse.ArgumentTypeError("an empty path; give a file or directory")
    return Path(text)


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog=PROG, description=__doc__.split("\n")[0])
    parser.add_argument(
        "paths",
        nargs="+",
        type=_path,
        metavar="DIR_OR_FILE",
        help="collection, session or recorded-study directories; demo.hdf5 or episode files",
    )
    parser.add_argument("--out", type=_path, required=True, help="output directory")
    parser.add_argument(
        "--skip-bad",
        action="store_true",
        help="skip an episode that cannot be read (listed with its reason) instead of stopping",
    )
    parser.add_argument(
        "--resamples", type=int, default=1000, help="bootstrap resamples (default 1000)"
    )
    parser.add_argument(
        "--no-intervals", action="store_true", help="skip the profile-likelihood intervals"
    )
    parser.add_argument("--force", action="store_true", help="overwrite a fit already in --out")
    parser.add_argument("--no-progress", action="store_true", help="no tqdm bar")
    return parser


def parse_args(argv: Sequence[str] | None = None) -> argparse.Namespace:
    """Parse and check the command line (exit status 2 with a message for a bad option)."""
    from robosuite_sa.checks import check_output_dir

    parser = _parser()
    args = parser.parse_args(argv)
    if not 0 <= args.resamples <= MAX_RESAMPLES:
        parser.error(f"--resamples must be in [0, {MAX_RESAMPLES}], got {args.resamples}")
    for path in args.paths:
        if not path.exists():
            parser.error(f"{path}: no such file or directory")
    if (args.out / "fit.json").exists() and not args.force:
        parser.error(f"--out {args.out} holds a fit already (fit.json); give --force to replace it")
    args.created_out = not args.out.exists()
    try:
        check_output_dir(args.out)
    except RobosuiteSAError as exc:
        parser.error(str(exc))
    return args


def _forget_out(args: argparse.Namespace) -> None:
    """Remove ``--out`` if this run created it and nothing was written into it: bad input
    leaves no trace (an existing directory is left as it was)."""
    if args.created_out:
        try:
            args.out.rmdir()  # only an empty directory
        except OSError:
            pass


def _as_interrupt(signum: int, frame: object) -> None:
    raise KeyboardInterrupt(f"signal {signum}")


def main(argv: Sequence[str] | None = None) -> int:
    """Console entry point: ``robosuite-sa-fit --help``.

    Exit codes: 0 done; 2 a bad option or bad input (the message names the file, the demo and
    the dataset); 130 interrupted.
    """
    configure_logging(logging.WARNING)
    skip_final_collection()
    args = parse_args(argv)
    from robosuite_sa.fit.run import analyse, write_outputs

    started = time.perf_counter()
    previous = signal.signal(signal.SIGTERM, _as_interrupt)
    try:
        result = analyse(
            args.paths,
            skip_bad=args.skip_bad,
            resamples=args.resamples,
            intervals=not args.no_intervals,
            progress=not args.no_progress,
        )
        paths = write_outputs(result, args.out)
    except RobosuiteSAError as exc:
        print(f"{PROG}: error: {exc}", file=sys.stderr)
        _forget_out(args)
        return 2
    except KeyboardInterrupt:
        print(f"{PROG}: interrupted; nothing complete was written", file=sys.stderr)
        _forget_out(args)
        return 130
    finally:
        signal.signal(signal.SIGTERM, previous)
    data = result.data
    print(
        f"{len(data.episodes)} episodes, {sum(e.steps for e in data.episodes)} steps, "
        f"{len(data.participants)} participant(s); {len(data.skipped)} skipped"
    )
    for s in data.skipped:
        print(f"  skipped {s.where}: {s.reason}")
    for name, path in paths.items():
        print(f"{name:>26}: {path}")
    print(f"wall time: {time.perf_counter() - started:.1f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
