"""The human models' likelihood of recorded inputs, over many steps at once, and its sampler.

The paper models the operator as Boltzmann-rational, ``P(u | s, theta) ∝ exp(-beta Q)``, with
one of two costs (``u = k a_H`` the displacement one step asks for, ``U = k``):

- ``effort``: ``Q = d(s + u, theta) - d(s, theta) + |u|`` (the paper without communication);
- ``belief``: ``Q = d(s + u, theta) - d(s, theta) + b(theta) |u|`` (with communication; ``b``
  the belief the robot showed in the goal before the step).

``theta`` is the operator's own goal (the episode's intended goal), at the approach target the
assistance inferred over (:meth:`~robosuite_sa.envs.base.SharedAutonomyEnv.assist_targets`).
Both costs and the per-goal normaliser ``Z = ∫_{|u| <= U} exp(-beta Q) du`` are
:mod:`robosuite_sa.assist.model`'s own (:func:`~robosuite_sa.assist.model.cost`,
:func:`~robosuite_sa.assist.model.log_normalizer`, exact for the literal cost): one
implementation of the likelihood. What this module adds on top of them is only the sum over
many steps (the normaliser is vectorised over goals; here every step is passed as one "goal")
and the treatment of letting go.

**Letting go is an atom.** A released stick reads exactly zero (the pad's deadzone), at 30-60 %
of the steps. A density over the ball gives a single point probability zero, and the density's
value at ``u = 0`` (``1 / Z``, what the assistance core reads as evidence, where only its ratio
across goals matters) is not a probability: it has units of m^-3 and grows without bound as
``beta`` grows, so summing it with the pushes' log densities lets the release frequency, not
the pushes, set ``beta``. The likelihood here is a proper distribution on the ball plus one
atom: letting go is one more option of the Boltzmann choice, with the cost the paper gives a
zero input (``Q(s, 0) = 0`` under every goal) and a measure ``V`` of its own (m^3), so

    P(let go)      = V / (V + Z)
    p(push u)      = exp(-beta Q(s, u)) / (V + Z)        for |a_H| >= input_threshold

which integrates to one over {let go} and the ball. ``V`` (``release_volume``) is fitted with
``beta``, per participant and mode: how much of the stick's range "counts as" letting go, the
base rate of releasing. This keeps what each model says about letting go: under ``belief`` a
high displayed belief makes effort dearer, ``Z`` smaller and letting go likelier (the paper's
"people let go when the robot is right", the proper form of what the assistance reads from a
release); under ``effort`` ``Z`` does not depend on the belief, so neither does letting go. A
push below ``input_threshold`` (the assistance's own line between a push and letting go)
counts as letting go; the ball of that radius is left in ``Z`` (its share of ``Z`` is
``(0.05)^3 ≈ 1e-4`` of the volume, below the quadrature's error).

:func:`sample_input` draws exactly from this distribution (rejection from the uniform ball),
for the recovery checks.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from robosuite_sa.assist import model
from robosuite_sa.errors import InvalidConfig

__all__ = [
    "HUMAN_MODELS",
    "HumanModel",
    "StepTable",
    "ball_volume",
    "log_likelihood_steps",
    "sample_input",
    "step_table",
]

FloatArray = NDArray[np.float64]
HumanModel = Literal["effort", "belief"]
HUMAN_MODELS: tuple[str, ...] = ("effort", "belief")
"""``effort``: ``+|u|``, the paper without communication; ``belief``: ``+b(theta)|u|``."""


def ball_volume(radius: float) -> float:
    """``4/3 pi U^3``, the volume of the ball of actions (m^3): the scale of ``V``."""
    return 4.0 / 3.0 * math.pi * radius**3


@dataclass(frozen=True)
class StepTable:
    """What the likelihood needs of every step, as arrays (``N`` steps).

    Attributes:
        release: ``(N,)`` the operator let go (``|a_H| < input_threshold``).
        distance: ``(N,)`` ``D = d(s, theta)`` to the own goal's target (m).
        cost_effort: ``(N,)`` ``Q`` of the step's input with ``w = 1`` (m; 0 for a release).
        cost_belief: ``(N,)`` ``Q`` with ``w = b(theta)``.
        belief: ``(N,)`` the belief shown in the own goal before the step.
        episode: ``(N,)`` index of the step's episode (for splits by episode).
        radius: ``U`` (m).
    """

    release: NDArray[np.bool_]
    distance: FloatArray
    cost_effort: FloatArray
    cost_belief: FloatArray
    belief: FloatArray
    episode: NDArray[np.int64]
    radius: float

    def __len__(self) -> int:
        return len(self.release)

    def select(self, mask: NDArray[np.bool_]) -> StepTable:
        """The steps where ``mask`` holds."""
        return StepTable(
            self.release[mask],
            self.distance[mask],
            self.cost_effort[mask],
            self.cost_belief[mask],
            self.belief[mask],
            self.episode[mask],
            self.radius,
        )

    def weights(self, human_model: str) -> tuple[FloatArray, FloatArray]:
        """``(effort weight w, cost Q)`` per step under ``human_model``."""
        if human_model == "effort":
            return np.ones(len(self)), self.cost_effort
        if human_model == "belief":
            return self.belief, self.cost_belief
        raise InvalidConfig(f"unknown human model {human_model!r}; allowed: effort, belief")


def step_table(
    eef: FloatArray,
    target: FloatArray,
    human_world: FloatArray,
    belief: FloatArray,
    *,
    k: float,
    input_threshold: float,
    episode: int | NDArray[np.int64] = 0,
) -> StepTable:
    """The :class:`StepTable` of steps given as arrays (``N`` steps).

    The operator's command is taken into the unit ball as the assistance takes it (clipped
    per axis, then scaled down to norm 1), ``u = k a_H``; ``Q`` is
    :func:`robosuite_sa.assist.model.cost` of the own goal alone.

    Args:
        eef: ``(N, 3)`` end effector (m).
        target: ``(N, 3)`` the own goal's target (m).
        human_world: ``(N, 3)`` the operator's translation, world frame.
        belief: ``(N,)`` the belief shown in the own goal before each step.
        k: metres per unit of action per step (``U``).
        input_threshold: below this ``|a_H|`` the operator let go.
        episode: the steps' episode index (one int for all, or ``(N,)``).
    """
    a = np.clip(np.asarray(human_world, dtype=np.float64), -1.0, 1.0)
    norm = np.linalg.norm(a, axis=1)
    release = norm < input_threshold
    a = a / np.maximum(norm, 1.0)[:, None]
    n = len(a)
    q_effort = np.zeros(n)
    q_belief = np.zeros(n)
    distance = np.linalg.norm(np.asarray(target) - np.asarray(eef), axis=1)
    b = np.asarray(belief, dtype=np.float64)
    for t in np.flatnonzero(~release):
        offsets = model.goal_offsets(eef[t], target[t][None, :])
        u = k * a[t]
        q_effort[t] = model.cost(offsets, u, 1.0)[0]
        q_belief[t] = model.cost(offsets, u, b[t])[0]
    ep = np.broadcast_to(np.asarray(episode, dtype=np.int64), (n,)).copy()
    return StepTable(release, distance, q_effort, q_belief, b, ep, float(k))


def concat(tables: Sequence[StepTable]) -> StepTable:
    """The steps of several tables (same ``U``), one after the other."""
    if not tables:
        raise InvalidConfig("no steps to join")
    radius = tables[0].radius
    if any(abs(t.radius - radius) > 1e-12 for t in tables):
        raise InvalidConfig("the steps come from different k (ball radii); fit them apart")
    return StepTable(
        np.concatenate([t.release for t in tables]),
        np.concatenate([t.distance for t in tables]),
        np.concatenate([t.cost_effort for t in tables]),
        np.concatenate([t.cost_belief for t in tables]),
        np.concatenate([t.belief for t in tables]),
        np.concatenate([t.episode for t in tables]),
        radius,
    )


def log_likelihood_steps(
    table: StepTable, human_model: str, beta: float, log_volume: float
) -> FloatArray:
    """``(N,)`` the log-likelihood of every step under ``human_model`` (module docstring).

    ``log P(let go) = log V - log(V + Z)``, ``log p(u) = -beta Q - log(V + Z)`` with
    ``log Z = log_normalizer(D, w, beta, U)`` of :mod:`robosuite_sa.assist.model` (the
    steps passed as its goals).

    Args:
        table: the steps.
        human_model: ``effort`` or ``belief``.
        beta: rationality (1/m), > 0.
        log_volume: ``log V`` (V in m^3).
    """
    w, q = table.weights(human_model)
    if len(table) == 0:
        return np.zeros(0)
    log_z = model.log_normalizer(table.distance, w, float(beta), table.radius)
    log_denominator = np.logaddexp(log_volume, log_z)
    return np.where(table.release, log_volume, -beta * q) - log_denominator


def sample_input(
    rng: np.random.Generator,
    eef: FloatArray,
    target: FloatArray,
    effort_weight: float,
    beta: float,
    log_volume: float,
    radius: float,
    *,
    batch: int = 256,
) -> FloatArray:
    """One draw ``u`` (m, ``(3,)``; zeros for letting go) from the model's distribution.

    Let go with probability ``V / (V + Z)``; otherwise draw from ``exp(-beta Q) / Z`` on the
    ball by rejection: proposals uniform in the ball, accepted with probability
    ``exp(-beta Q(u)) / M``, ``M = exp(beta (1 - w) U)`` bounding ``exp(-beta Q)`` there
    (``d(s + u) - d(s) >= -|u|``, so ``-beta Q <= beta (1 - w) |u|``). Exact for any ``w`` in
    [0, 1].

    Args:
        rng: the generator.
        eef: ``(3,)`` end effector (m).
        target: ``(3,)`` the operator's goal (m).
        effort_weight: ``w`` (1 for ``effort``, the shown belief for ``belief``), in [0, 1].
        beta: rationality (1/m).
        log_volume: ``log V``.
        radius: ``U`` (m).
        batch: proposals drawn at a time.
    """
    if not 0.0 <= effort_weight <= 1.0:
        raise InvalidConfig(f"`effort_weight` must be in [0, 1], got {effort_weight}")
    offsets = model.goal_offsets(np.asarray(eef, float), np.asarray(target, float)[None, :])
    log_z = float(
        model.log_normalizer(offsets.distance, np.array([effort_weight]), beta, radius)[0]
    )
    if math.log(rng.uniform()) < log_volume - np.logaddexp(log_volume, log_z):
        return np.zeros(3)
    log_bound = beta * (1.0 - effort_weight) * radius
    while True:
        v = rng.normal(size=(batch, 3))
        v /= np.linalg.norm(v, axis=1, keepdims=True)
        u = v * (radius * rng.uniform(size=batch) ** (1.0 / 3.0))[:, None]
        log_accept = np.log(rng.uniform(size=batch))
        for j in range(batch):  # Q by the assistance's own cost, no second copy of it
            q = float(model.cost(offsets, u[j], effort_weight)[0])
            if log_accept[j] < -beta * q - log_bound:
                return u[j]
