"""``robosuite-sa-study report DIR... --out REPORT_DIR``: the study report of session
directories (the analysis is :func:`robosuite_sa.session.report.write_report`)."""

from __future__ import annotations

import argparse
import logging
import sys
from collections.abc import Sequence

from robosuite_sa.errors import RobosuiteSAError
from robosuite_sa.scripts._common import configure_logging, path_argument, skip_final_collection
from robosuite_sa.session.report import write_report

__all__ = ["main"]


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
    try:
        paths = write_report(args.directories, args.out)
    except RobosuiteSAError as exc:
        print(f"robosuite-sa-study report: error: {exc}", file=sys.stderr)
        return 2
    for name, path in paths.items():
        print(f"{name:>14}: {path}")
    return 0
