"""Operators that are the Boltzmann model itself, for checking that the fit recovers it.

The simulated participants of the study (:mod:`robosuite_sa.operators`) aim by a von
Mises-Fisher draw about a waypoint and decide by thresholds; the paper's human model is not
their model, so no "true beta" exists for them. To check the maximum-likelihood fit itself,
:func:`simulate_boltzmann` draws every input exactly from the human model's distribution
(:func:`~robosuite_sa.fit.likelihood.sample_input`: let go with ``V / (V + Z)``, else
``exp(-beta Q) / Z`` on the ball), with the belief the assistance shows evolving under those
inputs: the assistance core (:class:`~robosuite_sa.assist.SharedAutonomy`, pure numpy) runs
every step on a point end effector, ``s <- s + k a_B``, among three goals on a table-sized
area. :class:`BoltzmannSource` is the same operator as an action source of a robosuite env,
for episodes that go through the recorder, the files and the reader like any other (the
recovery benchmark's figures come from :func:`simulate_boltzmann`, not from it).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from robosuite_sa.assist import AssistConfig, GoalSet, SharedAutonomy
from robosuite_sa.fit.likelihood import StepTable, concat, sample_input, step_table

__all__ = ["BoltzmannParticipant", "BoltzmannSource", "simulate_boltzmann"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class BoltzmannParticipant:
    """The generating values of one Boltzmann operator.

    Attributes:
        beta: rationality (1/m).
        log_volume: ``log V`` of the release atom (V in m^3).
        human_model: ``effort`` (``w = 1``), ``belief`` (``w = b(theta)`` shown) or
            ``aligned`` (lets go as ``belief`` does, pushes with the shown belief as the
            rebuttal's weight, :func:`~robosuite_sa.fit.likelihood.sample_input`) or
            ``away`` (the same with the rebuttal before issue 33).
    """

    beta: float
    log_volume: float
    human_model: str = "effort"

    def weight(self, shown: float) -> float:
        """The effort weight for a shown belief ``shown`` in the own goal."""
        return 1.0 if self.human_model == "effort" else float(np.clip(shown, 0.0, 1.0))


def _layout(rng: np.random.Generator) -> tuple[FloatArray, FloatArray]:
    """Three goals 8-20 cm apart on a table-like area, and a start 25-40 cm from them."""
    centre = np.array([0.0, 0.0, 0.85])
    while True:
        goals = centre + rng.uniform([-0.15, -0.2, 0.0], [0.15, 0.2, 0.1], size=(3, 3))
        gaps = np.linalg.norm(goals[:, None] - goals[None], axis=2)[np.triu_indices(3, 1)]
        if gaps.min() > 0.08:
            break
    start = centre + np.array([-0.3, 0.0, 0.25]) + rng.uniform(-0.05, 0.05, size=3)
    return goals, start


def simulate_boltzmann(
    rng: np.random.Generator,
    participant: BoltzmannParticipant,
    mode: str,
    *,
    episodes: int,
    horizon: int,
    config: AssistConfig | None = None,
    first_episode: int = 0,
) -> StepTable:
    """``episodes`` episodes of a Boltzmann operator in ``mode``, as the fit's step table.

    Each episode draws a layout and the operator's goal, then steps until the end effector is
    within 2 cm of the goal or ``horizon`` steps. The belief the operator's model weighs
    effort by is the one the assistance showed before the step.
    """
    cfg = config if config is not None else AssistConfig.paper(mode)
    names = ["a", "b", "c"]
    tables = []
    for e in range(episodes):
        goals, s = _layout(rng)
        own = int(rng.integers(3))
        sa = SharedAutonomy(cfg)
        sa.reset(GoalSet(names, goals))
        eef, human, shown = [], [], []
        for _ in range(horizon):
            b = float(sa.belief[own])
            u = sample_input(
                rng,
                s,
                goals[own],
                participant.weight(b),
                participant.beta,
                participant.log_volume,
                cfg.k,
                rebuttal_weight=b if participant.human_model in ("aligned", "away") else None,
                others=np.delete(goals, own, axis=0),
                away_only=participant.human_model == "away",
            )
            a_h = u / cfg.k
            out = sa.step(s, a_h)
            eef.append(s.copy())
            human.append(a_h)
            shown.append(b)
            s = s + cfg.k * (out.blended_action if cfg.assists else a_h)
            if np.linalg.norm(goals[own] - s) < 0.02:
                break
        tables.append(
            step_table(
                np.array(eef),
                np.repeat(goals[own][None], len(eef), axis=0),
                np.array(human),
                np.array(shown),
                k=cfg.k,
                input_threshold=cfg.input_threshold,
                episode=first_episode + e,
                others=np.repeat(np.delete(goals, own, axis=0)[None], len(eef), axis=0),
            )
        )
    return concat(tables)


class BoltzmannSource:
    """A Boltzmann operator as an :class:`~robosuite_sa.sources.ActionSource` in a robosuite env.

    It reads what a person would (the end effector, its own goal's approach target, the
    belief the interface shows, or, without the interface, the wrapper's belief, which the
    ``belief`` model weighs effort by) and returns the env action of a draw of
    :func:`~robosuite_sa.fit.likelihood.sample_input`, in the controller's frame.

    Args:
        wrapper: the :class:`~robosuite_sa.wrappers.SharedAutonomyWrapper` it drives.
        participant: its generating values.
        rng: its generator.
    """

    operator = "sim"

    def __init__(self, wrapper: Any, participant: BoltzmannParticipant, rng: np.random.Generator):
        self.wrapper = wrapper
        self.participant = participant
        self.rng = rng

    def start(self) -> None:
        """Nothing to clear between episodes."""

    def action(self, hud: Any) -> FloatArray:
        """The env action of one draw (rotation zero, gripper open)."""
        from robosuite_sa.wrappers.shared_autonomy import base_env

        env = base_env(self.wrapper)
        cfg = self.wrapper.config
        targets = env.assist_targets()
        goal = env.intended_goal
        own = targets.position(goal)
        sa = self.wrapper.assist
        names = sa.goals.names if sa.goals is not None else targets.names
        belief = dict(zip(names, sa.belief, strict=True)).get(goal, 1.0 / len(targets.names))
        u = sample_input(
            self.rng,
            env.eef_pos(),
            own,
            self.participant.weight(belief),
            self.participant.beta,
            self.participant.log_volume,
            cfg.k,
        )
        frame = self.wrapper.base_rotation()
        action = np.zeros(int(env.action_dim))
        action[:3] = frame.T @ (u / cfg.k)
        action[-1] = -1.0
        return action

    def end_reason(self) -> str:
        """It never ends an episode itself."""
        return "save"
