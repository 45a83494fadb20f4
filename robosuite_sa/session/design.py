"""A session's design: the simulated study's conditions, counterbalanced for one participant.

The conditions, modes, seeds and task variants come from the one definition the simulated
study uses (:func:`robosuite_sa.study.runner.study_preset` and
:func:`~robosuite_sa.study.runner.build_episodes`): participant number ``P`` (1, 2, ...) gets
the episodes of the simulated study's participant ``P - 1``, so its task variants (salt or
pepper, spoon or fork) and seeds are the ones a simulated study draws for that index, and
``--device sim`` plays that simulated participant. The rows name the participant ``P``.

What differs from the simulated study is the order. A *condition* is one cell of the design,
a task variant in one mode (``Seasoning`` in ``aligned``), as in the simulated study's rows;
their order is counterbalanced across participant numbers by a balanced Latin square
(:func:`balanced_latin_square`): participant ``P`` runs the square's row ``(P - 1) mod R``.

Practice: before the first condition of each task, ``practice`` trials of that task, in
``teleop`` (the pad and the task without the robot's help; a design without ``teleop``
practises in the mode of the condition that follows), on placements of their own (seeds from
the spawn key ``(P - 1, 3, condition_key(task), k)``, which no trial uses; ReachCube practises
on a random layout). They are recorded, flagged ``practice``, and left out of the analysis.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from robosuite_sa.errors import InvalidConfig
from robosuite_sa.session.latin import balanced_latin_square
from robosuite_sa.study.participant_episode import EpisodeSpec
from robosuite_sa.study.runner import (
    StudySpec,
    build_episodes,
    condition_key,
    participant_seed,
    study_preset,
)

__all__ = [
    "PRACTICE_KEY",
    "PlannedTrial",
    "SessionDesign",
    "balanced_latin_square",
    "build_design",
    "check_participant",
]

PRACTICE_KEY = 3
"""The second element of the spawn key of practice seeds (the simulated study uses 0-2)."""


#: The largest participant number: the design simulates every participant up to ``P`` to
#: give ``P`` the seeds of simulated participant ``P - 1`` (10**6 took 100 s and 1.3 GB; 10**30
#: never ended), and no lab runs more than ten thousand people through one study.
MAX_PARTICIPANT = 10_000


def check_participant(value: object, label: str = "--participant") -> int:
    """``value`` as a participant number (an integer in [1, :data:`MAX_PARTICIPANT`]), else
    InvalidConfig."""
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < 1:
        raise InvalidConfig(f"{label} must be a positive integer (1, 2, ...), got {value!r}")
    if value > MAX_PARTICIPANT:
        raise InvalidConfig(
            f"{label} must be at most {MAX_PARTICIPANT} (participants are numbered 1, 2, ...), "
            f"got {value}"
        )
    return int(value)


@dataclass(frozen=True)
class PlannedTrial:
    """One trial of the session, in the order it runs."""

    trial: int
    """1 for the session's first trial."""
    practice: bool
    spec: EpisodeSpec
    """The episode: task, condition, mode, seeds, the simulated participant, horizon;
    ``order`` is the position of its condition in the participant's order (a practice trial
    has the position of the condition it precedes)."""

    @property
    def trial_id(self) -> str:
        """``t01``, ``t02``, ...: the trial's name in the files."""
        return f"t{self.trial:02d}"

    def to_dict(self) -> dict[str, Any]:
        """The trial as ``session.json`` records it."""
        s = self.spec
        return {
            "trial": self.trial,
            "trial_id": self.trial_id,
            "practice": self.practice,
            "task": s.task,
            "condition": s.condition,
            "env_options": [list(kv) for kv in s.env_options],
            "mode": s.mode,
            "order": s.order,
            "env_seed": s.env_seed,
            "operator_seed": s.operator_seed,
        }


@dataclass(frozen=True)
class SessionDesign:
    """What one participant runs, and in which order."""

    study: str
    participant: int
    """The participant's number (1, 2, ...)."""
    spec: StudySpec
    """The simulated study's definition the design comes from."""
    cells: tuple[tuple[str, str], ...]
    """Every condition as ``(task variant label, mode)``, in the design's order."""
    square: tuple[tuple[int, ...], ...]
    """The balanced Latin square over :attr:`cells`."""
    square_row: int
    """The row of :attr:`square` this participant runs."""
    trials: tuple[PlannedTrial, ...]
    practice: int
    """Practice trials per task."""
    practice_mode: str | None
    """The practice's mode (None: the mode of the condition each practice precedes)."""

    @property
    def order(self) -> list[tuple[str, str]]:
        """The conditions in this participant's order."""
        return [self.cells[i] for i in self.square[self.square_row]]

    def to_dict(self) -> dict[str, Any]:
        """The design as ``session.json`` records it."""
        spec = self.spec
        return {
            "study": self.study,
            "participant": self.participant,
            "conditions": [
                {
                    "label": c.label,
                    "task": c.task,
                    "env_options": [list(kv) for kv in c.env_options],
                }
                for c in spec.conditions
            ],
            "modes": list(spec.modes),
            "cells": [list(c) for c in self.cells],
            "latin_square": [list(r) for r in self.square],
            "square_row": self.square_row,
            "order": [list(c) for c in self.order],
            "practice": self.practice,
            "practice_mode": self.practice_mode,
            "seed": spec.seed,
            "horizon": spec.horizon,
            "preset": spec.preset,
            "trials": [t.to_dict() for t in self.trials],
        }


def build_design(
    study: str,
    participant: int,
    *,
    tasks: Sequence[str] | None = None,
    modes: Sequence[str] | None = None,
    practice: int = 1,
    horizon: int = 1000,
    preset: str = "paper",
    seed: int = 0,
) -> SessionDesign:
    """The design of participant ``participant``'s session of ``study``.

    Args:
        study: ``study1`` or ``study2`` (:func:`~robosuite_sa.study.runner.study_preset`).
        participant: the participant's number, 1 or more.
        tasks: the task (or task variant) names to keep, as ``study_preset`` takes them.
        modes: the modes (default: the study's, with ``teleop``).
        practice: practice trials per task (0: none).
        horizon: control steps at most per trial.
        preset: the AssistConfig preset.
        seed: the simulated study's master seed the seeds come from.

    Raises:
        InvalidConfig or UnknownName: for a bad study, task, mode, count or seed.
    """
    participant = check_participant(participant)
    if isinstance(practice, bool) or not isinstance(practice, int) or not 0 <= practice <= 5:
        raise InvalidConfig(f"--practice must be an integer in [0, 5], got {practice!r}")
    spec = study_preset(
        study,
        participants=participant,
        tasks=tasks,
        modes=modes,
        horizon=horizon,
        preset=preset,
        seed=seed,
    )
    p = participant - 1
    mine = [e for e in build_episodes(spec) if e.participant == p]  # cells' order
    cells = tuple((c.label, m) for c in spec.conditions for m in spec.modes)
    square = tuple(tuple(r) for r in balanced_latin_square(len(cells)))
    row = p % len(square)
    practice_mode = "teleop" if "teleop" in spec.modes else None
    trials: list[PlannedTrial] = []
    practised: set[str] = set()
    for position, cell in enumerate(square[row]):
        # the rows name the participant by number, as the session's directory does
        episode = replace(mine[cell], order=position, participant=participant)
        if practice and episode.task not in practised:
            practised.add(episode.task)
            for k in range(practice):
                trials.append(
                    PlannedTrial(
                        len(trials) + 1, True, _practice_spec(spec, episode, p, practice_mode, k)
                    )
                )
        trials.append(PlannedTrial(len(trials) + 1, False, episode))
    return SessionDesign(
        study=spec.name,
        participant=participant,
        spec=spec,
        cells=cells,
        square=square,
        square_row=row,
        trials=tuple(trials),
        practice=practice,
        practice_mode=practice_mode,
    )


def _practice_spec(
    spec: StudySpec, before: EpisodeSpec, index: int, mode: str | None, k: int
) -> EpisodeSpec:
    """Practice ``k`` of ``before``'s task: the task's own placements (random ReachCube
    layout), seeds of its own (from the simulated participant ``index``), in ``mode`` (None:
    ``before``'s)."""
    stream = (PRACTICE_KEY, condition_key(before.task), k)
    seeds = participant_seed(spec.seed, index, *stream).generate_state(2)
    return replace(
        before,
        condition=before.task,
        env_options=(),
        mode=mode or before.mode,
        env_seed=int(seeds[0]),
        operator_seed=int(seeds[1]),
    )
