"""The online study's web app (Starlette), and its participant flow.

Why Starlette under uvicorn: the app is a handful of server-rendered pages and one form post
per page; Starlette is the small ASGI toolkit FastAPI itself is built on, with nothing this
needs left out (routing, responses, exception handlers, a test client), and uvicorn is the
ASGI server both recommend. FastAPI's request models and OpenAPI pages would add a dependency
tree for an API nobody calls.

The flow of a participant (``step`` counts the pages answered): 0 the instructions, 1 the
qualifying question (a wrong answer ends the survey, recorded as not qualified), then one
interaction per (setting, condition) in the order of the participant's row of the sessions'
balanced Latin square (:func:`robosuite_sa.session.latin.balanced_latin_square`; participant
``P``, numbered in enrolment order from 1, runs row ``(P - 1) mod R``), then the
questionnaire's ``session`` items on one page, then the end. The page shown is always the one
for the participant's next unanswered step, computed from the database, so a reload, the back
button or a restarted server all land on it. Routes:

- ``GET /``: what the server is; ``GET /start``: enrol a new participant (a random token) and
  go to their link; ``GET /p/<token>``: their current page; ``POST /p/<token>``: an answer
  (``application/x-www-form-urlencoded``, at most :data:`MAX_BODY` bytes: ``step`` and
  ``choice``, ``response_ms`` in interactions, one field per item in the questionnaire).

An answer to a step already answered redirects to the current page and changes nothing; an
answer to a later step (out of order) is 409; a malformed or oversized request 400 or 413; an
unknown token 404: each a clear page, and logged. Nothing here reads or writes another
participant's answers, and the export and the report exist only on the command line.
"""

from __future__ import annotations

import logging
import math
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any
from urllib.parse import parse_qs

from starlette.applications import Starlette
from starlette.exceptions import HTTPException
from starlette.requests import Request
from starlette.responses import HTMLResponse, RedirectResponse, Response
from starlette.routing import Route

from robosuite_sa.online import pages
from robosuite_sa.online.motion import Motion, robot_motion
from robosuite_sa.online.settings import StudySettings
from robosuite_sa.online.store import Answer, Participant, Store
from robosuite_sa.session.latin import balanced_latin_square
from robosuite_sa.session.questionnaire import Questionnaire

__all__ = ["CONDITIONS", "MAX_BODY", "OnlineStudy", "create_app"]

log = logging.getLogger(__name__)

CONDITIONS: tuple[str, ...] = ("with_interface", "without_interface")
#: The step of the first round (0 the instructions, 1 the qualifying question).
FIRST_ROUND_STEP = 2
#: The largest request body accepted (bytes).
MAX_BODY = 4096
#: The longest response time stored (ms): a participant may leave a page open for an hour.
MAX_RESPONSE_MS = 3_600_000.0


@dataclass
class OnlineStudy:
    """A study: its settings, its questionnaire, where its answers go, and the motion shown.

    Args:
        directory: the study's directory (its database, :mod:`robosuite_sa.online.store`).
        settings: the settings (:func:`~robosuite_sa.online.settings.load_settings`).
        questionnaire: the Likert items asked at the end (its ``session`` items).
        animation_s: how long the page plays the robot's motion, in seconds.
    """

    directory: Path
    settings: StudySettings
    questionnaire: Questionnaire
    animation_s: float = 3.0
    store: Store = field(init=False)
    motions: dict[str, Motion] = field(init=False)
    cells: list[tuple[str, str]] = field(init=False)
    square: list[list[int]] = field(init=False)

    def __post_init__(self) -> None:
        self.directory = Path(self.directory)
        self.store = Store(self.directory)
        self.motions = {s.id: robot_motion(s, self.settings.steps) for s in self.settings.settings}
        self.cells = [(s.id, c) for s in self.settings.settings for c in CONDITIONS]
        self.square = balanced_latin_square(len(self.cells))

    @property
    def goal(self) -> str:
        """The goal's name (the first setting's; the instructions name it)."""
        return self.settings.settings[0].goal.name

    def order(self, number: int) -> list[tuple[str, str]]:
        """The (setting, condition) cells in participant ``number``'s order."""
        row = self.square[(number - 1) % len(self.square)]
        return [self.cells[i] for i in row]

    def steps(self, number: int) -> list[tuple[str, Any]]:
        """The participant's pages in order: ``(kind, detail)``."""
        out: list[tuple[str, Any]] = [("instructions", None), ("qualify", None)]
        out += [("interaction", cell) for cell in self.order(number)]
        if self.questionnaire.at_end():
            out.append(("questionnaire", None))
        return out

    def qualify_options(self) -> list[str]:
        """The qualifying question's options: the objects of the first setting."""
        return [o.name for o in self.settings.settings[0].objects]


def _html(text: str, status: int = 200) -> HTMLResponse:
    return HTMLResponse(text, status_code=status, headers={"Cache-Control": "no-store"})


def _refuse(status: int, message: str, request: Request) -> HTMLResponse:
    log.warning("%s %s refused (%d): %s", request.method, request.url.path, status, message)
    return _html(pages.error_page(status, message), status)


def create_app(study: OnlineStudy) -> Starlette:
    """The Starlette app of ``study``."""

    def current(participant: Participant) -> tuple[int, list[tuple[str, Any]]]:
        return study.store.answered_steps(participant.number), study.steps(participant.number)

    def page(participant: Participant) -> str:
        if participant.qualified is False:
            return pages.ineligible_page()
        step, steps = current(participant)
        if step >= len(steps):
            return pages.done_page()
        kind, detail = steps[step]
        if kind == "instructions":
            return pages.instructions_page(step, study.goal, len(study.cells))
        if kind == "qualify":
            return pages.qualify_page(step, study.qualify_options())
        if kind == "interaction":
            sid, condition = detail
            return pages.interaction_page(
                step,
                step - FIRST_ROUND_STEP + 1,
                len(study.cells),
                study.settings.setting(sid),
                study.motions[sid],
                condition == "with_interface",
                round(study.animation_s * 1000),
            )
        q = study.questionnaire
        return pages.questionnaire_page(step, q.intro or "", q.at_end(), q.scale)

    async def landing(request: Request) -> Response:
        return _html(pages.landing_page())

    async def start(request: Request) -> Response:
        participant = study.store.enrol()
        log.info("participant %d enrolled", participant.number)
        return RedirectResponse(f"/p/{participant.token}", status_code=303)

    def _participant(request: Request) -> Participant | None:
        token = request.path_params["token"]
        if len(token) > 64:
            return None
        return study.store.participant(token)

    async def show(request: Request) -> Response:
        participant = _participant(request)
        if participant is None:
            return _refuse(404, "This link is not one of this study's. Please check it.", request)
        return _html(page(participant))

    async def answer(request: Request) -> Response:
        participant = _participant(request)
        if participant is None:
            return _refuse(404, "This link is not one of this study's. Please check it.", request)
        length = request.headers.get("content-length")
        if length is not None and (not length.isdigit() or int(length) > MAX_BODY):
            return _refuse(413, f"The answer is larger than {MAX_BODY} bytes.", request)
        body = b""
        async for chunk in request.stream():
            body += chunk
            if len(body) > MAX_BODY:
                return _refuse(413, f"The answer is larger than {MAX_BODY} bytes.", request)
        kind = request.headers.get("content-type", "").split(";")[0].strip()
        if kind != "application/x-www-form-urlencoded":
            return _refuse(400, "The answer must be a form (urlencoded).", request)
        try:
            form = {
                k: v[-1] for k, v in parse_qs(body.decode("utf-8"), strict_parsing=False).items()
            }
        except UnicodeDecodeError:
            return _refuse(400, "The answer is not UTF-8 text.", request)
        return _store(request, participant, form)

    def _store(request: Request, participant: Participant, form: dict[str, str]) -> Response:
        here = f"/p/{participant.token}"
        raw = form.get("step", "")
        if not raw.isdigit() or len(raw) > 4:
            return _refuse(400, "The answer does not say which page it is for.", request)
        step = int(raw)
        now, steps = current(participant)
        if participant.qualified is False or step < now:  # answered already: show the current
            return RedirectResponse(here, status_code=303)
        if step > now or step >= len(steps):
            return _refuse(409, "This answer is for a page you have not reached.", request)
        kind, detail = steps[step]
        choice = form.get("choice", "")
        base = {"participant": participant.number, "step": step, "kind": kind}
        made = time.time()
        qualified = None
        if kind == "instructions":
            if choice != "continue":
                return _refuse(400, "Unknown choice on the instructions.", request)
            rows = [Answer(**base, created=made, choice=choice)]
        elif kind == "qualify":
            if choice not in study.qualify_options():
                return _refuse(400, "Please pick one of the objects.", request)
            qualified = choice == study.goal
            rows = [Answer(**base, created=made, choice=choice)]
        elif kind == "interaction":
            sid, condition = detail
            allowed = ["continue"] + [
                f"steer:{o.name}" for o in study.settings.setting(sid).objects
            ]
            if choice not in allowed:
                return _refuse(400, "Unknown choice for this round.", request)
            try:
                ms = float(form.get("response_ms", ""))
            except ValueError:
                ms = math.nan
            if not math.isfinite(ms) or not 0.0 <= ms <= MAX_RESPONSE_MS:
                return _refuse(400, "The round's response time is missing or not a time.", request)
            rows = [
                Answer(
                    **base,
                    created=made,
                    setting=sid,
                    condition=condition,
                    choice=choice,
                    response_ms=ms,
                )
            ]
        else:
            rows = []
            points = study.questionnaire.scale.points
            for item in study.questionnaire.at_end():
                raw_value = form.get(item.id, "")
                if not raw_value.isdigit() or not 1 <= int(raw_value) <= points:
                    return _refuse(400, f"Please answer every question (1 to {points}).", request)
                rows.append(Answer(**base, created=made, item=item.id, value=int(raw_value)))
        stored = study.store.add(rows, qualified=qualified)
        if not stored:
            log.info("participant %d: step %d sent again, kept once", participant.number, step)
        return RedirectResponse(here, status_code=303)

    async def not_found(request: Request, exc: Exception) -> Response:
        status = exc.status_code if isinstance(exc, HTTPException) else 404
        message = {404: "There is no such page.", 405: "This page does not take that request."}
        return _refuse(status, message.get(status, "The request was refused."), request)

    async def failed(request: Request, exc: Exception) -> Response:
        log.exception("%s %s failed", request.method, request.url.path, exc_info=exc)
        return _html(pages.error_page(500, "Something went wrong on the server."), 500)

    return Starlette(
        routes=[
            Route("/", landing),
            Route("/start", start),
            Route("/p/{token}", show, methods=["GET"]),
            Route("/p/{token}", answer, methods=["POST"]),
        ],
        exception_handlers={HTTPException: not_found, Exception: failed},
    )
