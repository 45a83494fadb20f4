"""Simulated people on the layouts of real recordings: a simulated Study 1 beside the real one.

:func:`log_layouts` turns the goal sets of robot logs (:mod:`robosuite_sa.fit.logs`) into
ReachCube layouts (goals in the robot's base frame, the true goal intended, the arm starting
where the real one did, :meth:`robosuite_sa.envs.reach_cube.ReachCube.make_layout`);
:func:`simulate` runs a population of simulated participants on them in the two conditions of
the paper's first study (``learning``: no interface; ``communication``: the interface), through
the study runner (:func:`robosuite_sa.study.runner.run_study`, the same episodes a
``robosuite-sa-study`` run gives), and returns what :mod:`robosuite_sa.fit.people` compares.
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from robosuite_sa.fit.people import BehaviourTrace, from_simulated

if TYPE_CHECKING:
    from robosuite_sa.study.runner import Arm

FloatArray = NDArray[np.float64]

__all__ = [
    "PEOPLE_MODES",
    "SimulatedStudy",
    "compare",
    "fit_inference_scale",
    "fit_logs_population",
    "leave_one_participant_out",
    "log_arm",
    "log_layouts",
    "replay_belief",
    "simulate",
]

PEOPLE_MODES: tuple[str, ...] = ("learning", "communication")
"""The conditions of the paper's first study: without and with the interface."""


def log_layouts(logs: Sequence[Any]) -> dict[str, dict[str, Any]]:
    """One ReachCube layout per distinct goal set of ``logs`` (episodes without goals give
    none), keyed ``log1``, ``log2``, ... in order of first appearance; the start is the median
    of those episodes' first end-effector positions."""
    from robosuite_sa.envs.reach_cube import ReachCube

    groups: dict[str, list[Any]] = {}
    for log in logs:
        if not log.goal_names:
            continue
        goals = zip(log.goal_names, log.goals.tolist(), strict=True)
        key = json.dumps([log.true_goal, [[n, *g] for n, g in goals]])
        groups.setdefault(key, []).append(log)
    out: dict[str, Any] = {}
    for i, members in enumerate(groups.values()):
        first = members[0]
        named = _paper_layout(first)
        if named is not None:
            out[named] = named
            continue
        start = np.median([m.eef[0] for m in members], axis=0)
        out[f"log{i + 1}"] = json.dumps(
            ReachCube.make_layout(
                dict(zip(first.goal_names, first.goals.tolist(), strict=True)),
                intended=first.true_goal,
                start=start.tolist(),
            )
        )
    return out


def _paper_layout(log: Any) -> str | None:
    """The name of the paper's layout whose goals (and intended goal) lie where ``log``'s do."""
    from robosuite_sa.envs.reach_cube import ReachCube

    mine = {tuple(np.round(g, 4)) for g in log.goals}
    wanted = tuple(np.round(log.goals[log.own], 4))
    for name, layout in ReachCube.PAPER_LAYOUTS.items():
        theirs = {tuple(np.round(g, 4)) for g in layout["goals"].values()}
        target = tuple(np.round(layout["goals"][layout["intended"]], 4))
        if mine == theirs and target == wanted:
            return name
    return None


@dataclass
class SimulatedStudy:
    """The traces of a simulated study and its CSV rows (same order)."""

    traces: list[BehaviourTrace]
    rows: list[dict[str, Any]]
    wall_time_s: float


def simulate(
    layouts: dict[str, Any],
    distribution: Any,
    *,
    participants: int = 10,
    seed: int = 0,
    workers: int = 1,
    modes: Sequence[str] = PEOPLE_MODES,
    horizon: int = 1000,
    progress: bool = False,
    participants_fixed: tuple[tuple[tuple[str, float], ...], ...] = (),
    arm: Arm | None = None,
) -> SimulatedStudy:
    """Run ``participants`` drawn from ``distribution`` (a
    :class:`~robosuite_sa.operators.ParticipantDistribution`) on every layout in every mode.

    Args:
        layouts: label -> a ReachCube ``layout`` (a name such as ``paper1``, or a mapping).
        distribution: where the participants' parameters come from.
        participants: how many.
        seed: the study's master seed.
        workers: worker processes.
        modes: the assistance modes (default: the paper's two conditions).
        horizon: control steps per episode at most.
        progress: a tqdm bar.
        participants_fixed: pinned parameters per participant (a participants file's).
        arm: the arm and robot (:class:`~robosuite_sa.study.runner.Arm`; :func:`log_arm`
            gives a log's); None: robosuite's Panda at its own speed.
    """
    from robosuite_sa.study.runner import Arm, Condition, StudySpec, run_study

    conditions = tuple(
        Condition(f"ReachCube/{label}", "ReachCube", (("layout", layout),))
        for label, layout in layouts.items()
    )
    spec = StudySpec(
        name="people",
        conditions=conditions,
        modes=tuple(modes),
        participants=participants,
        seed=seed,
        horizon=horizon,
        distribution=distribution,
        participants_fixed=participants_fixed,
        arm=arm if arm is not None else Arm(),
    )
    result = run_study(spec, workers=workers, progress=progress)
    traces = []
    for row, trace in zip(result.rows, result.traces, strict=True):
        k = spec.arm.config(spec.preset, str(row["mode"])).k
        freq = row["steps"] / row["task_time_s"] if row["task_time_s"] > 0 else 20.0
        traces.append(
            from_simulated(
                f"sim/p{int(row['participant']):03d}",
                str(row["mode"]),
                trace.human,
                trace.eef,
                trace.top_is_intended,
                control_freq=freq,
                k=k,
            )
        )
    return SimulatedStudy(traces, result.rows, result.wall_time_s)


ROBOT_SPEED_QUANTILE = 99.0
"""The robot's top speed in a log: this percentile of its command's norm while it moves (the
maximum is a few samples of a controller's transient)."""


def log_arm(logs: Sequence[Any]) -> Arm:
    """The arm and robot of ``logs`` (:class:`~robosuite_sa.study.runner.Arm`):

    - ``scale``: the median arm speed per unit of stick over robosuite's Panda's
      (:data:`~robosuite_sa.devices.sticks.PANDA_SPEED`), at most 1;
    - ``robot_speed``: the robot's top speed (:data:`ROBOT_SPEED_QUANTILE` of its command's
      norm) in units of a full push, at least 1;
    - ``inference_scale``: :func:`fit_inference_scale` on the logs with a belief (1 if none).
    """
    from robosuite_sa.devices.sticks import PANDA_SPEED
    from robosuite_sa.study.runner import Arm

    speed = float(np.median([log.speed_per_unit for log in logs]))
    robot = np.concatenate([np.linalg.norm(log.robot_velocity, axis=1) for log in logs])
    moving = robot[robot > 1e-4]
    top = float(np.percentile(moving, ROBOT_SPEED_QUANTILE)) if moving.size else speed
    scale = min(speed / PANDA_SPEED, 1.0)
    robot_speed = min(max(top / speed, 1.0), 1.0 / scale, 10.0) if speed > 0 else 1.0
    return Arm(round(scale, 4), round(robot_speed, 3), fit_inference_scale(logs))


def replay_belief(log: Any, inference_scale: float) -> tuple[FloatArray, FloatArray]:
    """``(replayed, logged)`` beliefs of ``log`` at the fit's 20 Hz steps: the package's core
    on the log's positions and commands (:func:`robosuite_sa.fit.logs.replayed_belief`) with
    ``beta k`` at ``inference_scale`` of the preset's."""
    from robosuite_sa.assist import AssistConfig
    from robosuite_sa.fit.logs import FIT_RATE_HZ, replayed_belief

    idx = log.step_indices(FIT_RATE_HZ)
    k = min(log.speed_per_unit * log.samples_per_step(FIT_RATE_HZ) * log.period_s, 1.0)
    preset = AssistConfig.paper(log.mode)
    replayed = replayed_belief(log, beta=preset.beta * preset.k / k * inference_scale)
    return replayed[idx], np.asarray(log.belief)[idx]


def fit_inference_scale(logs: Sequence[Any]) -> float:
    """The ``inference_scale`` whose replayed belief is closest to the logged one (least mean
    absolute difference over every step of every log with a logged belief), searched on a
    log grid from 0.01 to 3 and refined; 1 without such logs. The paper's robot: 0.075
    (docs/people.md): its belief rose thirteen times slower per push than this package's."""
    shown = [log for log in logs if log.belief_source == "log" and log.goal_names]
    if not shown:
        return 1.0

    def error(scale: float) -> float:
        gaps = [np.abs(a - b).mean() for a, b in (replay_belief(log, scale) for log in shown)]
        return float(np.mean(gaps))

    grid = np.exp(np.linspace(np.log(0.01), np.log(3.0), 13))
    best = int(np.argmin([error(float(g)) for g in grid]))
    lo, hi = grid[max(best - 1, 0)], grid[min(best + 1, len(grid) - 1)]
    fine = np.exp(np.linspace(np.log(lo), np.log(hi), 9))
    return round(float(fine[int(np.argmin([error(float(g)) for g in fine]))]), 3)


def fit_logs_population(logs: Sequence[Any]) -> tuple[Any, dict[str, str]]:
    """The population fitted to ``logs`` (robot logs, :mod:`robosuite_sa.fit.logs`): every
    participant's operator fit and the pooled one through
    :func:`robosuite_sa.fit.population.fit_population`, as ``robosuite-sa-fit`` writes it."""
    from robosuite_sa.fit.population import fit_population_of

    _, distribution, notes = fit_population_of([log.to_episode() for log in logs], logs)
    return distribution, notes


def compare(
    logs: Sequence[Any],
    populations: dict[str, Any],
    *,
    participants: int = 6,
    seed: int = 0,
    workers: int = 1,
    progress: bool = False,
    arm: Arm | None = None,
) -> tuple[list[dict[str, Any]], dict[str, SimulatedStudy]]:
    """The rows of :func:`robosuite_sa.fit.people.comparison_rows`: the real people of ``logs``
    against a simulated Study 1 on their layouts for each of ``populations`` (name ->
    distribution), the same seeds for every population."""
    from robosuite_sa.fit.people import comparison_rows, from_log

    layouts = log_layouts(logs)
    if not layouts:
        raise ValueError("no log names its goals: there is no layout to simulate people on")
    studies = {
        name: simulate(
            layouts,
            dist,
            participants=participants,
            seed=seed,
            workers=workers,
            progress=progress,
            arm=arm,
        )
        for name, dist in populations.items()
    }
    real = [from_log(log) for log in logs]
    return comparison_rows(real, {n: s.traces for n, s in studies.items()}), studies


def leave_one_participant_out(
    logs: Sequence[Any],
    *,
    participants: int = 6,
    seed: int = 0,
    workers: int = 1,
    progress: bool = False,
    arm: Arm | None = None,
) -> list[dict[str, Any]]:
    """For each participant of ``logs``: the population fitted on the others, simulated on the
    left-out participant's layouts, against what the left-out participant did. One row per
    participant, metric and condition: ``{"left_out", "metric", "condition", "actual",
    "predicted", "default"}`` (``default``: the default population on the same seeds)."""
    from robosuite_sa.fit.people import behaviour_rows, from_log
    from robosuite_sa.operators.participant_model import ParticipantDistribution

    out: list[dict[str, Any]] = []
    people = list(dict.fromkeys(log.participant for log in logs))
    for who in people:
        mine = [log for log in logs if log.participant == who]
        others = [log for log in logs if log.participant != who]
        layouts = log_layouts(mine) or log_layouts(others)
        fitted, _ = fit_logs_population(others)
        predicted, default = (
            behaviour_rows(
                simulate(
                    layouts,
                    distribution,
                    participants=participants,
                    seed=seed,
                    workers=workers,
                    progress=progress,
                    arm=arm,
                ).traces
            )
            for distribution in (fitted, ParticipantDistribution())
        )
        actual = behaviour_rows([from_log(log) for log in mine])
        for key in sorted(set(actual) | set(predicted)):
            out.append(
                {
                    "left_out": who,
                    "metric": key[0],
                    "condition": key[1],
                    "actual": actual.get(key, math.nan),
                    "predicted": predicted.get(key, math.nan),
                    "default": default.get(key, math.nan),
                }
            )
    return out
