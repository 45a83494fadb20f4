"""One episode of a simulated participant in one condition, and what it recorded.

An episode builds (or reuses, per process) the task's env without cameras, wraps it in
:class:`~robosuite_sa.wrappers.SharedAutonomyWrapper` with the condition's mode, and lets a
:class:`~robosuite_sa.operators.SimulatedOperator` drive it until success or the horizon. The
operator sees ``wrapper.hud_state()`` only in the modes whose interface shows the belief.
"""

from __future__ import annotations

import logging
import time
from collections import OrderedDict
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import robosuite as suite
from numpy.typing import NDArray

from robosuite_sa import loop as episode_loop
from robosuite_sa.assist import AssistConfig
from robosuite_sa.checks import check_number
from robosuite_sa.devices.sticks import PANDA_SPEED
from robosuite_sa.operators.participant_model import OperatorParams
from robosuite_sa.operators.simulated import SimulatedOperator
from robosuite_sa.sources import SimSource
from robosuite_sa.study import metrics
from robosuite_sa.wrappers import SharedAutonomyWrapper

__all__ = [
    "ARMS",
    "ENV_CACHE_SIZE",
    "Arm",
    "EpisodeSpec",
    "EpisodeTrace",
    "make_env",
    "run_episode",
    "summarise",
]

logger = logging.getLogger(__name__)

ENV_CACHE_SIZE = 4
"""Envs :func:`make_env` keeps per process, the most recently used (one per task, env options
and horizon). Each holds its compiled model (60 MB for the kitchen) and MuJoCo's data (its arena
64 MB, :data:`robosuite_sa.envs.base.ARENA_MEMORY`), all of which the kernel must be able to
commit again when the process forks a worker.
A study's process meets at most the three kitchen tasks and ReachCube; a sweep over horizons or
env options would otherwise keep one env for every cell it ran."""

_ENV_CACHE: OrderedDict[tuple[str, tuple[tuple[str, Any], ...], int], Any] = OrderedDict()


@dataclass(frozen=True)
class Arm:
    """The arm and robot a simulated participant steers.

    Attributes:
        scale: the arm's speed as a share of robosuite's Panda at its own, 0.256 m/s per unit
            of stick (the wrapper's ``arm_scale``), in (0, 1].
        robot_speed: the robot's top speed in units of the person's full push
            (``AssistConfig.robot_speed``), in (0, 10].
        inference_scale: the evidence one full push gives the robot per step (``beta k``) as
            a share of the preset's, in (0, 10].
    """

    scale: float = 1.0
    robot_speed: float = 1.0
    inference_scale: float = 1.0

    def __post_init__(self) -> None:
        check_number("Arm.scale", self.scale, 0.0, 1.0, lo_open=True)
        check_number("robot_speed", self.robot_speed, 0.0, 10.0, lo_open=True)
        check_number("inference_scale", self.inference_scale, 0.0, 10.0, lo_open=True)

    @property
    def speed(self) -> float:
        """m/s per unit of stick."""
        return PANDA_SPEED * self.scale

    def config(self, preset: str, mode: str) -> AssistConfig:
        """The assistance of ``preset`` in ``mode`` on this arm: ``k`` scaled by ``scale`` and
        ``beta`` by ``inference_scale / scale`` (``beta k``, the evidence of one full push per
        step, is what the preset calibrates), the robot's top speed ``robot_speed``; the
        preset as it is on the default arm."""
        base = AssistConfig.preset(preset, mode)
        if self == Arm():
            return base
        return base.replace(
            k=base.k * self.scale,
            beta=base.beta * self.inference_scale / self.scale,
            robot_speed=self.robot_speed,
        )


ARMS: dict[str, Arm] = {"sim": Arm(), "paper": Arm(0.1221, 3.321, 0.075)}
"""Named arms: ``sim`` robosuite's Panda at its own speed, 0.256 m/s per unit of stick, the
robot never faster than the person and inferring as the preset does; ``paper`` the paper's real
robot as its Study 1 logs show it (``../shared/people``,
:func:`robosuite_sa.fit.people_sim.log_arm`): 0.031 m/s per unit of stick, the robot up to 3.3
times a full push, and its belief rising as the logged one did, with 0.075 of the preset's
evidence per full push (measured by ``python benchmarks/bench_people.py --logs
../shared/people/paper_study1``, whose summary line prints ``log_arm``'s three numbers)."""


@dataclass(frozen=True, kw_only=True)
class EpisodeSpec:
    """Everything that determines one episode (picklable, for worker processes).

    Attributes:
        participant: participant index.
        task: env name (``Seasoning``, ``Drink``, ``Utensil``, ``ReachCube``).
        condition: the condition's label within the study (e.g. ``ReachCube/1``).
        env_options: extra ``suite.make`` keywords (e.g. ``{"layout": 1}``).
        mode: assistance mode.
        order: position of this condition in the participant's randomised order.
        env_seed: the env's seed (placements, intent): the same for every mode of a
            participant and condition, so that the pairs compare like with like.
        operator_seed: seed of the operator's aiming noise (also shared across modes).
        params: the participant's operator parameters.
        horizon: control steps at most.
        preset: the AssistConfig preset name.
        record_to: write the episode in the collection format to this file (the study's
            ``--record``; :mod:`robosuite_sa.study.record`); None: nothing is written.
        study: the study's name, recorded in that file.
        arm: the arm and robot the participant steers (:class:`Arm`).
    """

    participant: int
    task: str
    condition: str
    env_options: tuple[tuple[str, Any], ...] = ()
    mode: str
    order: int = 0
    env_seed: int
    operator_seed: int
    params: OperatorParams
    horizon: int = 1000
    preset: str = "paper"
    record_to: str | None = None
    study: str = ""
    arm: Arm = field(default_factory=Arm)


@dataclass
class EpisodeTrace:
    """Per-step records of one episode (kept in memory for the figures, not in the CSV)."""

    human: list[NDArray[np.float64]] = field(default_factory=list)
    alpha: list[float] = field(default_factory=list)
    belief_intended: list[float] = field(default_factory=list)
    top_is_intended: list[bool] = field(default_factory=list)
    eef: list[NDArray[np.float64]] = field(default_factory=list)
    wall_time_s: float = 0.0
    magnitude: list[float] = field(default_factory=list)
    """Per-step input magnitude, when read back from a study's journal (``human`` is empty)."""

    def record(self, human_action: NDArray[np.float64], assist: Mapping[str, Any]) -> None:
        """Append one step: the operator's action and the step's ``info["assist"]``."""
        self.human.append(np.asarray(human_action[:6], dtype=np.float64))
        self.alpha.append(float(assist["alpha"]))
        belief = assist["belief"]
        intended = str(assist["intended_goal"])
        self.belief_intended.append(float(belief.get(intended, 0.0)))
        self.top_is_intended.append(max(belief, key=belief.get) == intended)


def make_env(task: str, env_options: tuple[tuple[str, Any], ...], horizon: int) -> Any:
    """A camera-less env for ``task``, cached per process (building one costs ~0.5 s).

    The cache keeps the :data:`ENV_CACHE_SIZE` most recently used envs and closes the one it
    drops; an episode re-seeds and resets its env, so a rebuilt env gives the same episode.
    """
    key = (task, env_options, horizon)
    env = _ENV_CACHE.get(key)
    if env is not None:
        _ENV_CACHE.move_to_end(key)
        return env
    env = suite.make(
        task,
        robots="Panda",
        has_renderer=False,
        has_offscreen_renderer=False,
        use_camera_obs=False,
        horizon=horizon,
        **dict(env_options),
    )
    _ENV_CACHE[key] = env
    while len(_ENV_CACHE) > ENV_CACHE_SIZE:
        _, dropped = _ENV_CACHE.popitem(last=False)
        dropped.close()
    return env


def run_episode(spec: EpisodeSpec) -> tuple[dict[str, Any], EpisodeTrace]:
    """Run ``spec`` and return its CSV row and its trace.

    The env is re-seeded from ``spec.env_seed`` before the reset (robosuite draws placements
    and intent from ``env.rng``), so the episode depends on the spec alone, not on what the
    process ran before. The episode runs through :func:`robosuite_sa.loop.run`.
    """
    started = time.perf_counter()
    env = make_env(spec.task, spec.env_options, spec.horizon)
    config = spec.arm.config(spec.preset, spec.mode)
    wrapper = SharedAutonomyWrapper(env, config, arm_scale=spec.arm.scale)
    env.reseed(spec.env_seed)
    wrapper.reset()  # here, not in the loop: the target and first position are read first
    operator = SimulatedOperator(
        env,
        spec.params,
        np.random.default_rng(spec.operator_seed),
        assisted=config.assists,
        arm_speed=spec.arm.speed,
    )
    trace = EpisodeTrace()
    target = str(getattr(env, "target", env.intended_goal))
    trace.eef.append(env.eef_pos())
    recorder = _recorder(env, spec, config)

    def record(step: episode_loop.StepRecord) -> None:
        trace.record(step.action, step.info["assist"])
        trace.eef.append(env.eef_pos())
        if recorder is not None:
            recorder.step(step)

    result = episode_loop.run(
        wrapper, SimSource(operator), horizon=spec.horizon, reset=False, on_step=record
    )
    if recorder is not None and spec.record_to is not None:
        recorder.write(spec.record_to, result.success)
    row = _row(spec, target, result.success, trace, operator.decisions, float(env.control_freq))
    trace.wall_time_s = time.perf_counter() - started  # not in the row: the CSV is reproducible
    return row, trace


def _recorder(env: Any, spec: EpisodeSpec, config: AssistConfig) -> Any:
    """The episode's recorder when ``spec.record_to`` asks for one (after the reset)."""
    if spec.record_to is None:
        return None
    from robosuite_sa.study.record import EpisodeRecorder

    return EpisodeRecorder(env, spec, config, spec.study)


def _row(
    spec: EpisodeSpec,
    target: str,
    success: bool,
    trace: EpisodeTrace,
    decisions: Mapping[str, int],
    freq: float,
) -> dict[str, Any]:
    """The CSV row of a finished episode: the spec, then the metrics of its trace."""
    human = np.array(trace.human)
    n = max(1, sum(decisions.values()))
    return {
        "participant": spec.participant,
        "task": spec.task,
        "condition": spec.condition,
        "mode": spec.mode,
        "order": spec.order,
        "target": target,
        "success": success,
        "steps": len(trace.human),
        "task_time_s": metrics.task_time(len(trace.human), control_freq=freq),
        "total_inputs": metrics.count_inputs(human, control_freq=freq),
        "input_magnitude": metrics.input_magnitude(human),
        "path_length_m": metrics.path_length(np.array(trace.eef)),
        "robot_led_share": metrics.robot_led_share(trace.alpha),
        "mean_alpha": metrics.mean_alpha(trace.alpha),
        "belief_accuracy": metrics.belief_accuracy(trace.belief_intended),
        "top_goal_accuracy": metrics.top_goal_accuracy(trace.top_is_intended),
        "release_share": decisions["release"] / n,
        "intervene_share": decisions["intervene"] / n,
        "env_seed": spec.env_seed,
        "operator_seed": spec.operator_seed,
    }


def summarise(rows: list[dict[str, Any]]) -> dict[str, float]:
    """Success rate and mean inputs of a list of rows (for logs and quick checks)."""
    if not rows:
        return {"episodes": 0, "success_rate": float("nan"), "mean_inputs": float("nan")}
    return {
        "episodes": len(rows),
        "success_rate": float(np.mean([r["success"] for r in rows])),
        "mean_inputs": float(np.mean([r["total_inputs"] for r in rows])),
    }
