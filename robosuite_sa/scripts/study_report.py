"""``robosuite-sa-study report DIR... --out REPORT_DIR``: the study report of session
directories (the analysis is :func:`robosuite_sa.session.report.write_report`)."""

from __future__ import annotations

import argparse
import logging
import sys
from collections.abc import Sequence
from pathlib import Path

from robosuite_sa.errors import RobosuiteSAError
from robosuite_sa.scripts._common import configure_logging, path_argument, skip_final_collection
from robosuite_sa.session.report import write_report

__all__ = ["main"]


def _check_out(out: Path, inputs: Sequence[Path]) -> None:
    """``--out`` is a directory of its own: not inside an input session, not a study's or a
    session's directory (whose episodes.csv and report.md it would overwrite), writable.

    Raises:
        InvalidConfig: naming ``--out`` and what it is.
    """
    from robosuite_sa.checks import check_output_dir
    from robosuite_sa.errors import InvalidConfig

    target = out.resolve()
    for d in inputs:
        source = Path(d).resolve()
        if target == source or source in target.parents:
            raise InvalidConfig(
                f"--out {out} is inside the session directory {d}; give a directory of its own"
            )
    for marker in ("run.json", "episodes.jsonl", "session.json"):
        if (out / marker).exists():
            raise InvalidConfig(
                f"--out {out} holds a study or a session ({marker}); the report would "
                "overwrite its files: give a new directory"
            )
    check_output_dir(out)


def main(argv: Sequence[str] | None = None) -> int:
    """``robosuite-sa-study report DIR... --out REPORT_DIR`` (exit 2 on a bad directory)."""
    configure_logging(logging.WARNING)
    skip_final_collection()
    parser = argparse.ArgumentParser(
        prog="robosuite-sa-study report",
        description="The study report of session directories (robosuite-sa-session --out), "
        "merged: the tables, tests and figures of a simulated study, and the questionnaire.",
    )
    parser.add_argument("directories", nargs="+", type=path_argument, metavar="DIR")
    parser.add_argument("--out", type=path_argument, required=True, metavar="REPORT_DIR")
    args = parser.parse_args(argv)
    created = not args.out.exists()
    try:
        _check_out(args.out, args.directories)
        paths = write_report(args.directories, args.out)
    except RobosuiteSAError as exc:
        if created and args.out.is_dir() and not any(args.out.iterdir()):
            args.out.rmdir()  # bad input leaves no trace
        print(f"robosuite-sa-study report: error: {exc}", file=sys.stderr)
        return 2
    for name, path in paths.items():
        print(f"{name:>14}: {path}")
    return 0
