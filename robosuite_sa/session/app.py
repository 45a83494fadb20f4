"""One participant's session: the screens, the trials and the questionnaire, in the design's
order, written as each ends.

:class:`Session` runs what is left of a session directory (everything, for a new one):

1. per trial of the design (:mod:`.design`), an instruction screen (the task, the item to use,
   whether the robot helps and whether it shows what it believes); Start begins the trial;
2. the trial (:mod:`.trial`), paced at the control rate by the one episode loop, the window
   showing the camera as teleop shows it (:func:`~robosuite_sa.render.live.live_view`); Back
   asks "give up?" (A: yes, B: go on);
3. its demonstration and its row, written durably (the demo first, then the row, which is
   what makes the trial count as done);
4. a result screen; there the researcher's R marks the trial invalid and runs it again
   (recorded in ``invalid.jsonl``; the new attempt's row says ``repeated``);
5. after each condition's trial, the questionnaire's items for its mode, one at a time,
   each answer durable as it is confirmed; at the end, the items asked once.

A resumed session starts at the first trial with no valid row, and asks any item of a
finished condition not answered yet.
"""

from __future__ import annotations

import json
import logging
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from robosuite_sa.assist import AssistConfig
from robosuite_sa.collection.episode_file import episode_path, interrupts_deferred, write_episode
from robosuite_sa.errors import InvalidConfig, RobosuiteSAError
from robosuite_sa.session.design import PlannedTrial, SessionDesign, build_design
from robosuite_sa.session.questionnaire import AnswerSheet, Item, Questionnaire
from robosuite_sa.session.record import SESSION_KIND, SessionRecord
from robosuite_sa.session.trial import Trial, TrialEnvs, TrialOutcome, now

__all__ = [
    "DEVICES",
    "Progress",
    "Session",
    "SessionOptions",
    "SessionQuit",
    "attempt_index",
    "instruction_text",
    "journal_key",
]

logger = logging.getLogger(__name__)

DEVICES = ("gamepad", "keyboard", "sim")
SCREEN_HZ = 60.0
"""Frames per second of the screens between trials (unpaced sessions: as fast as it goes)."""

_MODE_WORDS = {
    "teleop": "You control the robot on your own. It will not help.",
    "learning": "The robot will try to help you. It will not show what it thinks you want.",
    "communication": "The robot will try to help you, and it will show on the screen which "
    "item it thinks you want.",
    "aligned": "The robot will try to help you, and it will show on the screen which item it "
    "thinks you want.",
}


class SessionQuit(RobosuiteSAError, RuntimeError):
    """The window was closed: the session stops as on Ctrl-C (resume it later)."""


@dataclass(frozen=True, kw_only=True)
class SessionOptions:
    """What a session runs: the study, the participant and the command line's options."""

    study: str
    participant: int
    device: str = "gamepad"
    tasks: tuple[str, ...] | None = None
    modes: tuple[str, ...] | None = None
    practice: int = 1
    horizon: int = 1000
    preset: str = "paper"
    seed: int = 0
    size: int = 512
    camera: str = "operatorview"
    questionnaire: str | None = None
    """A questionnaire TOML file (None: the package's set of the study)."""
    answers: str | None = None
    """``--device sim``: the simulated participant's answers file (None: the default)."""
    max_fr: float | None = None
    """Control steps per second (None: the env's control rate; 0: unpaced, for dry runs)."""
    scene: bool = True
    """Show the camera during trials (off: a plain screen, no MuJoCo rendering)."""

    def __post_init__(self) -> None:
        if self.device not in DEVICES:
            raise InvalidConfig(
                f"--device must be one of {', '.join(DEVICES)}, got {self.device!r}"
            )
        if self.answers is not None and self.device != "sim":
            raise InvalidConfig("--answers is for --device sim (a person answers on the pad)")
        if self.max_fr is not None and (
            isinstance(self.max_fr, bool)
            or not isinstance(self.max_fr, int | float)
            or not 0 <= self.max_fr <= 1000
        ):
            raise InvalidConfig(
                f"--max-fr must be 0 (unpaced) to 1000 steps/s, got {self.max_fr!r}"
            )

    def to_dict(self) -> dict[str, Any]:
        """The options as ``run.json`` keeps them."""
        data = asdict(self)
        for key in ("tasks", "modes"):
            if data[key] is not None:
                data[key] = list(data[key])
        return data

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> SessionOptions:
        """The options of a ``run.json``."""
        data = dict(data)
        for key in ("tasks", "modes"):
            if data.get(key) is not None:
                data[key] = tuple(data[key])
        try:
            return cls(**data)
        except TypeError as exc:
            raise InvalidConfig(f"run.json's options are not a session's: {exc}") from None

    def design(self) -> SessionDesign:
        """The participant's design."""
        return build_design(
            self.study,
            self.participant,
            tasks=self.tasks,
            modes=self.modes,
            practice=self.practice,
            horizon=self.horizon,
            preset=self.preset,
            seed=self.seed,
        )


def journal_key(study: str, planned: PlannedTrial, attempt: int) -> str:
    """The trial attempt's key in ``episodes.jsonl`` (the study journal's four fields, the
    first naming the trial and attempt: a practice, or a repeat, is a record of its own)."""
    spec = planned.spec
    return json.dumps(
        [f"{study}/{planned.trial_id}/{attempt}", spec.participant, spec.condition, spec.mode]
    )


def attempt_index(trial: int, attempt: int) -> int:
    """The episode file number of a trial's attempt: ``ep_TTTTAA.hdf5`` (trial 3, attempt 1:
    ``ep_000301.hdf5``)."""
    return trial * 100 + attempt


@dataclass
class Progress:
    """What a session directory holds: the attempts of each trial and the answers."""

    attempts: dict[str, list[int]] = field(default_factory=dict)
    """Per trial id, the attempts with a row, in order."""
    invalid: set[tuple[str, int]] = field(default_factory=set)
    answered: set[tuple[str, str]] = field(default_factory=set)
    """``(trial id, item id)`` of every answer given (``end`` for the session's items)."""

    @classmethod
    def read(cls, record: SessionRecord) -> Progress:
        """The progress of ``record``'s directory."""
        progress = cls()
        for entry in record.entries():
            row = entry["row"]
            progress.attempts.setdefault(row["trial_id"], []).append(int(row["attempt"]))
        progress.invalid = {(e["trial_id"], int(e["attempt"])) for e in record.invalid.entries}
        progress.answered = {(e["trial_id"], e["item"]) for e in record.answers.entries}
        return progress

    def done(self, trial_id: str) -> bool:
        """Whether the trial has a valid attempt."""
        return any((trial_id, a) not in self.invalid for a in self.attempts.get(trial_id, []))

    def next_attempt(self, trial_id: str) -> int:
        """The number of the trial's next attempt (1 for its first)."""
        return max(self.attempts.get(trial_id, [0])) + 1


class Session:
    """Runs a session directory to its end.

    Args:
        record: the open (locked) session directory.
        options: its options.
        design: its design (``session.json``'s).
        questionnaire: its questionnaire.
        io: the window, the screens and the input (:class:`~robosuite_sa.session.io.SessionIO`).
    """

    def __init__(
        self,
        record: SessionRecord,
        options: SessionOptions,
        design: SessionDesign,
        questionnaire: Questionnaire,
        io: Any,
    ) -> None:
        self.record, self.options, self.design = record, options, design
        self.questionnaire = questionnaire
        self.io = io
        self.progress = Progress.read(record)
        self.envs = TrialEnvs(record.out / "demos", offscreen=options.scene)
        self.sheet: AnswerSheet | None = None
        if options.device == "sim":
            self.sheet = (
                AnswerSheet.from_file(questionnaire, options.answers)
                if options.answers
                else AnswerSheet(questionnaire)
            )
        self.trials_run = 0

    # ------------------------------------------------------------------ where it stands
    def first_unfinished(self) -> PlannedTrial | None:
        """The first trial with no valid row (None: every trial is done)."""
        return next((t for t in self.design.trials if not self.progress.done(t.trial_id)), None)

    def describe_start(self) -> str:
        """Where the session starts, in one sentence (``resumes at trial t05 ...``)."""
        total = len(self.design.trials)
        done = sum(self.progress.done(t.trial_id) for t in self.design.trials)
        nxt = self.first_unfinished()
        who = f"participant {self.design.participant}, {self.design.study}"
        if nxt is None:
            return f"{who}: every trial is done ({done} of {total}); asking what is unanswered"
        what = f"trial {nxt.trial_id} ({nxt.spec.condition}, {nxt.spec.mode}" + (
            ", practice)" if nxt.practice else ")"
        )
        if done == 0 and not self.progress.answered:
            return f"{who}: starts at {what}, {total} trials"
        return f"{who}: resumes at {what}; {done} of {total} trials done"

    # ------------------------------------------------------------------ the session
    def run(self) -> None:
        """Run every unfinished trial and unanswered item, in the design's order."""
        try:
            # the input device first: a session resumed after its last trial still asks
            # its questions on the pad
            self.io.prepare_env(self.envs.get(self.design.trials[0].spec).env)
            for planned in self.design.trials:
                if not self.progress.done(planned.trial_id):
                    self._run_until_valid(planned)
                if not planned.practice:
                    items = self.questionnaire.after_condition(planned.spec.mode)
                    self._ask(items, planned.trial_id, planned)
            self._ask(self.questionnaire.at_end(), "end", None)
            self.io.message(
                "thanks",
                "Thank you!",
                "The session is over. Please tell the researcher that you are done.",
                "Press Start to close",
            )
        finally:
            self._gather()
            self.envs.close()

    def _run_until_valid(self, planned: PlannedTrial) -> None:
        while True:
            attempt = self.progress.next_attempt(planned.trial_id)
            outcome = self._trial(planned, attempt)
            if not self.io.result(planned, outcome):
                return
            with interrupts_deferred():
                self.record.invalid.append(
                    {
                        "trial_id": planned.trial_id,
                        "trial": planned.trial,
                        "attempt": attempt,
                        "marked_at": now(),
                    }
                )
            self.progress.invalid.add((planned.trial_id, attempt))
            logger.info(
                "trial %s attempt %d marked invalid; running it again", planned.trial_id, attempt
            )

    def _trial(self, planned: PlannedTrial, attempt: int) -> TrialOutcome:
        spec = planned.spec
        te = self.envs.get(spec)
        path = episode_path(te.demo_dir / "episodes", attempt_index(planned.trial, attempt))
        if path.exists():  # written, then killed before its row: that trial runs again
            logger.warning(
                "%s has no row in episodes.jsonl (killed before it); running the trial again", path
            )
            path.unlink()
        self.io.prepare_env(te.env)
        trial = Trial(te, spec, self.io.belief_listeners())
        logger.info("trial %s attempt %d starts", planned.trial_id, attempt)
        self.io.instruction(planned, self._instruction(planned, trial), len(self.design.trials))
        source = self.io.trial_source(te.env, spec, trial.config)
        rate = self.options.max_fr
        rate_hz = float(te.env.control_freq) if rate is None else (rate or None)
        with self.io.trial_view(trial.wrapper) as idle:
            outcome = trial.run(source, rate_hz=rate_hz, idle=idle)
        gave_up = bool(getattr(source, "gave_up", False))
        row = outcome.row
        row.update(
            {
                "study": self.design.study,
                "trial": planned.trial,
                "trial_id": planned.trial_id,
                "attempt": attempt,
                "practice": planned.practice,
                "repeated": attempt > 1,
                "ended": "gave_up" if gave_up else outcome.result.ended,
                "device": self.options.device,
                "demo": "",
            }
        )
        with interrupts_deferred():  # a finished trial is written to its end
            if outcome.episode is not None:
                write_episode(path, outcome.episode, te.session_attrs)
                row["demo"] = str(path.relative_to(self.record.out))
            self.record.journal.append(
                journal_key(self.design.study, planned, attempt), spec, row, outcome.trace
            )
        self.progress.attempts.setdefault(planned.trial_id, []).append(attempt)
        self.trials_run += 1
        logger.info(
            "trial %s (%s, %s%s): %s in %d steps, %d inputs; %.1f steps/s, %d late",
            planned.trial_id,
            spec.condition,
            spec.mode,
            ", practice" if planned.practice else "",
            "success" if row["success"] else row["ended"],
            row["steps"],
            row["total_inputs"],
            row["achieved_hz"],
            row["late_steps"],
        )
        return outcome

    def _instruction(self, planned: PlannedTrial, trial: Trial) -> tuple[str, str]:
        from robosuite_sa.collection.lerobot_export import task_sentence

        rounds = [t for t in self.design.trials if not t.practice]
        number = rounds.index(planned) + 1 if not planned.practice else 0
        give_up = "Esc" if self.options.device == "keyboard" else "Back"
        return instruction_text(planned, task_sentence(trial.te.env), number, len(rounds), give_up)

    # ------------------------------------------------------------------ questionnaire
    def _ask(self, items: list[Item], trial_id: str, planned: PlannedTrial | None) -> None:
        todo = [i for i in items if (trial_id, i.id) not in self.progress.answered]
        if not todo:
            return
        mode = planned.spec.mode if planned is not None else None
        want = (lambda item: self.sheet.answer(item.id, mode)) if self.sheet else None

        def record(item: Item, value: int) -> None:
            entry = {
                "participant": self.design.participant,
                "study": self.design.study,
                "trial_id": trial_id,
                "condition": planned.spec.condition if planned else None,
                "task": planned.spec.task if planned else None,
                "mode": mode,
                "order": planned.spec.order if planned else None,
                "item": item.id,
                "answer": int(value),
                "points": self.questionnaire.scale.points,
                "when": item.when,
                "answered_at": now(),
            }
            with interrupts_deferred():
                self.record.answers.append(entry)
            self.progress.answered.add((trial_id, item.id))

        self.io.questionnaire(self.questionnaire, todo, record, want)

    def _gather(self) -> None:
        """Rebuild each task variant's ``demo.hdf5`` from its episode files (all of them:
        practice and repeated trials too; ``episodes.jsonl`` says which is which)."""
        from robosuite_sa.collection.gather import gather

        demos = self.record.out / "demos"
        if not demos.is_dir():
            return
        for folder in sorted(p for p in demos.iterdir() if (p / "episodes").is_dir()):
            try:
                with interrupts_deferred():
                    gather(folder, "all")
            except (RobosuiteSAError, OSError) as exc:
                logger.error(
                    "could not gather %s: %s (`robosuite-sa-collect gather %s "
                    "--keep all` does it later)",
                    folder,
                    exc,
                    folder,
                )


def instruction_text(
    planned: PlannedTrial, sentence: str, number: int, rounds: int, give_up: str = "Back"
) -> tuple[str, str]:
    """The instruction screen's title and text: the round (or practice), the task as a
    sentence (which item to use), whether the robot helps and shows what it believes, and
    the key (``give_up``) that ends the round early."""
    spec = planned.spec
    if planned.practice:
        title, lead = f"Practice: {spec.task}", "This round is for practice and does not count."
    else:
        title, lead = f"Round {number} of {rounds}: {spec.task}", ""
    parts = (
        lead,
        f"Your task: {sentence[0].upper()}{sentence[1:]}.",
        _MODE_WORDS.get(spec.mode, ""),
        f"Press {give_up} if you want to give up.",
    )
    return title, "\n".join(p for p in parts if p)


def open_session(
    out: Path, options: SessionOptions | None, *, resume: bool
) -> tuple[SessionRecord, SessionOptions, SessionDesign, Questionnaire]:
    """Open (``resume``) or start the session directory ``out``, with its design and
    questionnaire; the directory is locked from here until ``record.close()``.

    Raises:
        InvalidConfig: for a directory that holds no session, another participant's, or whose
            ``session.json`` disagrees with what this package makes of its options.
        DirectoryLocked: while another process writes it.
    """
    from robosuite_sa import __version__
    from robosuite_sa.session.questionnaire import default_questionnaire
    from robosuite_sa.study.provenance import environment

    if resume:
        record = SessionRecord(out, {}, resume=True)
    else:
        assert options is not None
        questionnaire = load_questionnaire(options)
        design = options.design()
        run = {
            "kind": SESSION_KIND,
            "participant": options.participant,
            "options": options.to_dict(),
        }
        record = SessionRecord(out, run, resume=False)
    try:
        options = SessionOptions.from_dict(record.run.get("options", {}))
        design = options.design()
        stored = record.read_session()
        if stored is None:  # killed before session.json: write it now
            questionnaire = (
                load_questionnaire(options)
                if options.questionnaire
                else default_questionnaire(options.study)
            )
            record.write_session(
                {
                    "kind": SESSION_KIND,
                    "design": design.to_dict(),
                    "questionnaire": questionnaire.to_dict(),
                    "questionnaire_source": questionnaire.source,
                    "options": options.to_dict(),
                    "robosuite_sa": __version__,
                    "environment": environment(),
                    "created_at": now(),
                }
            )
        else:
            if stored.get("design") != json.loads(json.dumps(design.to_dict())):
                raise InvalidConfig(
                    f"--resume {out}: session.json's design differs from the one this package "
                    "makes of its options (another robosuite-sa version, "
                    f"{stored.get('robosuite_sa')}, wrote it?); finish it with that version"
                )
            questionnaire = Questionnaire.from_dict(stored["questionnaire"], f"{out}/session.json")
    except BaseException:
        record.close()
        raise
    return record, options, design, questionnaire


def load_questionnaire(options: SessionOptions) -> Questionnaire:
    """The questionnaire of ``options``: its file, else the package's set of the study."""
    from robosuite_sa.session.questionnaire import default_questionnaire

    if options.questionnaire:
        return Questionnaire.from_file(options.questionnaire)
    return default_questionnaire(options.study)


def sim_operator_for(env: Any, spec: Any, config: AssistConfig) -> Any:
    """The simulated study's operator for ``spec`` (its participant's parameters and noise
    seed), driving ``env``."""
    from robosuite_sa.operators.simulated import SimulatedOperator

    return SimulatedOperator(
        env, spec.params, np.random.default_rng(spec.operator_seed), assisted=config.assists
    )


def pace(period: float) -> Callable[[], None]:
    """A function that sleeps out the rest of a frame of ``period`` seconds (0: never)."""
    last = [time.perf_counter()]

    def wait() -> None:
        if period > 0:
            left = last[0] + period - time.perf_counter()
            if left > 0:
                time.sleep(left)
        last[0] = time.perf_counter()

    return wait
