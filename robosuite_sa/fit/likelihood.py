"""The human models' likelihood of recorded inputs, over many steps at once, and its sampler.

The paper models the operator as Boltzmann-rational, ``P(u | s, theta) ∝ exp(-beta Q)``, with
one of two costs (``u = k a_H`` the displacement one step asks for, ``U = k``):

- ``effort``: ``Q = d(s + u, theta) - d(s, theta) + |u|`` (the paper without communication);
- ``belief``: ``Q = d(s + u, theta) - d(s, theta) + b(theta) |u|`` (with communication; ``b``
  the belief the robot showed in the goal before the step);

and a third, the reading the robot uses now in ``aligned`` (``AssistConfig.aligned_model =
"release"``, docs/design.md) written as a model of the person, with the reading before it:

- ``aligned``: letting go as under ``belief`` (through the normaliser of the belief-weighted
  cost: the likelier, the higher the belief shown in one's goal), a push by the cost
  ``Q_a = d(s + u, theta) - d(s, theta) + |u| + b(theta) rebuttal(u)``, the paper's cost plus
  the belief shown times the part of the push that another goal explains better
  (:func:`~robosuite_sa.assist.model.rebuttal`, measured against how far apart the goals are):
  a person who sees their goal shown strongly aims at another goal the less;
- ``away``: the same with the rebuttal only the part of the push that points away from the
  goal (:func:`~robosuite_sa.assist.model.rebuttal_away`, ``aligned_model="away"``, the
  robot's reading before issue 33).

``theta`` is the operator's own goal (the episode's intended goal), at the approach target the
assistance inferred over (:meth:`~robosuite_sa.envs.base.SharedAutonomyEnv.assist_targets`).
The costs and the normaliser ``Z = ∫_{|u| <= U} exp(-beta Q) du`` of the first two are
:mod:`robosuite_sa.assist.model`'s own (:func:`~robosuite_sa.assist.model.cost`,
:func:`~robosuite_sa.assist.model.log_normalizer`, exact for the literal cost): one
implementation of the likelihood. What this module adds on top of them is the sum over
many steps (the normaliser is vectorised over goals; here every step is passed as one "goal"),
the treatment of letting go, and the normalisers of the rebuttal costs
(:func:`log_normalizer_rebuttal` for ``away``, :func:`log_normalizer_layout` for ``aligned``,
whose rebuttal depends on where the other goals are), which the robot does not read.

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

which integrates to one over {let go} and the ball (for ``aligned``: ``Z = Z_belief`` in
``P(let go)``, and the pushes ``(1 - P(let go)) exp(-beta Q_a) / Z_a``). ``V``
(``release_volume``) is fitted with ``beta``, per participant and mode: how much of the stick's
range "counts as" letting go, the base rate of releasing. This keeps what each model says about
letting go: under ``belief`` a high displayed belief makes effort dearer, ``Z`` smaller and
letting go likelier (the paper's "people let go when the robot is right", the proper form of
what the assistance reads from a release); under ``effort`` ``Z`` does not depend on the
belief, so neither does letting go. A push below ``input_threshold`` (the assistance's own line
between a push and letting go) counts as letting go; the ball of that radius is left in ``Z``
(its share of ``Z`` is ``(0.05)^3 ≈ 1e-4`` of the volume, below the quadrature's error).

:func:`sample_input` draws exactly from this distribution (rejection from the uniform ball),
for the recovery checks.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from functools import lru_cache
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from robosuite_sa.assist import model
from robosuite_sa.errors import InvalidConfig

_LOG_2PI = math.log(2.0 * math.pi)

__all__ = [
    "COMPARED_MODELS",
    "HUMAN_MODELS",
    "HumanModel",
    "StepTable",
    "ball_volume",
    "direction_nodes",
    "far_shares",
    "log_likelihood_steps",
    "log_normalizer_layout",
    "log_normalizer_rebuttal",
    "sample_input",
    "step_table",
]

FloatArray = NDArray[np.float64]
HumanModel = Literal["effort", "belief", "aligned", "away"]
HUMAN_MODELS: tuple[str, ...] = ("effort", "belief", "aligned")
"""``effort``: ``+|u|``, the paper without communication; ``belief``: ``+b(theta)|u|``, the
paper with communication; ``aligned``: the robot's reading now (letting go through the
normaliser of ``b(theta)|u|``, a push by ``+|u| + b(theta) rebuttal(u)``)."""
COMPARED_MODELS: tuple[str, ...] = (*HUMAN_MODELS, "away")
"""The held-out comparison's models: :data:`HUMAN_MODELS` and ``away``, the aligned reading
before issue 33 (its rebuttal only the part of a push pointing away from the goal)."""
HUMAN_MODEL_LABELS: dict[str, str] = {
    "effort": "|u| (paper, no communication)",
    "belief": "b(θ)|u| (paper, with communication)",
    "aligned": "release + rebuttal (the robot's aligned model)",
    "away": "release + away-rebuttal (aligned before issue 33)",
}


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
        cost_aligned: ``(N,)`` ``Q_a = Q(w = 1) + b(theta) rebuttal(u)`` over the step's
            goals (0 for a release).
        belief: ``(N,)`` the belief shown in the own goal before the step.
        episode: ``(N,)`` index of the step's episode (for splits by episode).
        radius: ``U`` (m).
        cost_away: ``(N,)`` ``Q(w = 1) + b(theta) rebuttal_away(u)`` (0 for a release).
        share_nodes: ``(N, M)`` the rebuttal share of the own goal at each direction of
            :func:`direction_nodes` (far from the goals), for ``aligned``'s normaliser.
    """

    release: NDArray[np.bool_]
    distance: FloatArray
    cost_effort: FloatArray
    cost_belief: FloatArray
    belief: FloatArray
    episode: NDArray[np.int64]
    radius: float
    cost_aligned: FloatArray | None = None
    cost_away: FloatArray | None = None
    share_nodes: FloatArray | None = None

    def __post_init__(self) -> None:
        if self.cost_aligned is None:  # a table built without pushes' rebuttals: none
            object.__setattr__(self, "cost_aligned", self.cost_effort.copy())
        if self.cost_away is None:
            object.__setattr__(self, "cost_away", self.cost_effort.copy())
        if self.share_nodes is None:  # one goal: no push rebuts it
            object.__setattr__(
                self, "share_nodes", np.zeros((len(self.release), len(direction_nodes()[2])))
            )

    def __len__(self) -> int:
        return len(self.release)

    def select(self, mask: NDArray[np.bool_]) -> StepTable:
        """The steps where ``mask`` holds."""
        assert self.cost_aligned is not None and self.cost_away is not None
        assert self.share_nodes is not None
        return StepTable(
            self.release[mask],
            self.distance[mask],
            self.cost_effort[mask],
            self.cost_belief[mask],
            self.belief[mask],
            self.episode[mask],
            self.radius,
            self.cost_aligned[mask],
            self.cost_away[mask],
            self.share_nodes[mask],
        )

    def weights(self, human_model: str) -> tuple[FloatArray, FloatArray]:
        """``(effort weight w, cost Q)`` per step under ``human_model``: the weight inside the
        normaliser that sets P(let go), and the cost of the step's push."""
        if human_model == "effort":
            return np.ones(len(self)), self.cost_effort
        if human_model == "belief":
            return self.belief, self.cost_belief
        if human_model == "aligned":
            assert self.cost_aligned is not None
            return self.belief, self.cost_aligned
        if human_model == "away":
            assert self.cost_away is not None
            return self.belief, self.cost_away
        raise InvalidConfig(
            f"unknown human model {human_model!r}; allowed: {', '.join(COMPARED_MODELS)}"
        )

    def log_terms(self, human_model: str, beta: float) -> tuple[FloatArray, FloatArray]:
        """``(log Z, log q)`` per step under ``human_model`` at ``beta``: the log-likelihood
        of a step is ``log V - log(V + Z)`` for a release and ``log q - log(V + Z)`` for a
        push (the module docstring). ``log q = -beta Q`` for ``effort`` and ``belief``;
        ``log Z_belief - beta Q_a - log Z_a`` for ``aligned`` and ``away``."""
        w, q = self.weights(human_model)
        log_z = model.log_normalizer(self.distance, w, float(beta), self.radius)
        if human_model not in ("aligned", "away"):
            return log_z, -beta * q
        pushes = ~self.release
        log_q = np.zeros(len(self))
        if pushes.any():
            if human_model == "away":
                log_za = log_normalizer_rebuttal(
                    self.distance[pushes], self.belief[pushes], float(beta), self.radius
                )
            else:
                assert self.share_nodes is not None
                log_za = log_normalizer_layout(
                    self.distance[pushes],
                    self.share_nodes[pushes],
                    self.belief[pushes],
                    float(beta),
                    self.radius,
                )
            log_q[pushes] = log_z[pushes] - beta * q[pushes] - log_za
        return log_z, log_q


def step_table(
    eef: FloatArray,
    target: FloatArray,
    human_world: FloatArray,
    belief: FloatArray,
    *,
    k: float,
    input_threshold: float,
    episode: int | NDArray[np.int64] = 0,
    others: FloatArray | None = None,
) -> StepTable:
    """The :class:`StepTable` of steps given as arrays (``N`` steps).

    The operator's command is taken into the unit ball as the assistance takes it (clipped
    per axis, then scaled down to norm 1), ``u = k a_H``; ``Q`` is
    :func:`robosuite_sa.assist.model.cost` of the own goal, and ``aligned``'s rebuttal is
    :func:`robosuite_sa.assist.model.rebuttal` of the own goal among ``others`` too.

    Args:
        eef: ``(N, 3)`` end effector (m).
        target: ``(N, 3)`` the own goal's target (m).
        human_world: ``(N, 3)`` the operator's translation, world frame.
        belief: ``(N,)`` the belief shown in the own goal before each step.
        k: metres per unit of action per step (``U``).
        input_threshold: below this ``|a_H|`` the operator let go.
        episode: the steps' episode index (one int for all, or ``(N,)``).
        others: ``(N, G - 1, 3)`` the step's other goals' targets (NaN rows: no goal); None:
            the own goal alone (no push rebuts it).
    """
    a = np.clip(np.asarray(human_world, dtype=np.float64), -1.0, 1.0)
    norm = np.linalg.norm(a, axis=1)
    release = norm < input_threshold
    a = a / np.maximum(norm, 1.0)[:, None]
    n = len(a)
    q_effort = np.zeros(n)
    q_belief = np.zeros(n)
    q_aligned = np.zeros(n)
    q_away = np.zeros(n)
    _, _, node_weights = direction_nodes()
    shares = np.zeros((n, len(node_weights)))
    distance = np.linalg.norm(np.asarray(target) - np.asarray(eef), axis=1)
    b = np.asarray(belief, dtype=np.float64)
    for t in np.flatnonzero(~release):
        goals = target[t][None, :]
        if others is not None:
            rest = np.asarray(others[t], dtype=np.float64).reshape(-1, 3)
            goals = np.vstack([goals, rest[np.isfinite(rest).all(axis=1)]])
        offsets = model.goal_offsets(eef[t], goals)
        own = model.GoalOffsets(offsets.diff[:1], offsets.distance[:1])
        u = k * a[t]
        q_effort[t] = model.cost(own, u, 1.0)[0]
        q_belief[t] = model.cost(own, u, b[t])[0]
        q_aligned[t] = q_effort[t] + b[t] * model.rebuttal(offsets, u)[0]
        q_away[t] = q_effort[t] + b[t] * model.rebuttal_away(own, u)[0]
        if len(goals) > 1:
            shares[t] = far_shares(offsets)
    ep = np.broadcast_to(np.asarray(episode, dtype=np.int64), (n,)).copy()
    return StepTable(
        release, distance, q_effort, q_belief, b, ep, float(k), q_aligned, q_away, shares
    )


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
        np.concatenate([t.cost_aligned for t in tables]),  # type: ignore[misc]
        np.concatenate([t.cost_away for t in tables]),  # type: ignore[misc]
        np.concatenate([t.share_nodes for t in tables]),  # type: ignore[misc]
    )


#: Nodes of :func:`direction_nodes`: Gauss-Legendre in ``t`` with ``c = 1 - 2 t^2`` (dense
#: toward the goal, where a rational push points), times uniform azimuths.
_POLAR_NODES = 24
_AZIMUTH_NODES = 24


@lru_cache(maxsize=1)
def direction_nodes() -> tuple[FloatArray, FloatArray, FloatArray]:
    """The fixed rule over the sphere of push directions, about the own goal's direction.

    Returns:
        ``(c, phi, w)``, each ``(M,)``: the cosine with the direction to the goal, the azimuth
        about it, and the weight (they sum to ``4 pi``).
    """
    t, wt = model.gauss_legendre_unit(_POLAR_NODES)
    c = 1.0 - 2.0 * t * t
    wc = 4.0 * t * wt  # |dc / dt|
    phi = 2.0 * math.pi * (np.arange(_AZIMUTH_NODES) + 0.5) / _AZIMUTH_NODES
    cc, pp = np.meshgrid(c, phi, indexing="ij")
    ww = np.repeat(wc, _AZIMUTH_NODES) * (2.0 * math.pi / _AZIMUTH_NODES)
    return cc.ravel(), pp.ravel(), ww


def far_shares(offsets: model.GoalOffsets) -> FloatArray:
    """``(M,)`` the rebuttal share of goal 0 (of ``offsets``) for a push along each direction of
    :func:`direction_nodes`, far from the goals (``p_i -> u . (theta_i - s) / D_i``):
    :func:`robosuite_sa.assist.model.rebuttal` divided by ``|u|``, which then depends on the
    direction alone."""
    diff, distance = offsets
    if len(distance) < 2 or distance[0] <= 1e-12:
        return np.zeros(len(direction_nodes()[2]))
    here = distance > 1e-12
    dirs = np.zeros_like(diff)
    np.divide(diff, distance[:, None], out=dirs, where=here[:, None])
    z = dirs[0]
    helper = np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = np.cross(z, helper)
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    c, phi, _ = direction_nodes()
    sin = np.sqrt(np.maximum(1.0 - c * c, 0.0))
    omega = c[:, None] * z + (sin * np.cos(phi))[:, None] * x + (sin * np.sin(phi))[:, None] * y
    cos_others = omega @ dirs[1:][here[1:]].T  # (M, G') toward each other goal
    if cos_others.shape[1] == 0:
        return np.zeros(len(c))
    sep = np.maximum(1.0 - dirs[1:][here[1:]] @ z, model.REBUTTAL_MIN_SEPARATION)
    share = ((cos_others - c[:, None]) / sep[None, :]).max(axis=1)
    return np.clip(share, 0.0, 1.0)


#: Beyond this many steps from the goal the far-field cost is used for ``aligned``'s
#: normaliser (its error there is below ``beta U / 40`` nats); nearer, the radial rule.
_FAR_STEPS = 20.0


def _radial_unit(x: FloatArray) -> FloatArray:
    """``f(x) = int_0^1 t^2 e^{-x t} dt`` for ``x >= 0`` (its series near 0)."""
    x = np.asarray(x, dtype=np.float64)
    out = np.empty_like(x)
    small = x < 1e-2
    xs = x[small]
    out[small] = 1.0 / 3.0 - xs / 4.0 + xs * xs / 10.0 - xs**3 / 36.0
    xl = x[~small]
    out[~small] = (2.0 - np.exp(-xl) * (xl * xl + 2.0 * xl + 2.0)) / xl**3
    return out


def log_normalizer_layout(
    distances: FloatArray,
    share_nodes: FloatArray,
    rebuttal_weight: FloatArray,
    beta: float,
    radius: float,
) -> FloatArray:
    """``log Z_a`` per step of ``aligned``'s push cost, whose rebuttal depends on the layout.

    ``Z_a = ∫_{|u| <= U} exp(-beta [d(s + u, theta) - d(s, theta) + |u| + g |u| e(u)]) du``

    with ``e`` the rebuttal share (:func:`far_shares` at the nodes of :func:`direction_nodes`).
    Beyond :data:`_FAR_STEPS` steps from the goal, ``d(s + u) - d(s) -> -|u| c`` and the radial
    integral is closed-form, ``∫_0^U r^2 e^{-lambda r} dr = U^3 f(lambda U)`` with ``lambda =
    beta (1 - c + g e)``; the far field's own error (0.005-0.03 nats at 20-80 steps from the
    goal), nearly the same with the rebuttal as without it, is taken out by the exact plain
    normaliser (:func:`~robosuite_sa.assist.model.log_normalizer`, weight 1) against its far
    form. Nearer, ``d(s + u)`` is exact and the radial integral uses the 16-node
    Gauss-Legendre rule. With ``e = 0`` it is the effort model's normaliser, and with the share
    of :func:`~robosuite_sa.assist.model.rebuttal_away` :func:`log_normalizer_rebuttal` (tested).

    Args:
        distances: ``(N,)`` ``D`` (m).
        share_nodes: ``(N, M)`` ``e`` at the direction nodes.
        rebuttal_weight: ``(N,)`` ``g``, the belief shown in the goal.
        beta: rationality, > 0.
        radius: ``U`` (m).

    Returns:
        ``(N,)`` ``log Z_a``.
    """
    c, _, w = direction_nodes()
    d = np.asarray(distances, dtype=np.float64)
    g = np.asarray(rebuttal_weight, dtype=np.float64)
    e = np.asarray(share_nodes, dtype=np.float64)
    out = np.empty(len(d))
    far = d >= _FAR_STEPS * radius
    if far.any():
        lam = beta * radius * ((1.0 - c)[None, :] + g[far, None] * e[far])
        layout = np.log((_radial_unit(lam) * w).sum(axis=1))
        # The far-field cost's own error (about beta U^2 / (4 D) per push) is nearly the
        # same with and without the rebuttal: take it out with the exact plain normaliser.
        plain = math.log(float((_radial_unit(beta * radius * (1.0 - c)) * w).sum()))
        exact = model.log_normalizer(d[far], np.ones(int(far.sum())), beta, radius)
        out[far] = exact + layout - plain  # the factors U^3 of both far forms cancel
    near = np.flatnonzero(~far)
    if len(near):
        t, wr = model.gauss_legendre_unit(model.QUAD_NODES)
        r = (radius * t)[None, :, None]
        log_weights = (
            np.log(w)[None, None, :] + np.log(radius * wr * t * t * radius**2)[None, :, None]
        )
        for lo in range(0, len(near), _NEAR_CHUNK):  # (steps, radial nodes, directions)
            i = near[lo : lo + _NEAR_CHUNK]
            di = d[i][:, None, None]
            rho = np.sqrt(np.maximum(di * di + r * r - 2.0 * di * r * c[None, None, :], 0.0))
            expo = -beta * (rho - di + r * (1.0 + g[i][:, None, None] * e[i][:, None, :]))
            out[i] = model.logsumexp_rows((expo + log_weights).reshape(len(i), -1))
    return out


#: Steps of the near rule of :func:`log_normalizer_layout` evaluated at once (memory).
_NEAR_CHUNK = 256


def log_likelihood_steps(
    table: StepTable, human_model: str, beta: float, log_volume: float
) -> FloatArray:
    """``(N,)`` the log-likelihood of every step under ``human_model`` (module docstring).

    ``log P(let go) = log V - log(V + Z)``, ``log p(u) = log q - log(V + Z)`` with
    ``log Z = log_normalizer(D, w, beta, U)`` of :mod:`robosuite_sa.assist.model` (the
    steps passed as its goals) and ``log q`` of :meth:`StepTable.log_terms`.

    Args:
        table: the steps.
        human_model: one of :data:`HUMAN_MODELS`.
        beta: rationality (1/m), > 0.
        log_volume: ``log V`` (V in m^3).
    """
    if len(table) == 0:
        return np.zeros(0)
    log_z, log_q = table.log_terms(human_model, float(beta))
    log_denominator = np.logaddexp(log_volume, log_z)
    return np.where(table.release, log_volume, log_q) - log_denominator


#: Gauss-Legendre nodes of the rebuttal normaliser's angular rule over pushes pointing away.
_AWAY_NODES = 24


def log_normalizer_rebuttal(
    distances: FloatArray, rebuttal_weight: FloatArray, beta: float, radius: float
) -> FloatArray:
    """``log Z_a`` per step: the normaliser over the ball of the rebuttal cost.

    ``Z_a = ∫_{|u| <= U} exp(-beta [d(s + u, theta) - d(s, theta) + |u| + g rebuttal(u)]) du``

    with ``rebuttal(u) = max(0, -|u| c)`` (``c`` the cosine between ``u`` and ``theta - s``,
    :func:`~robosuite_sa.assist.model.rebuttal`). In spherical coordinates about the direction
    to the goal (``D = d(s, theta)``, ``r = |u|``, ``rho = sqrt(D^2 + r^2 - 2 D r c)``):

    ``Z_a = ∫_0^U 2 pi r^2 e^{-beta r} [A+(r) + A-(r)] dr``

    - pushes with a part toward the goal (``c >= 0``) carry no rebuttal, and their angular
      integral is closed-form as in :func:`~robosuite_sa.assist.model.log_normalizer`, over
      ``rho`` from ``|D - r|`` to ``m = sqrt(D^2 + r^2)``: ``A+ = e^{beta D} [h(beta |D - r|) -
      h(beta m)] / (beta^2 D r)``, ``h(x) = e^{-x} (1 + x)``;
    - pushes pointing away (``c = -t``, ``t`` in [0, 1]): ``A- = ∫_0^1 exp(-beta (rho - D) -
      beta g r t) dt`` by a fixed Gauss-Legendre rule of :data:`_AWAY_NODES` nodes (a smooth
      integrand that only falls with ``t``; where it falls steeply, ``beta r`` large, ``A-``
      is below ``e^{-beta r}`` of ``A+`` and its error does not show).

    The radial integral is :mod:`robosuite_sa.assist.model`'s rule (16 Gauss-Legendre nodes,
    split at ``min(D, U)``), in log space. With ``g = 0`` it equals ``log_normalizer`` with the
    effort weight 1 (tested), and Monte Carlo for ``g > 0`` (tested).

    Args:
        distances: ``(N,)`` ``D`` (m).
        rebuttal_weight: ``(N,)`` ``g``, the belief shown in the goal.
        beta: rationality, > 0.
        radius: ``U`` (m).

    Returns:
        ``(N,)`` ``log Z_a``.
    """
    d, r, log_w = model.two_panel_nodes(np.asarray(distances, dtype=np.float64), radius)
    rw = np.asarray(rebuttal_weight, dtype=np.float64)[:, None]
    # toward: the closed form over rho in [|D - r|, sqrt(D^2 + r^2)]
    log_toward = model.log_angular_toward(d, r, beta, np.sqrt(d * d + r * r))
    # away: Gauss-Legendre over t = -c in [0, 1]
    ta, wa = model.gauss_legendre_unit(_AWAY_NODES)
    rr = r[:, :, None]
    rho = np.sqrt(d[:, :, None] ** 2 + rr * rr + 2.0 * d[:, :, None] * rr * ta)
    expo = -beta * (rho - d[:, :, None]) - beta * rw[:, :, None] * rr * ta
    log_away = model.logsumexp_rows((expo + np.log(wa)).reshape(-1, len(ta))).reshape(r.shape)
    log_angular = np.logaddexp(log_toward, log_away)
    return model.logsumexp_rows(log_w + _LOG_2PI + 2.0 * np.log(r) - beta * r + log_angular)


def sample_input(
    rng: np.random.Generator,
    eef: FloatArray,
    target: FloatArray,
    effort_weight: float,
    beta: float,
    log_volume: float,
    radius: float,
    *,
    rebuttal_weight: float | None = None,
    others: FloatArray | None = None,
    away_only: bool = False,
    batch: int = 256,
) -> FloatArray:
    """One draw ``u`` (m, ``(3,)``; zeros for letting go) from the model's distribution.

    Let go with probability ``V / (V + Z)``; otherwise draw from ``exp(-beta Q) / Z`` on the
    ball by rejection: proposals uniform in the ball, accepted with probability
    ``exp(-beta Q(u)) / M``, ``M = exp(beta (1 - w) U)`` bounding ``exp(-beta Q)`` there
    (``d(s + u) - d(s) >= -|u|``, so ``-beta Q <= beta (1 - w) |u|``). Exact for any ``w`` in
    [0, 1]. With ``rebuttal_weight`` ``g`` (the ``aligned`` and ``away`` models), ``w`` sets
    only ``P(let go)`` and the push is drawn from ``exp(-beta Q_a)``, ``Q_a = Q(w = 1) + g
    rebuttal(u) >= 0`` (``M = 1``), the rebuttal of the own goal among ``others``
    (:func:`~robosuite_sa.assist.model.rebuttal`; with ``away_only``
    :func:`~robosuite_sa.assist.model.rebuttal_away`, which needs no other goal).

    Args:
        rng: the generator.
        eef: ``(3,)`` end effector (m).
        target: ``(3,)`` the operator's goal (m).
        effort_weight: ``w`` (1 for ``effort``, the shown belief for ``belief`` and
            ``aligned``), in [0, 1].
        beta: rationality (1/m).
        log_volume: ``log V``.
        radius: ``U`` (m).
        rebuttal_weight: ``g`` in [0, 1] for the ``aligned`` model's pushes; None: the
            pushes of ``effort`` or ``belief``.
        others: ``(G - 1, 3)`` the other goals (m), for ``aligned``'s rebuttal.
        away_only: the ``away`` model's rebuttal.
        batch: proposals drawn at a time.
    """
    if not 0.0 <= effort_weight <= 1.0:
        raise InvalidConfig(f"`effort_weight` must be in [0, 1], got {effort_weight}")
    if rebuttal_weight is not None and not 0.0 <= rebuttal_weight <= 1.0:
        raise InvalidConfig(f"`rebuttal_weight` must be in [0, 1], got {rebuttal_weight}")
    goals = np.asarray(target, float)[None, :]
    if others is not None and len(others):
        goals = np.vstack([goals, np.asarray(others, float).reshape(-1, 3)])
    every = model.goal_offsets(np.asarray(eef, float), goals)
    offsets = model.GoalOffsets(every.diff[:1], every.distance[:1])
    log_z = float(
        model.log_normalizer(offsets.distance, np.array([effort_weight]), beta, radius)[0]
    )
    if math.log(rng.uniform()) < log_volume - np.logaddexp(log_volume, log_z):
        return np.zeros(3)
    push_weight = effort_weight if rebuttal_weight is None else 1.0
    log_bound = beta * (1.0 - push_weight) * radius
    while True:
        v = rng.normal(size=(batch, 3))
        v /= np.linalg.norm(v, axis=1, keepdims=True)
        u = v * (radius * rng.uniform(size=batch) ** (1.0 / 3.0))[:, None]
        log_accept = np.log(rng.uniform(size=batch))
        for j in range(batch):  # Q by the assistance's own cost, no second copy of it
            q = float(model.cost(offsets, u[j], push_weight)[0])
            if rebuttal_weight:
                part = (
                    model.rebuttal_away(offsets, u[j]) if away_only else model.rebuttal(every, u[j])
                )
                q += rebuttal_weight * float(part[0])
            if log_accept[j] < -beta * q - log_bound:
                return u[j]
