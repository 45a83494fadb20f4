"""The maths of goal inference, assistance and arbitration, as pure vectorised functions.

Notation (docs/design.md): ``s`` the end-effector position (m), ``theta_i`` the goals (m,
shape ``(G, 3)``), ``a_H`` the operator's translation command in the unit ball, ``u = k * a_H``
the displacement it asks for in one control step (m), ``U = k`` the largest such displacement,
``w_i`` the effort weight (1, or the belief in the aligned mode).

What :class:`~robosuite_sa.assist.SharedAutonomy` reads from one step (docs/design.md, "What a
step tells the robot"): a push (``|a_H|`` at least the input threshold) by
:func:`push_log_likelihood`, the paper's cost with ``w = 1`` plus, in the aligned mode, the
belief-weighted :func:`rebuttal` (the part of the push that another goal explains better);
letting go by :func:`release_log_likelihood`, which is informative only where the effort weight
is the belief. :func:`log_likelihood` with the per-goal :func:`log_normalizer` is the paper's
likelihood taken literally (``aligned_model="paper"``).
"""

from __future__ import annotations

import math
from functools import lru_cache
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

__all__ = [
    "BELIEF_FLOOR",
    "REBUTTAL_MIN_ANGLE_DEG",
    "REBUTTAL_MIN_SEPARATION",
    "GoalOffsets",
    "blend",
    "clip_belief",
    "cost",
    "gauss_legendre_unit",
    "goal_offsets",
    "log_angular_toward",
    "log_likelihood",
    "log_normalizer",
    "log_normalizer_far",
    "logsumexp_rows",
    "opposes",
    "push_log_likelihood",
    "rebuttal",
    "rebuttal_away",
    "release_log_likelihood",
    "robot_action",
    "two_panel_nodes",
    "update_alpha",
    "update_belief",
]

FloatArray = NDArray[np.float64]

#: No goal's belief drops below this, so that a goal can always be recovered in log space
#: (an exact zero would stay zero for ever).
BELIEF_FLOOR = 1e-12
#: Gauss-Legendre nodes per radial panel of the normaliser's quadrature.
QUAD_NODES = 16
_LOG_2PI = math.log(2.0 * math.pi)


@lru_cache(maxsize=8)
def gauss_legendre_unit(n: int) -> tuple[FloatArray, FloatArray]:
    """Nodes and weights of n-point Gauss-Legendre on [0, 1]."""
    x, w = np.polynomial.legendre.leggauss(n)
    return 0.5 * (x + 1.0), 0.5 * w


class GoalOffsets(NamedTuple):
    """Where the goals lie from the end-effector: computed once a step, read by every function.

    Attributes:
        diff: ``(G, 3)`` ``theta_i - s`` in metres.
        distance: ``(G,)`` ``D_i = d(s, theta_i) = |theta_i - s|`` in metres.
    """

    diff: FloatArray
    distance: FloatArray


def goal_offsets(s: FloatArray, goals: FloatArray) -> GoalOffsets:
    """The offsets of ``goals`` (``(G, 3)``, m) from the end-effector position ``s`` (``(3,)``)."""
    diff = goals - s
    return GoalOffsets(diff, np.sqrt(np.einsum("ij,ij->i", diff, diff)))


def cost(offsets: GoalOffsets, u: FloatArray, effort_weight: FloatArray | float) -> FloatArray:
    """The paper's cost Q for every goal at once (lower is better).

    ``Q_i(s, u) = d(s + u, theta_i) - d(s, theta_i) + w_i * |u|``

    ``d(s + u, theta_i)^2 = D_i^2 - 2 u . (theta_i - s) + |u|^2`` reuses the offsets instead
    of a second pass over the goals.

    Args:
        offsets: the goals seen from ``s`` (:func:`goal_offsets`).
        u: ``(3,)`` displacement asked for in one step (m).
        effort_weight: ``w_i``, a scalar or ``(G,)``.

    Returns:
        ``(G,)`` costs in metres.
    """
    diff, d_now = offsets
    uu = float(np.dot(u, u))
    d_next = np.sqrt(np.maximum(d_now * d_now - 2.0 * np.dot(diff, u) + uu, 0.0))
    return d_next - d_now + effort_weight * math.sqrt(uu)


def log_normalizer(
    distances: FloatArray, effort_weight: FloatArray, beta: float, radius: float
) -> FloatArray:
    """``log Z_i`` for every goal: the Boltzmann normaliser over the ball of actions.

    ``Z_i = integral over |u| <= U of exp(-beta * Q_i(s, u)) du``

    In spherical coordinates about the direction to the goal, with ``D = d(s, theta_i)``,
    ``r = |u|`` and ``c`` the cosine of the angle between ``u`` and ``theta_i - s``,
    ``d(s + u, theta_i) = rho = sqrt(D^2 + r^2 - 2 D r c)``, and substituting ``rho`` for ``c``
    (``dc = -rho drho / (D r)``) the angular integral is closed-form:

    ``int_{-1}^{1} exp(-beta (rho - D)) dc = e^{beta D} [h(beta a) - h(beta b)] / (beta^2 D r)``

    with ``a = |D - r|``, ``b = D + r`` and ``h(x) = e^{-x} (1 + x)``. What remains,

    ``Z_i = int_0^U 2 pi r^2 e^{-beta w_i r} (angular integral) dr``,

    is a smooth 1-D integral for ``D >= U``, computed with a fixed Gauss-Legendre rule of
    :data:`QUAD_NODES` nodes, as a direct sum while that is safe. When a goal lies inside the
    ball (``D < U``) the integrand has a kink at ``r = D`` and the rule is applied on
    ``[0, D]`` and ``[D, U]``, in log space (as for very large ``beta``). Vectorised over
    goals: deterministic, finite for any ``beta`` in the configured range, and microseconds.

    Args:
        distances: ``(G,)`` ``D_i = d(s, theta_i)`` in metres.
        effort_weight: ``(G,)`` ``w_i``.
        beta: rationality, > 0.
        radius: ``U``, the ball's radius in metres (> 0).

    Returns:
        ``(G,)`` ``log Z_i``.
    """
    d_min = float(distances.min())
    if d_min >= radius and beta * radius <= _DIRECT_MAX_BETA_U and beta * d_min >= 1e-3:
        return _log_normalizer_direct(distances, effort_weight, beta, radius)
    return _log_normalizer_two_panels(distances, effort_weight, beta, radius)


#: Above this ``beta * U`` the direct sum could overflow; the log-space rule takes over.
_DIRECT_MAX_BETA_U = 30.0


@lru_cache(maxsize=64)
def _direct_weights(beta: float, radius: float, n: int) -> tuple[FloatArray, FloatArray]:
    """Per-node constants of the direct rule: ``beta * r_j`` and the ``(n, 2)`` weights.

    With ``c_j = U w_j 2 pi r_j / beta^2``, ``A_j = 1 - e^{-2 beta r_j}`` and
    ``B_j = beta r_j (1 + e^{-2 beta r_j})``, the columns are ``c_j A_j`` and ``c_j B_j``.
    """
    t, wq = gauss_legendre_unit(n)
    r = radius * t
    br = beta * r
    c = radius * wq * 2.0 * math.pi * r / beta**2
    e = np.exp(-2.0 * br)
    return br, np.stack([c * -np.expm1(-2.0 * br), c * br * (1.0 + e)], axis=1)


def _log_normalizer_direct(
    distances: FloatArray, effort_weight: FloatArray, beta: float, radius: float
) -> FloatArray:
    """:func:`log_normalizer` for ``D >= U``, as a plain sum (no logs inside).

    For ``D >= U`` one panel suffices, and ``(1 + beta a) e^{-beta a} - (1 + beta b)
    e^{-beta b}``, times ``e^{beta D}``, is ``(1 + beta D) A_j - B_j`` at node ``r_j``, so

    ``Z_i D_i = sum_j c_j e^{beta r_j (1 - w_i)} [(1 + beta D_i) A_j - B_j]``.

    Safe while ``beta U`` is moderate (no overflow) and ``beta D`` is not tiny (no
    cancellation); :func:`log_normalizer` checks both before it comes here.
    """
    br, weights = _direct_weights(beta, radius, QUAD_NODES)
    sums = np.dot(np.exp((1.0 - effort_weight)[:, None] * br), weights)
    return np.log(((1.0 + beta * distances) * sums[:, 0] - sums[:, 1]) / distances)


def two_panel_nodes(
    distances: FloatArray, radius: float
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """The radial rule of :func:`log_normalizer` for goals within reach of one step:
    :data:`QUAD_NODES` Gauss-Legendre nodes on each of ``[0, min(D, U)]`` and ``[min(D, U),
    U]``. Returns ``(d, r, log_w)``: ``d`` ``(N, 1)`` the distances (floored at 1e-12, the limit
    of the same formulas at ``D = 0``), ``r`` ``(N, 2n)`` the nodes, ``log_w`` their log weights
    (-inf for a zero-width second panel)."""
    t, wq = gauss_legendre_unit(QUAD_NODES)
    d = np.maximum(distances, 1e-12)[:, None]
    split = np.minimum(d, radius)
    r = np.concatenate([split * t, split + (radius - split) * t], axis=1)
    with np.errstate(divide="ignore"):  # a zero-width second panel has weight 0
        log_w = np.log(np.concatenate([split * wq, (radius - split) * wq], axis=1))
    return d, r, log_w


def log_angular_toward(d: FloatArray, r: FloatArray, beta: float, outer: FloatArray) -> FloatArray:
    """``log`` of the angular integral ``e^{beta D} [h(beta |D - r|) - h(beta outer)] / (beta^2
    D r)``, ``h(x) = e^{-x} (1 + x)``: the directions whose distance to the goal after the push
    runs from ``|D - r|`` to ``outer`` (``D + r``: every direction, :func:`log_normalizer`)."""
    xa = beta * np.abs(d - r)
    xb = beta * outer
    log_ha = np.log1p(xa) - xa
    log_hb = np.log1p(xb) - xb
    # log[h(xa) - h(xb)] = log h(xa) + log(1 - h(xb)/h(xa)), with h(xb) < h(xa).
    log_diff = log_ha + np.log(-np.expm1(np.minimum(log_hb - log_ha, -1e-300)))
    return beta * d - 2.0 * math.log(beta) - np.log(d * r) + log_diff


def logsumexp_rows(terms: FloatArray) -> FloatArray:
    """``log sum exp`` of each row of ``terms``, computed safely."""
    top = np.max(terms, axis=1, keepdims=True)
    return (top + np.log(np.sum(np.exp(terms - top), axis=1, keepdims=True)))[:, 0]


def _log_normalizer_two_panels(
    distances: FloatArray, effort_weight: FloatArray, beta: float, radius: float
) -> FloatArray:
    """:func:`log_normalizer` split at ``r = min(D, U)``, for goals within reach of one step."""
    d, r, log_w = two_panel_nodes(distances, radius)
    log_angular = log_angular_toward(d, r, beta, d + r)
    terms = log_w + _LOG_2PI + 2.0 * np.log(r) - beta * effort_weight[:, None] * r + log_angular
    return logsumexp_rows(terms)


def log_likelihood(
    offsets: GoalOffsets,
    u: FloatArray,
    effort_weight: FloatArray,
    beta: float,
    radius: float,
    *,
    normalize: bool = True,
    normalizer_weight: FloatArray | None = None,
) -> FloatArray:
    """``log P(u | s, theta_i)`` for every goal (maximum-entropy Boltzmann model).

    ``log P(u | s, theta_i) = -beta * Q_i(s, u) - log Z_i``; with ``normalize=False`` the
    paper-literal ``-beta * Q_i(s, u)`` (the proportionality alone), under which an input of
    zero carries no information. ``normalizer_weight`` is the effort weight inside ``Z_i``
    (``effort_weight`` if None); the aligned mode's release model
    (:class:`~robosuite_sa.assist.SharedAutonomy`) uses 1 there while the operator pushes.

    Args:
        offsets: the goals seen from ``s`` (:func:`goal_offsets`).
        u: ``(3,)`` displacement asked for in one step (m).
        effort_weight: ``(G,)`` ``w_i`` in the cost.
        beta: rationality, > 0.
        radius: ``U``, the ball's radius in metres (> 0).
        normalize: subtract ``log Z_i`` (:func:`log_normalizer`).
        normalizer_weight: ``(G,)`` ``w_i`` inside ``Z_i``; ``effort_weight`` if None.

    Returns:
        ``(G,)`` log-likelihoods.
    """
    ll = -cost(offsets, u, effort_weight) * beta
    if normalize:
        zw = effort_weight if normalizer_weight is None else normalizer_weight
        ll -= log_normalizer(offsets.distance, zw, beta, radius)
    return ll


def log_normalizer_far(effort_weight: FloatArray, beta: float, radius: float) -> FloatArray:
    """``log Z(w)`` of the paper's cost for a goal far beyond one step, for every weight.

    Far from the goal (``D >> U``), ``d(s + u, theta) - d(s, theta) -> -r c`` with ``r = |u|``
    and ``c`` the cosine between ``u`` and the direction to the goal, so

    ``Z(w) = int_0^U 2 pi r^2 e^{-beta w r} int_{-1}^{1} e^{beta r c} dc dr
    = (2 pi / beta) int_0^U r e^{beta (1 - w) r} (1 - e^{-2 beta r}) dr``,

    the ``D -> inf`` limit of :func:`log_normalizer`. It depends on the effort weight alone, not
    on where the goal is: letting go is then evidence about the weight (the belief the robot
    shows, in the aligned mode), never about where the arm happens to be. Computed with the
    fixed Gauss-Legendre rule of :data:`QUAD_NODES` nodes in log space (finite for any
    ``beta``); every node's term falls as ``w`` grows, so the result is strictly decreasing in
    ``w`` whatever the rounding of the quadrature.

    Args:
        effort_weight: ``(G,)`` ``w_i``.
        beta: rationality, > 0.
        radius: ``U``, the ball's radius in metres (> 0).

    Returns:
        ``(G,)`` ``log Z(w_i)``.
    """
    t, wq = gauss_legendre_unit(QUAD_NODES)
    r = radius * t
    br = beta * r
    base = np.log(radius * wq * r) + np.log(-np.expm1(-2.0 * br)) + br
    terms = base[None, :] - np.asarray(effort_weight, dtype=np.float64)[:, None] * br[None, :]
    top = terms.max(axis=1, keepdims=True)
    log_sum = (top + np.log(np.exp(terms - top).sum(axis=1, keepdims=True)))[:, 0]
    return math.log(2.0 * math.pi / beta) + log_sum


#: Below this angle between two goals (seen from the arm) a push straight at one rebuts the
#: other only in proportion: ``1 - cos`` of it is the smallest separation :func:`rebuttal`
#: divides by, so that goals in line with the arm are not told apart by rounding.
REBUTTAL_MIN_ANGLE_DEG = 5.0
#: ``1 - cos`` of :data:`REBUTTAL_MIN_ANGLE_DEG`.
REBUTTAL_MIN_SEPARATION = 1.0 - math.cos(math.radians(REBUTTAL_MIN_ANGLE_DEG))


def rebuttal(offsets: GoalOffsets, u: FloatArray) -> FloatArray:
    """How much of the push ``u`` rebuts each goal (m): ``|u|`` times its rebuttal share.

    With ``p_i = d(s, theta_i) - d(s + u, theta_i)`` the progress the push makes toward goal
    ``i`` (the paper's cost is ``-p_i + |u|``), another goal ``j`` explains the push better
    than ``i`` when ``p_j > p_i``; how decisively is measured against the goals' separation,
    ``S_ij = |u| max(1 - cos phi_ij, 1 - cos 5 deg)`` (``phi_ij`` the angle between them seen
    from ``s``), the advantage of ``j`` over ``i`` of a push straight at ``j`` far from both.
    The share is ``max_j clip((p_j - p_i) / S_ij, 0, 1)``: 0 for the goal that explains the
    push best (and for a goal at ``s`` itself, which no push points at), 1 for a goal that a
    push straight at another goal, or straight away from it, leaves behind. Goals 10 degrees
    apart are told apart as decisively as goals 90 degrees apart: a person aims at an object,
    not at a difference of distances (docs/design.md, "What a step tells the robot").

    Args:
        offsets: the goals seen from ``s`` (:func:`goal_offsets`).
        u: ``(3,)`` displacement asked for in one step (m).

    Returns:
        ``(G,)`` lengths in metres, each in ``[0, |u|]``.
    """
    diff, distance = offsets
    size = math.sqrt(float(np.dot(u, u)))
    out = np.zeros_like(distance)
    if len(distance) < 2 or size == 0.0:
        return out
    d_next = np.sqrt(np.maximum(distance * distance - 2.0 * (diff @ u) + size * size, 0.0))
    progress = distance - d_next
    here = distance > 1e-12
    dirs = np.zeros_like(diff)
    np.divide(diff, distance[:, None], out=dirs, where=here[:, None])
    separation = np.maximum(1.0 - dirs @ dirs.T, REBUTTAL_MIN_SEPARATION)
    advantage = (progress[None, :] - progress[:, None]) / (size * separation)
    np.fill_diagonal(advantage, 0.0)
    share = np.clip(advantage.max(axis=1), 0.0, 1.0)
    share[~here] = 0.0
    return size * share


def rebuttal_away(offsets: GoalOffsets, u: FloatArray) -> FloatArray:
    """How far the push ``u`` points away from each goal (m): ``max(0, -u . (theta_i - s) / D_i)``.

    The rebuttal of ``aligned_model="away"`` (the reading before :func:`rebuttal`): zero for a
    push with any component toward the goal, so that between goals closer than 90 degrees a
    push straight at one never rebuts the other; ``|u|`` for a push straight away from it;
    zero for a goal at ``s`` itself (no direction to push away from).

    Args:
        offsets: the goals seen from ``s`` (:func:`goal_offsets`).
        u: ``(3,)`` displacement asked for in one step (m).

    Returns:
        ``(G,)`` lengths in metres, each in ``[0, |u|]``.
    """
    diff, distance = offsets
    along = np.dot(diff, u)
    away = np.zeros_like(distance)
    np.divide(-along, distance, out=away, where=(along < 0.0) & (distance > 1e-12))
    return away


def push_log_likelihood(
    offsets: GoalOffsets,
    u: FloatArray,
    rebuttal_weight: FloatArray | float,
    beta: float,
    *,
    away_only: bool = False,
) -> FloatArray:
    """``log P(u | s, theta_i)`` of a push, up to a constant shared by every goal.

    ``log P = -beta * [d(s + u, theta_i) - d(s, theta_i) + |u| + r_i * rebuttal_i(u)]``

    The paper's cost with the effort weight 1 (the model of `learning` and `communication`),
    plus, in `aligned` (``r_i = b(theta_i)``), the belief shown in a goal times the part of the
    push that another goal explains better (:func:`rebuttal`; with ``away_only`` the part that
    points away from it, :func:`rebuttal_away`): a push that a goal the robot shows explains
    worse than another counts against it the more, the more the robot believes in it, and the
    goal that explains a push best never pays anything beyond the paper's baseline, so no such
    push lowers it. The robot reads pushes by this cost alone: the normaliser of the
    belief-weighted rebuttal over the ball (which the human model's fit computes,
    :mod:`robosuite_sa.fit.likelihood`) would favour the shown leader on every push, whichever
    way it points, the literal model's lock-in (docs/design.md).

    Args:
        offsets: the goals seen from ``s`` (:func:`goal_offsets`).
        u: ``(3,)`` displacement asked for in one step (m).
        rebuttal_weight: ``r_i``, a scalar or ``(G,)`` (0: the baseline model).
        beta: rationality, > 0.
        away_only: read the rebuttal as the part pointing away (``aligned_model="away"``).

    Returns:
        ``(G,)`` log-likelihoods (up to one constant).
    """
    q = cost(offsets, u, 1.0)
    if np.any(rebuttal_weight):
        part = rebuttal_away(offsets, u) if away_only else rebuttal(offsets, u)
        q = q + rebuttal_weight * part
    return -beta * q


def release_log_likelihood(effort_weight: FloatArray, beta: float, radius: float) -> FloatArray:
    """``log P(u = 0 | theta_i)``: letting go, ``-log Z(w_i)`` (:func:`log_normalizer_far`).

    A zero input costs nothing under any goal (``Q_i(s, 0) = 0``), so all it tells is the
    normaliser: with the effort weight 1 (`learning`, `communication`) the same for every goal
    (letting go says nothing, the premise of the paper's baselines); with ``w_i = b(theta_i)``
    (`aligned`) the larger, the more the robot believes in the goal (letting go confirms what
    the robot shows), with no dependence on where the arm is.
    """
    return -log_normalizer_far(effort_weight, beta, radius)


def clip_belief(belief: FloatArray, max_belief: float) -> FloatArray:
    """Floor every goal at :data:`BELIEF_FLOOR` and clip the top one at ``max_belief``.

    The mass removed from the top goal is shared among the others in proportion to their
    belief, so the result still sums to one. With a single goal the belief is ``[1]``.
    """
    if belief.shape[0] == 1:
        return np.ones(1)
    b = np.maximum(belief, BELIEF_FLOOR)
    b /= b.sum()
    return _cap_top(b, max_belief)


def _cap_top(b: FloatArray, max_belief: float) -> FloatArray:
    """Clip the largest entry of the normalised ``b`` at ``max_belief`` (in place)."""
    top = int(b.argmax())
    if b[top] > max_belief:
        b[top] = 0.0
        b *= (1.0 - max_belief) / b.sum()  # the others' own sum: 1 - b[top] would cancel
        b[top] = max_belief
    return b


def update_belief(belief: FloatArray, log_lik: FloatArray, max_belief: float) -> FloatArray:
    """One recursive Bayesian update, in log space.

    ``log b'(theta_i) = log b(theta_i) + log P(u | s, theta_i)``, normalised with logsumexp
    (as ``exp(x - max x)`` and a sum), floored and clipped as in :func:`clip_belief`.
    """
    if belief.shape[0] == 1:
        return np.ones(1)
    log_post = np.log(belief)  # a belief from clip_belief/update_belief is >= the floor
    log_post += log_lik
    log_post -= log_post.max()
    post = np.exp(log_post)
    np.maximum(post, BELIEF_FLOOR, out=post)
    post /= post.sum()
    return _cap_top(post, max_belief)


def robot_action(
    offsets: GoalOffsets,
    belief: FloatArray,
    k: float,
    gain: float,
    target: str,
    limit: float = 1.0,
) -> FloatArray:
    """The robot's translation command, in the operator's units (unit action = k m/step).

    ``a_R = gain * sum_i b(theta_i) * (theta_i - s) / k``  (``target="expected"``, the paper)
    ``a_R = gain * (theta_argmax - s) / k``                (``target="argmax"``, ref. code)

    then scaled down, direction kept, so that its norm is at most ``limit`` (1: never faster
    than the operator's full stick in any direction; a per-component clip would let a diagonal
    reach ``sqrt(3)`` times that).

    Args:
        offsets: the goals seen from ``s`` (:func:`goal_offsets`).
        belief: ``(G,)`` belief over the goals.
        k: metres per unit of action per step.
        gain: the assistance gain.
        target: ``"expected"`` or ``"argmax"``.
        limit: the norm the action is scaled down to (``AssistConfig.robot_speed``).
    """
    diff = offsets.diff
    delta = diff[int(belief.argmax())] if target == "argmax" else np.dot(belief, diff)
    a = delta * (gain / k)
    x, y, z = a.tolist()  # three entries: cheaper than numpy's norm
    norm = math.sqrt(x * x + y * y + z * z)
    if norm <= limit:
        return a
    return a / norm if limit == 1.0 else a * (limit / norm)  # the first: bit for bit as ever


def blend(human: FloatArray, robot: FloatArray, alpha: float) -> FloatArray:
    """``a_B = (1 - alpha) * a_H + alpha * a_R``."""
    return (1.0 - alpha) * human + alpha * robot


def opposes(human: FloatArray, robot: FloatArray, yield_cos: float, input_threshold: float) -> bool:
    """Whether the operator pushes against the robot: ``cos(a_H, a_R) < yield_cos``.

    Only a push counts (``|a_H| >= input_threshold``); a robot command of zero is never
    opposed.
    """
    hx, hy, hz = human.tolist()
    rx, ry, rz = robot.tolist()
    hn = math.sqrt(hx * hx + hy * hy + hz * hz)
    rn = math.sqrt(rx * rx + ry * ry + rz * rz)
    if hn < input_threshold or rn < 1e-9:
        return False
    return (hx * rx + hy * ry + hz * rz) < yield_cos * hn * rn


def update_alpha(
    alpha: float,
    human_norm: float,
    *,
    input_threshold: float,
    step_up: float,
    step_down: float,
    alpha_min: float,
    alpha_max: float,
    opposed: bool = False,
    step_yield: float = 1.0,
) -> float:
    """The arbitration schedule, which yields to a person pushing against the robot.

    ``alpha <- max(alpha - step_yield, 0)``        while the operator pushes against the robot
    ``alpha <- min(alpha + step_up, alpha_max)``   while ``|a_H| < input_threshold``
    ``alpha <- max(alpha - step_down, alpha_min)`` otherwise (pushing along with it).

    The floor ``alpha_min`` holds only while the operator's push goes along with the robot's;
    against it, alpha falls to 0 in ``ceil(alpha / step_yield)`` steps, so the robot never
    fights a person, and it regains authority only as they let go.
    """
    if opposed:
        return max(alpha - step_yield, 0.0)
    if human_norm < input_threshold:
        return min(alpha + step_up, alpha_max)
    return max(alpha - step_down, alpha_min)
