"""robosuite-sa-online: the paper's online study, as a web survey participants open in a browser.

Subcommands (docs/online.md):

- ``serve --out DIR [--host 127.0.0.1] [--port 8000] [--settings FILE] [--questionnaire FILE]
  [--animation-s 3]``: the survey, at ``http://HOST:PORT/start`` (each visit enrols a new
  participant and sends them to their own link, ``/p/<token>``); answers go to
  ``DIR/online.sqlite``. Restarting on the same DIR goes on with every committed answer; the
  settings and questionnaire of the first start are kept in DIR and used again.
- ``export DIR... --out CSV``: one row per answer.
- ``report DIR... --out R``: the paper's analysis (``R/report.md``, ``report.json``,
  ``let_go.png``).
- ``simulate --url URL --participants N [--browsers 4] [--seed 0] [--careless 0]``: simulated
  respondents answering the real pages in headless Chromium.

Exit status: 0 done, 2 bad input (a message names it), 1 a failure.
"""

from __future__ import annotations

import argparse
import logging
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

from robosuite_sa.errors import RobosuiteSAError

if TYPE_CHECKING:
    from robosuite_sa.online.app import OnlineStudy

__all__ = ["main"]

PROG = "robosuite-sa-online"
log = logging.getLogger(PROG)
SETTINGS_COPY = "settings.toml"
QUESTIONNAIRE_COPY = "questionnaire.toml"


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog=PROG, description=__doc__.split("\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)
    serve = sub.add_parser("serve", help="run the survey's web server")
    serve.add_argument("--out", type=Path, required=True, help="the study's directory")
    serve.add_argument("--host", default="127.0.0.1")
    serve.add_argument("--port", type=int, default=8000)
    serve.add_argument("--settings", type=Path, help="settings TOML (default: the paper's five)")
    serve.add_argument(
        "--questionnaire", type=Path, help="questionnaire TOML (default: the paper's Study 1)"
    )
    serve.add_argument(
        "--animation-s", type=float, default=3.0, help="seconds the motion plays (0.05-60)"
    )
    export = sub.add_parser("export", help="one CSV row per answer")
    export.add_argument("dirs", nargs="+", type=Path)
    export.add_argument("--out", type=Path, required=True)
    report = sub.add_parser("report", help="the paper's analysis")
    report.add_argument("dirs", nargs="+", type=Path)
    report.add_argument("--out", type=Path, required=True)
    simulate = sub.add_parser("simulate", help="simulated respondents in headless Chromium")
    simulate.add_argument("--url", required=True, help="the server, e.g. http://127.0.0.1:8000")
    simulate.add_argument("--participants", type=int, required=True)
    simulate.add_argument("--browsers", type=int, default=4, help="browsers at once (1-32)")
    simulate.add_argument("--seed", type=int, default=0)
    simulate.add_argument(
        "--careless", type=float, default=0.0, help="share failing the qualifying question"
    )
    return parser


def _study(args: argparse.Namespace) -> OnlineStudy:
    from robosuite_sa.durable import write_text
    from robosuite_sa.online.app import OnlineStudy
    from robosuite_sa.online.settings import SettingsError, load_settings
    from robosuite_sa.session.questionnaire import Questionnaire, default_questionnaire

    if not 0.05 <= args.animation_s <= 60.0:
        raise SettingsError(f"--animation-s must be in [0.05, 60], got {args.animation_s}")
    if not 1 <= args.port <= 65535:
        raise SettingsError(f"--port must be in [1, 65535], got {args.port}")
    out: Path = args.out
    if out.exists() and not out.is_dir():
        raise SettingsError(f"--out {out}: not a directory")
    out.mkdir(parents=True, exist_ok=True)
    kept_settings, kept_q = out / SETTINGS_COPY, out / QUESTIONNAIRE_COPY
    if args.settings is not None:
        settings = load_settings(args.settings)
        text = args.settings.read_text(encoding="utf-8")
        if kept_settings.exists() and kept_settings.read_text(encoding="utf-8") != text:
            raise SettingsError(
                f"--out {out} was started with other settings ({kept_settings}); use them "
                "(leave out --settings) or start a new directory"
            )
        write_text(kept_settings, text)
    elif kept_settings.exists():
        settings = load_settings(kept_settings)
    else:
        settings = load_settings(None)
    if args.questionnaire is not None:
        questionnaire = Questionnaire.from_file(args.questionnaire)
        text = args.questionnaire.read_text(encoding="utf-8")
        if kept_q.exists() and kept_q.read_text(encoding="utf-8") != text:
            raise SettingsError(f"--out {out} was started with another questionnaire ({kept_q})")
        write_text(kept_q, text)
    elif kept_q.exists():
        questionnaire = Questionnaire.from_file(kept_q)
    else:
        questionnaire = default_questionnaire("study1")
    return OnlineStudy(out, settings, questionnaire, args.animation_s)


def _serve(args: argparse.Namespace) -> int:
    import uvicorn

    from robosuite_sa.online.app import create_app

    study = _study(args)
    app = create_app(study)
    log.warning(
        "%s: serving %s at http://%s:%d/start (answers in %s)",
        PROG,
        study.settings.name,
        args.host,
        args.port,
        args.out / "online.sqlite",
    )
    uvicorn.run(app, host=args.host, port=args.port, log_level="warning")
    return 0


def _expected(dirs: list[Path]) -> int:
    from robosuite_sa.online.app import CONDITIONS
    from robosuite_sa.online.settings import load_settings

    kept = dirs[0] / SETTINGS_COPY
    settings = load_settings(kept if kept.exists() else None)
    return len(settings.settings) * len(CONDITIONS)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; the exit status."""
    args = _parser().parse_args(argv)
    # not scripts._common's configure_logging: that module imports robosuite, which nothing
    # here needs (the server starts in 0.4 s without it)
    level = logging.INFO if args.command == "simulate" else logging.WARNING
    logging.basicConfig(level=level, format="%(levelname)s %(name)s: %(message)s")
    try:
        if args.command == "serve":
            return _serve(args)
        if args.command == "export":
            from robosuite_sa.online.analysis import export_csv

            n = export_csv(args.dirs, args.out)
            print(f"{n} answers -> {args.out}")
            return 0
        if args.command == "report":
            from robosuite_sa.online.analysis import render_report

            summary = render_report(args.dirs, args.out, _expected(args.dirs))
            print(
                f"{summary['analysed']} of {summary['participants']} participants analysed "
                f"-> {args.out / 'report.md'}"
            )
            return 0
        from robosuite_sa.online.respondent import simulate

        if not 1 <= args.participants <= 1000:
            raise RobosuiteSAError(f"--participants must be in [1, 1000], got {args.participants}")
        if not 1 <= args.browsers <= 32:
            raise RobosuiteSAError(f"--browsers must be in [1, 32], got {args.browsers}")
        if not 0.0 <= args.careless <= 1.0:
            raise RobosuiteSAError(f"--careless must be in [0, 1], got {args.careless}")
        results = simulate(
            args.url,
            args.participants,
            browsers=args.browsers,
            seed=args.seed,
            careless=args.careless,
        )
        done = sum(r.finished for r in results)
        print(f"{done} of {len(results)} respondents finished")
        return 0
    except (RobosuiteSAError, FileNotFoundError) as err:
        print(f"{PROG}: {err}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
