"""robosuite-sa-study: the paper's user studies with simulated participants, headless.

``robosuite-sa-study study2 --workers 2 --out out/study2`` runs Study 2 (Seasoning, Drink,
Utensil; learning, communication, aligned; 12 participants) and writes episodes.csv,
summary.json, total_inputs.png, input_magnitude_over_time.png and report.md.
``study1`` runs ReachCube's three layouts with and without the interface (10 participants).
``sweep`` runs the sensitivity sweep over two operator parameters (docs/study.md).
"""

from __future__ import annotations

import argparse
import logging
import time
from collections.abc import Sequence
from pathlib import Path

from robosuite_sa.assist.config import MODES, PRESETS
from robosuite_sa.scripts._common import configure_logging, resolve_name

__all__ = ["main", "parse_args"]

logger = logging.getLogger(__name__)


def parse_args(argv: Sequence[str] | None = None) -> argparse.Namespace:
    """Parse and check the command line; unknown names exit with the allowed values."""
    parser = argparse.ArgumentParser(prog="robosuite-sa-study", description=__doc__.split("\n")[0])
    parser.add_argument("study", choices=("study1", "study2", "sweep"), help="what to run")
    parser.add_argument("--participants", type=int, default=None, help="simulated participants")
    parser.add_argument("--tasks", nargs="+", default=None, help="task names (or ReachCube/1)")
    parser.add_argument("--modes", nargs="+", default=None, help=f"of {', '.join(MODES)}")
    parser.add_argument("--seed", type=int, default=0, help="master seed")
    parser.add_argument("--out", type=Path, default=None, help="output directory")
    parser.add_argument("--workers", type=int, default=1, help="worker processes")
    parser.add_argument("--horizon", type=int, default=1000, help="control steps at most")
    parser.add_argument("--preset", default="paper", help=f"one of {', '.join(PRESETS)}")
    parser.add_argument("--no-progress", action="store_true", help="no tqdm bar")
    parser.add_argument(
        "--grid",
        nargs="+",
        default=None,
        metavar="FIELD=V1,V2,...",
        help="sweep: two operator parameters and their values",
    )
    args = parser.parse_args(argv)
    if args.participants is not None and args.participants < 1:
        parser.error(f"--participants must be at least 1, got {args.participants}")
    if args.workers < 1:
        parser.error(f"--workers must be at least 1, got {args.workers}")
    if args.horizon < 1:
        parser.error(f"--horizon must be at least 1, got {args.horizon}")
    args.preset = resolve_name(parser, "preset", args.preset, PRESETS)
    if args.modes:
        args.modes = [resolve_name(parser, "mode", m, MODES) for m in args.modes]
    if args.out is None:
        args.out = Path("out") / args.study
    return args


def _grid(spec: Sequence[str] | None) -> dict[str, list[float]]:
    from robosuite_sa.study.sweep import DEFAULT_GRID

    if not spec:
        return {k: list(v) for k, v in DEFAULT_GRID.items()}
    grid: dict[str, list[float]] = {}
    for item in spec:
        name, _, values = item.partition("=")
        grid[name] = [float(v) for v in values.split(",") if v]
    return grid


def main(argv: Sequence[str] | None = None) -> int:
    """Console entry point: ``robosuite-sa-study --help``."""
    configure_logging(logging.WARNING)
    args = parse_args(argv)
    from robosuite_sa.study.report import write_outputs
    from robosuite_sa.study.runner import run_study, study_preset

    started = time.perf_counter()
    if args.study == "sweep":
        from robosuite_sa.study.sweep import run_sweep

        paths = run_sweep(
            _grid(args.grid),
            out=args.out,
            participants=args.participants or 4,
            tasks=args.tasks or ["Utensil"],
            modes=args.modes or ["communication", "aligned"],
            seed=args.seed,
            horizon=args.horizon,
            preset=args.preset,
            workers=args.workers,
            progress=not args.no_progress,
        )
    else:
        spec = study_preset(
            args.study,
            participants=args.participants,
            tasks=args.tasks,
            modes=args.modes,
            seed=args.seed,
            horizon=args.horizon,
            preset=args.preset,
        )
        print(
            f"robosuite-sa study {spec.name}: {spec.participants} participants, "
            f"{len(spec.conditions)} task variant(s), modes {', '.join(spec.modes)}, "
            f"{args.workers} worker(s)"
        )
        result = run_study(spec, workers=args.workers, progress=not args.no_progress)
        paths = write_outputs(result, args.out)
        print((args.out / "report.md").read_text())
    for name, path in paths.items():
        print(f"{name:>14}: {path}")
    print(f"wall time: {time.perf_counter() - started:.1f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
