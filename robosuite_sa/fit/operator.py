"""The simulated operator's parameters fitted to a participant's episodes.

:class:`~robosuite_sa.operators.SimulatedOperator` is a chain whose parts leave separate traces
in the recorded streams; each parameter is fitted from the part that shows it, by maximum
likelihood where the model gives one and by a moment of the data where it gives a closed form.
Which data identify what:

==========================  =====================================  ==============================
parameter                   from                                   method
==========================  =====================================  ==============================
smoothing_s                 pushes, any mode                       thumb inverted through the
                                                                   pad; lag whose implied push
                                                                   is most often constant
effort                      pushes, any mode                       that constant push, minus the
                                                                   deadzone compensation
rationality                 pushes, any mode                       successive push directions:
                                                                   ``E[v_t . v_t+1] = A(kappa)^2``
reaction_delay_s            interface modes (letting go)           maximum likelihood, jointly:
release_threshold                                                  let go iff the belief shown
take_over_distance                                                 ``d`` steps ago puts one's
                                                                   goal first with at least the
                                                                   threshold, beyond the
                                                                   take-over distance, the arm
                                                                   not stalled short of it
                                                                   (with two lapse rates)
intervene_margin            interface modes (strong pushes)        maximum likelihood: push past
                                                                   the steady push iff another
                                                                   goal led by the margin
intervene_gain              interface modes (strong pushes)        the implied push of unsaturated
                                                                   strong steps over the steady
motion_trust, motion_margin learning (letting go)                  maximum likelihood of the
motion_window_s                                                    motion rule over a grid of
motion_attribution                                                 windows and attributions
deadzone_compensation       not separately identifiable            pinned at its median 0.8
                                                                   (only effort + 0.1 x it is)
slow_radius                 not identified                         the waypoint a push slows for
                                                                   is not observed: left to the
                                                                   distribution (with its
                                                                   stability floor)
==========================  =====================================  ==============================

The pad's chain, inverted (:mod:`robosuite_sa.devices.sticks`): the stick reads
``y = scaled_deadzone(saturate(x), dz)`` of the thumb ``x``, so ``|x| = dz + |y| (1 - dz)``
wherever ``0 < |y| < 1`` (at ``|y| = 1`` the gate hides it); the thumb lags the intended push
``x_t = x_{t-1} + lambda (raw_t - x_{t-1})``, ``lambda = 1 - exp(-dt / smoothing_s)``, so
``raw_t = (x_t - (1 - lambda) x_{t-1}) / lambda``. Travelling, the operator pushes
``|raw| = effort + compensation dz`` exactly (the direction varies, the size does not): at the
true ``lambda`` many implied pushes share one size, which is how ``lambda`` is found. A
participant with no steady push (a person need not have one) gets the best lag there is and a
note of how concentrated the push sizes were (``steady_share``).

These are the simulated operator's own rules: on people they give the operator model closest
to the data, not a claim that people follow these rules.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy import optimize

from robosuite_sa.assist.config import INTERFACE_MODES
from robosuite_sa.devices.sticks import DEFAULT_DEADZONE, PANDA_SPEED
from robosuite_sa.fit.data import EpisodeData
from robosuite_sa.fit.participants import FittedParticipant
from robosuite_sa.fit.push_law import RIM_SHARE, fit_rim_pushes, rim_share
from robosuite_sa.operators.participant_model import MIN_ROBOT_SPEED, OperatorParams
from robosuite_sa.operators.simulated import SAFE_HEIGHT, SAFE_XY_HIGH, SAFE_XY_LOW

__all__ = ["OperatorFit", "clip_to_range", "fit_operator", "fit_operators"]

FloatArray = NDArray[np.float64]

#: The deadzone compensation the effort is fitted under (ParticipantDistribution's median).
COMPENSATION = 0.8
#: Delays tried (control steps): 0 to 1 s at 20 Hz, OperatorParams' range.
MAX_DELAY = 20
#: Steps within this many control steps after the gripper button changed are left out of the
#: decision fits: the operator holds still to grasp or let go of an item (0.75 s at 20 Hz).
SETTLE_STEPS = 15
#: Steps of a steady push within this relative width of one another count as one size.
STEADY_WIDTH = 0.004
_SATURATED = 0.999
#: Fewer events than this (strong pushes) leave a decision parameter unfitted.
MIN_EVENTS = 5
#: The window (control steps) of the stall test before motion_window_s is fitted: 0.35 s, the
#: middle of its distribution; the release fit is repeated with the fitted window.
STALL_WINDOW = 7


@dataclass
class OperatorFit:
    """One participant's fitted operator parameters.

    Attributes:
        participant: who.
        fitted: the fields fitted.
        notes: per field, how it was fitted or why not.
        details: diagnostics (lapse rates, how many events each fit rests on, ...).
        episodes, steps: what the fit rests on.
    """

    participant: str
    fitted: dict[str, float] = field(default_factory=dict)
    notes: dict[str, str] = field(default_factory=dict)
    details: dict[str, Any] = field(default_factory=dict)
    episodes: int = 0
    steps: int = 0

    def participant_entry(self) -> FittedParticipant:
        """The ``participants.json`` entry (values clipped into OperatorParams' ranges)."""
        clipped = {}
        for name, value in self.fitted.items():
            clipped[name] = clip_to_range(name, value)
        notes = dict(self.notes)
        for name in OperatorParams.__dataclass_fields__:
            if name not in clipped and name not in notes:
                notes[name] = "not fitted: left to ParticipantDistribution"
        return FittedParticipant(
            self.participant,
            clipped,
            notes,
            {"episodes": self.episodes, "steps": self.steps},
        )


_RANGES = {
    "rationality": (0.5, 1000.0),
    "reaction_delay_s": (0.0, 1.0),
    "effort": (0.2, 1.0),
    "deadzone_compensation": (0.0, 1.0),
    "smoothing_s": (0.0, 1.0),
    "release_threshold": (0.0, 1.0),
    "intervene_margin": (0.0, 1.0),
    "intervene_gain": (1.0, 5.0),
    "take_over_distance": (0.0, 0.5),
    "motion_trust": (-1.0, 1.0),
    "motion_margin": (0.0, 2.0),
    "motion_window_s": (0.05, 2.0),
    "motion_attribution": (0.0, 1.0),
    "fine_effort": (0.1, 1.0),
    "pause_rate": (0.0, 5.0),
    "pause_s": (0.05, 10.0),
}


def clip_to_range(name: str, value: float) -> float:
    """``value`` clipped into the range OperatorParams allows the field ``name``."""
    lo, hi = _RANGES.get(name, (-math.inf, math.inf))
    return float(min(max(value, lo), hi))


# ------------------------------------------------------------------------------ the thumb


def thumb_from_stick(
    stick: FloatArray, deadzone: float = DEFAULT_DEADZONE
) -> tuple[FloatArray, NDArray[np.bool_]]:
    """The thumb ``x`` behind each translation stick reading, and where it is known.

    ``|x| = dz + |y| (1 - dz)`` for ``0 < |y| < 1``; zero where ``|y| = 0`` (then unknown
    unless the stick was released), unknown where the gate saturated.
    """
    y = np.asarray(stick, dtype=np.float64)
    n = np.linalg.norm(y, axis=1)
    known = (n > 0.0) & (n < _SATURATED)
    x = np.zeros_like(y)
    scale = np.where(known, (deadzone + n * (1.0 - deadzone)) / np.maximum(n, 1e-12), 0.0)
    x[known] = y[known] * scale[known, None]
    return x, known


@dataclass
class _Pairs:
    """Consecutive steps whose thumbs are both known: ``x_prev``, ``x_now`` and step ids."""

    prev: FloatArray
    now: FloatArray
    episode: NDArray[np.int64]
    step: NDArray[np.int64]


def _pairs(episodes: Sequence[EpisodeData]) -> _Pairs:
    prev, now, ep_ids, steps = [], [], [], []
    for i, e in enumerate(episodes):
        x, known = thumb_from_stick(e.human[:, :3])
        ok = known[1:] & known[:-1]
        prev.append(x[:-1][ok])
        now.append(x[1:][ok])
        ep_ids.append(np.full(int(ok.sum()), i))
        steps.append(np.flatnonzero(ok) + 1)
    return _Pairs(
        np.concatenate(prev) if prev else np.zeros((0, 3)),
        np.concatenate(now) if now else np.zeros((0, 3)),
        np.concatenate(ep_ids).astype(np.int64) if ep_ids else np.zeros(0, np.int64),
        np.concatenate(steps).astype(np.int64) if steps else np.zeros(0, np.int64),
    )


def _raw(pairs: _Pairs, lam: float) -> FloatArray:
    return (pairs.now - (1.0 - lam) * pairs.prev) / lam


def _steady(sizes: FloatArray) -> tuple[float, float]:
    """The most common push size (within :data:`STEADY_WIDTH`, relative) and its share."""
    if sizes.size == 0:
        return math.nan, 0.0
    s = np.sort(sizes[np.isfinite(sizes) & (sizes > 0.05)])
    if s.size == 0:
        return math.nan, 0.0
    hi = np.searchsorted(s, s * (1.0 + STEADY_WIDTH), side="right")
    counts = hi - np.arange(s.size)
    i = int(np.argmax(counts))
    return float(np.median(s[i : hi[i]])), float(counts[i] / sizes.size)


def fit_thumb(episodes: Sequence[EpisodeData]) -> dict[str, float]:
    """``lambda`` (and ``smoothing_s``), the steady push ``c0``, and the share of steps at it."""
    pairs = _pairs(episodes)
    if len(pairs.now) < 20:
        return {"pairs": float(len(pairs.now))}
    grid = np.linspace(0.02, 1.0, 491)
    shares = np.array([_steady(np.linalg.norm(_raw(pairs, lam), axis=1))[1] for lam in grid])
    lam = float(grid[int(np.argmax(shares))])
    fine = np.linspace(max(lam - 0.004, 0.005), min(lam + 0.004, 1.0), 41)
    shares_fine = [_steady(np.linalg.norm(_raw(pairs, x), axis=1))[1] for x in fine]
    lam = float(fine[int(np.argmax(shares_fine))])
    c0, share = _steady(np.linalg.norm(_raw(pairs, lam), axis=1))
    dt = 1.0 / float(episodes[0].control_freq)
    smoothing = 0.0 if lam >= 1.0 else -dt / math.log(1.0 - lam)
    return {
        "lambda": lam,
        "smoothing_s": smoothing,
        "steady_push": c0,
        "steady_share": share,
        "pairs": float(len(pairs.now)),
    }


def mean_resultant_length(kappa: float) -> float:
    """``A(kappa) = coth(kappa) - 1/kappa``: the mean cosine of a 3-D von Mises-Fisher draw
    with its mean direction (:func:`~robosuite_sa.operators.participant_model.sample_direction`)."""
    if kappa < 1e-6:
        return kappa / 3.0
    return 1.0 / math.tanh(kappa) - 1.0 / kappa


def fit_rationality(episodes: Sequence[EpisodeData], lam: float, c0: float) -> dict[str, float]:
    """``kappa`` from successive steady pushes: two draws about (nearly) one mean direction
    have ``E[v_t . v_t+1] = A(kappa)^2``; solved for ``kappa`` (``brentq``)."""
    pairs = _pairs(episodes)
    raw = _raw(pairs, lam)
    size = np.linalg.norm(raw, axis=1)
    steady = np.abs(size - c0) <= STEADY_WIDTH * c0
    v = raw / np.maximum(size, 1e-12)[:, None]
    same = (pairs.episode[1:] == pairs.episode[:-1]) & (pairs.step[1:] == pairs.step[:-1] + 1)
    both = same & steady[1:] & steady[:-1]
    dots = np.einsum("ij,ij->i", v[1:][both], v[:-1][both])
    if dots.size < 10:
        return {"pairs": float(dots.size)}
    m = float(np.clip(dots.mean(), 1e-6, 1.0 - 1e-9))
    kappa = optimize.brentq(lambda k: mean_resultant_length(k) ** 2 - m, 1e-4, 1e5)
    return {"kappa": float(kappa), "mean_dot": m, "pairs": float(dots.size)}


# ------------------------------------------------------------------------------ decisions


@dataclass
class _Lagged:
    """What the operator saw ``d`` steps before each step (all episodes concatenated)."""

    belief: FloatArray  # shown belief in own goal (NaN: not shown / nothing seen yet)
    top: NDArray[np.bool_]
    lead: FloatArray
    distance: FloatArray  # to the own goal (the item or place), m
    low_near: NDArray[np.bool_]
    released: NDArray[np.bool_]  # the translation stick read exactly zero
    strong: NDArray[np.bool_]
    onset: NDArray[np.bool_]  # the step before was not strong (a strong push may start here)
    settling: NDArray[np.bool_]  # the gripper button changed within SETTLE_STEPS, or not at work
    stalled: NDArray[np.bool_]  # the arm, as seen, made no headway toward one's goal


def _min_speed(e: EpisodeData) -> float:
    """The operator model's MIN_ROBOT_SPEED (m/s, on the simulation's Panda), on this
    episode's arm: the same share (8 %) of its speed under a full push (a real arm of 0.031 m/s
    per unit of stick makes headway at 0.0025 m/s)."""
    return MIN_ROBOT_SPEED * float(e.config["k"]) * float(e.control_freq) / PANDA_SPEED


def _low_near(eef: FloatArray, goal: FloatArray) -> NDArray[np.bool_]:
    """The operator model's rule: near an item sideways but below a safe approach height."""
    xy = np.linalg.norm(eef[:, :2] - goal[:, :2], axis=1)
    return (SAFE_XY_LOW < xy) & (xy < SAFE_XY_HIGH) & (eef[:, 2] < goal[:, 2] + SAFE_HEIGHT)


def _stalled(e: EpisodeData, goal: FloatArray, d: int, w: int) -> NDArray[np.bool_]:
    """Per step, the operator model's stall test
    (:func:`~robosuite_sa.operators.participant_model.stalled`) on what it saw ``d`` steps ago: the
    arm's velocity over the ``w`` steps before that, toward one's own goal, below MIN_ROBOT_SPEED
    (False until a whole window of the phase was seen)."""
    n = e.steps
    t = np.arange(n)
    seen, past = t - d, t - d - w
    ok = (past >= 0) & (t > d + w)
    s, p = np.where(ok, seen, 0), np.where(ok, past, 0)
    ok &= e.phase[s] == e.phase[p]
    velocity = (e.eef[s] - e.eef[p]) * float(e.control_freq) / w
    to_goal = goal[s] - e.eef[s]
    dist = np.linalg.norm(to_goal, axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        toward = np.einsum("ij,ij->i", velocity, to_goal) / dist
    return ok & (dist >= 1e-9) & (toward < _min_speed(e))


def _lagged(episodes: Sequence[EpisodeData], d: int, steady: float, window: int = 7) -> _Lagged:
    parts: dict[str, list[Any]] = {k: [] for k in _Lagged.__dataclass_fields__}
    for e in episodes:
        own, top, lead = e.shown_own()
        goal = e.own_goals()
        dist = np.linalg.norm(goal - e.eef, axis=1)
        low = _low_near(e.eef, goal) & (e.phase == "reach_item")
        n = e.steps
        idx = np.arange(n) - d
        seen = idx >= 0
        j = np.where(seen, idx, 0)
        stick = np.linalg.norm(e.human[:, :3], axis=1)
        x, known = thumb_from_stick(e.human[:, :3])
        size = np.linalg.norm(x, axis=1)
        parts["belief"].append(np.where(seen, own[j], np.nan))
        parts["top"].append(seen & top[j])
        parts["lead"].append(np.where(seen, lead[j], np.nan))
        parts["distance"].append(np.where(seen, dist[j], np.inf))
        parts["low_near"].append(seen & low[j])
        strong = (stick >= _SATURATED) | (known & (size > steady * 1.02))
        parts["released"].append(stick == 0.0)
        parts["strong"].append(strong)
        parts["onset"].append(np.concatenate([[True], ~strong[:-1]]))
        parts["settling"].append(_settling(e.gripper) | ~e.active_steps())
        parts["stalled"].append(_stalled(e, goal, d, window))
    return _Lagged(**{k: np.concatenate(v) for k, v in parts.items()})


def _settling(gripper: FloatArray) -> NDArray[np.bool_]:
    """Steps within :data:`SETTLE_STEPS` after the gripper command changed."""
    changed = np.flatnonzero(np.diff(np.sign(gripper)) != 0) + 1
    out = np.zeros(len(gripper), dtype=bool)
    for t in changed:
        out[t : t + SETTLE_STEPS] = True
    return out


def _bernoulli_ll(hit: FloatArray, miss: FloatArray) -> FloatArray:
    """Maximised log-likelihood of ``hit`` successes and ``miss`` failures (per cell)."""
    n = hit + miss
    with np.errstate(divide="ignore", invalid="ignore"):
        p = np.where(n > 0, hit / np.maximum(n, 1), 0.5)
        ll = np.where(hit > 0, hit * np.log(np.maximum(p, 1e-300)), 0.0)
        ll += np.where(miss > 0, miss * np.log(np.maximum(1.0 - p, 1e-300)), 0.0)
    return ll


_THRESHOLDS = np.linspace(0.0, 1.0, 401)
_TAKE_OVER = np.linspace(0.0, 0.2, 81)


def _threshold_ll(
    score: FloatArray,
    eligible: NDArray[np.bool_],
    event: NDArray[np.bool_],
    grid: FloatArray,
    left_out: NDArray[np.bool_] | None = None,
) -> tuple[FloatArray, FloatArray]:
    """Log-likelihood (per ``grid`` threshold) of "event iff eligible and score >= threshold",
    with a lapse rate on each side, and the predicted-event counts; ``left_out`` steps are not
    scored."""
    if left_out is not None:
        keep = ~left_out
        score, eligible, event = score[keep], eligible[keep], event[keep]
    ok = eligible & np.isfinite(score)
    bins = np.clip(np.searchsorted(grid, score[ok], side="right") - 1, 0, len(grid) - 1)
    hits = np.bincount(bins, weights=event[ok].astype(float), minlength=len(grid))
    alls = np.bincount(bins, minlength=len(grid)).astype(float)
    pred_hit = np.cumsum(hits[::-1])[::-1]  # steps predicted "event" at each threshold
    pred_all = np.cumsum(alls[::-1])[::-1]
    total_hit = float(event.sum())
    total = float(len(event))
    ll = _bernoulli_ll(pred_hit, pred_all - pred_hit)
    ll += _bernoulli_ll(total_hit - pred_hit, (total - pred_all) - (total_hit - pred_hit))
    return ll, pred_all


def _plateau(values: FloatArray, grid: FloatArray) -> float:
    """The middle of the grid points within 1e-9 of the maximum (a flat-topped likelihood)."""
    best = np.flatnonzero(values >= values.max() - 1e-9)
    run = best[best == best[0] + np.arange(best.size)]  # the first contiguous run
    return float(grid[run].mean())


def fit_release(
    episodes: Sequence[EpisodeData], steady: float, window: int = STALL_WINDOW
) -> dict[str, float]:
    """Delay, release threshold and take-over distance by maximum likelihood (module
    docstring), on the interface modes' episodes; steps where the arm, as seen, had stalled
    short of one's goal over ``window`` steps are not eligible (the operator pushes then)."""
    best: tuple[float, int, int, int] | None = None
    table = {}
    for d in range(MAX_DELAY + 1):
        lag = _lagged(episodes, d, steady, window)
        base = lag.top & ~lag.low_near & ~lag.stalled
        for j, tod in enumerate(_TAKE_OVER):
            ll, _ = _threshold_ll(
                lag.belief, base & (lag.distance > tod), lag.released, _THRESHOLDS, lag.settling
            )
            k = int(np.argmax(ll))
            table[(d, j)] = ll
            if best is None or ll[k] > best[0] + 1e-9:
                best = (float(ll[k]), d, j, k)
    assert best is not None
    _, d, j, _ = best
    ll = table[(d, j)]
    thr = _plateau(ll, _THRESHOLDS)
    lj = np.array([table[(d, jj)].max() for jj in range(len(_TAKE_OVER))])
    tod = _plateau(lj, _TAKE_OVER)
    by_delay = np.array(
        [max(table[(dd, jj)].max() for jj in range(len(_TAKE_OVER))) for dd in range(MAX_DELAY + 1)]
    )
    dt = 1.0 / float(episodes[0].control_freq)
    lag = _lagged(episodes, d, steady, window)
    predicted = lag.top & ~lag.low_near & ~lag.stalled & (lag.distance > tod) & (lag.belief >= thr)
    return {
        "delay_steps": float(d),
        "stall_window_steps": float(window),
        "reaction_delay_s": d * dt,
        "release_threshold": thr,
        "take_over_distance": tod,
        "log_likelihood": float(best[0]),
        "next_best_delay_gap": float(best[0] - np.max(np.delete(by_delay, d))),
        "releases": float(lag.released.sum()),
        "lapse_push_when_release": float(
            (predicted & ~lag.released).sum() / max(predicted.sum(), 1)
        ),
        "lapse_release_when_push": float(
            (~predicted & lag.released).sum() / max((~predicted).sum(), 1)
        ),
    }


def fit_intervene(
    episodes: Sequence[EpisodeData], d: int, tod: float, steady: float, effort: float, lam: float
) -> dict[str, float]:
    """The margin by maximum likelihood (a strong push starts iff another goal led by it ``d``
    steps ago), and the gain from the implied pushes of unsaturated strong steps."""
    lag = _lagged(episodes, d, steady)
    push = ~lag.released
    eligible = push & ~lag.top & ~lag.low_near & (lag.distance > tod)
    # only where a strong push could start: the thumb keeps a strong push a while after the
    # decision ends, which would read as pushing hard below the margin
    left_out = lag.settling | ~lag.onset | ~push
    ll, _ = _threshold_ll(lag.lead, eligible, lag.strong, _THRESHOLDS, left_out)
    margin = _plateau(ll, _THRESHOLDS)
    out = {"intervene_margin": margin, "strong_steps": float((lag.strong & push).sum())}
    raw = np.linalg.norm(_raw(_pairs(episodes), lam), axis=1)
    above = raw[raw > steady * 1.1]
    if above.size >= 5:
        size, share = _steady(above)
        gain = (size - COMPENSATION * DEFAULT_DEADZONE) / max(effort, 1e-6)
        out.update({"intervene_gain": gain, "gain_steps": float(above.size), "gain_share": share})
    else:
        out["gain_steps"] = float(above.size)
    return out


def fit_motion(episodes: Sequence[EpisodeData], d: int, tod: float) -> dict[str, float]:
    """``motion_trust``, ``motion_margin``, window and attribution by maximum likelihood of
    the operator model's motion rule, on the ``learning`` episodes (module docstring)."""
    trust_grid = np.linspace(-1.0, 1.0, 401)
    margin_grid = np.linspace(0.0, 2.0, 401)
    best: dict[str, float] | None = None
    for w in range(1, 21):
        for attribution in np.linspace(0.0, 1.0, 11):
            cos_own, lead, eligible, released = _motion_features(episodes, d, w, attribution, tod)
            ll = _ll_2d(cos_own, lead, eligible, released, trust_grid, margin_grid)
            i, j = np.unravel_index(int(np.argmax(ll)), ll.shape)
            if best is None or ll[i, j] > best["log_likelihood"] + 1e-9:
                best = {
                    "log_likelihood": float(ll[i, j]),
                    "motion_trust": float(trust_grid[i]),
                    "motion_margin": float(margin_grid[j]),
                    "motion_window_s": w / float(episodes[0].control_freq),
                    "motion_attribution": float(attribution),
                    "releases": float(released.sum()),
                }
    assert best is not None
    return best


def _motion_features(
    episodes: Sequence[EpisodeData], d: int, w: int, attribution: float, tod: float
) -> tuple[FloatArray, FloatArray, NDArray[np.bool_], NDArray[np.bool_]]:
    cos_all, lead_all, elig_all, rel_all = [], [], [], []
    for e in episodes:
        n = e.steps
        dt = 1.0 / e.control_freq
        goal = e.own_goals()
        t = np.arange(n)
        seen, past = t - d, t - d - w
        ok = past >= 0
        s, p = np.where(ok, seen, 0), np.where(ok, past, 0)
        ok &= e.phase[s] == e.phase[p]
        pushes = np.cumsum(np.vstack([np.zeros(3), e.human_world]), axis=0)
        own_push = (pushes[s] - pushes[p]) / w  # mean stick over steps [past, seen)
        speed_per_unit = float(e.config["k"]) / dt  # the episode's arm: 0.256 m/s sim's Panda
        velocity = (e.eef[s] - e.eef[p]) / (w * dt) - attribution * speed_per_unit * own_push
        speed = np.linalg.norm(velocity, axis=1)
        to_goals = e.goals[s] - e.eef[s][:, None, :]
        dist = np.linalg.norm(to_goals, axis=2)
        cos = np.einsum("tgi,ti->tg", to_goals, velocity) / np.maximum(dist * speed[:, None], 1e-9)
        own = e.own[s]
        rows = np.arange(n)
        cos_own = np.where(own >= 0, cos[rows, np.maximum(own, 0)], np.nan)
        others = np.where(np.isnan(cos), -np.inf, cos)
        others[rows, np.maximum(own, 0)] = -np.inf
        best_other = others.max(axis=1)
        lead = np.where(np.isfinite(best_other), cos_own - best_other, 2.0)
        near = np.linalg.norm(goal[s] - e.eef[s], axis=1) <= tod
        low = _low_near(e.eef[s], goal[s]) & (e.phase[s] == "reach_item")
        elig = ok & (speed >= _min_speed(e)) & ~near & ~low & (own >= 0)
        # holding still to grasp or let go, or not at work: not scored
        scored = ~_settling(e.gripper) & e.active_steps()
        cos_all.append(cos_own[scored])
        lead_all.append(lead[scored])
        elig_all.append(elig[scored])
        rel_all.append((np.linalg.norm(e.human[:, :3], axis=1) == 0.0)[scored])
    return (
        np.concatenate(cos_all),
        np.concatenate(lead_all),
        np.concatenate(elig_all),
        np.concatenate(rel_all),
    )


def _ll_2d(
    cos_own: FloatArray,
    lead: FloatArray,
    eligible: NDArray[np.bool_],
    event: NDArray[np.bool_],
    a_grid: FloatArray,
    b_grid: FloatArray,
) -> FloatArray:
    """Like :func:`_threshold_ll` with two thresholds (event iff both scores reach theirs)."""
    ok = eligible & np.isfinite(cos_own) & np.isfinite(lead)
    ia = np.clip(np.searchsorted(a_grid, cos_own[ok], side="right") - 1, 0, len(a_grid) - 1)
    ib = np.clip(np.searchsorted(b_grid, lead[ok], side="right") - 1, 0, len(b_grid) - 1)
    below = cos_own[ok] < a_grid[0]
    ia = ia[~below]
    ib = ib[~below]
    ev = event[ok][~below].astype(float)
    hits = np.zeros((len(a_grid), len(b_grid)))
    alls = np.zeros_like(hits)
    np.add.at(hits, (ia, ib), ev)
    np.add.at(alls, (ia, ib), 1.0)
    pred_hit = hits[::-1, ::-1].cumsum(0).cumsum(1)[::-1, ::-1]
    pred_all = alls[::-1, ::-1].cumsum(0).cumsum(1)[::-1, ::-1]
    total_hit, total = float(event.sum()), float(len(event))
    ll = _bernoulli_ll(pred_hit, pred_all - pred_hit)
    ll += _bernoulli_ll(total_hit - pred_hit, (total - pred_all) - (total_hit - pred_hit))
    return ll


# ------------------------------------------------------------------------------ together


def fit_operator(
    participant: str, episodes: Sequence[EpisodeData], logs: Sequence[Any] = ()
) -> OperatorFit:
    """Every identifiable parameter of one participant (module docstring); ``logs`` are the
    participant's robot logs at their own rate, if any (the thumb's rise at the rim)."""
    fit = OperatorFit(participant, episodes=len(episodes), steps=sum(e.steps for e in episodes))
    if rim_share(episodes) >= RIM_SHARE:  # the thumb is past the gate: no steady push to see
        return _rim_fit(fit, episodes, logs)
    thumb = fit_thumb(episodes)
    fit.details["thumb"] = thumb
    if "lambda" not in thumb or not np.isfinite(thumb.get("steady_push", math.nan)):
        return _rim_fit(fit, episodes, logs)
    lam, c0 = thumb["lambda"], thumb["steady_push"]
    fit.fitted["smoothing_s"] = thumb["smoothing_s"]
    fit.notes["smoothing_s"] = (
        f"thumb lag {lam:.3f} per step: {100 * thumb['steady_share']:.0f} % of "
        f"{thumb['pairs']:.0f} implied pushes share one size"
    )
    effort = c0 - COMPENSATION * DEFAULT_DEADZONE
    fit.fitted["effort"] = effort
    fit.fitted["deadzone_compensation"] = COMPENSATION
    fit.notes["effort"] = f"steady push {c0:.3f} = effort + 0.1 x compensation"
    fit.notes["deadzone_compensation"] = (
        "pinned at 0.8 (ParticipantDistribution's median): only effort + 0.1 x it is seen"
    )
    kappa = fit_rationality(episodes, lam, c0)
    fit.details["rationality"] = kappa
    if "kappa" in kappa:
        fit.fitted["rationality"] = kappa["kappa"]
        fit.notes["rationality"] = (
            f"mean cosine {kappa['mean_dot']:.4f} of {kappa['pairs']:.0f} successive steady pushes"
        )
    else:
        fit.notes["rationality"] = "not fitted: too few successive steady pushes"
    return _decisions(fit, episodes, steady=c0, effort=effort, lam=lam)


def _rim_fit(fit: OperatorFit, episodes: Sequence[EpisodeData], logs: Sequence[Any]) -> OperatorFit:
    """The thumb hidden past the gate: the push law of rim pushes (:mod:`.push_law`), or
    nothing of the thumb where the pushes are neither steady nor at the rim."""
    law = fit_rim_pushes(episodes, logs)
    fit.details["push_law"] = law
    if "effort" not in law:
        for name in ("smoothing_s", "effort", "rationality"):
            fit.notes[name] = "not fitted: too few consecutive pushes with a known thumb"
        return _decisions(fit, episodes, steady=1.0, effort=math.nan, lam=1.0)
    rim = f"{100 * law['rim_share']:.0f} % of {law['pushes']:.0f} pushes at the rim"
    fit.fitted["effort"] = 1.0
    fit.notes["effort"] = f"{rim}: the thumb pushes past the gate (effort + 0.08 >= 1)"
    near, dot = law.get("near_pushes", 0.0), law.get("mean_dot", math.nan)
    for name, why in (
        ("fine_effort", f"median push within 0.15 m of one's goal ({near:.0f} pushes)"),
        ("rationality", f"mean cosine {dot:.4f} of successive rim pushes"),
        ("smoothing_s", f"median rise to the rim {1000 * law.get('rise_s', math.nan):.0f} ms"),
    ):
        if name in law:
            fit.fitted[name] = law[name]
            fit.notes[name] = why
        else:
            fit.notes[name] = f"not fitted: too few pushes to show it ({rim})"
    fit.notes["deadzone_compensation"] = "not identified past the gate: drawn"
    for name in ("intervene_margin", "intervene_gain"):
        fit.notes[name] = "not identifiable: every push is at the rim, none can be harder"
    return _decisions(fit, episodes, steady=1.0, effort=math.nan, lam=1.0)


def _nearest_push(episodes: Sequence[EpisodeData]) -> float:
    """The smallest distance to one's goal at which any step pushed (inf without pushes)."""
    out = math.inf
    for e in episodes:
        known = e.own >= 0
        pushing = known & (np.abs(e.human[:, :3]).max(axis=1) > 0.0)
        if pushing.any():
            distance = np.linalg.norm(e.own_goals() - e.eef, axis=1)
            out = min(out, float(distance[pushing].min()))
    return out


def _no_take_over(fit: OperatorFit, episodes: Sequence[EpisodeData]) -> float:
    """The fitted take-over distance, 0 where no step pushed closer to one's goal than it (the
    likelihood is flat below the nearest push, and its plateau's middle would be a distance at
    which no one took over: the robot finished every reach)."""
    nearest = _nearest_push(episodes)
    if nearest > fit.fitted["take_over_distance"]:
        fit.fitted["take_over_distance"] = 0.0
        fit.notes["take_over_distance"] = (
            f"no push closer than {nearest:.3f} m to one's goal: the robot finished every "
            "reach (0: no take-over)"
        )
    return float(fit.fitted["take_over_distance"])


def _decisions(
    fit: OperatorFit, episodes: Sequence[EpisodeData], *, steady: float, effort: float, lam: float
) -> OperatorFit:
    episodes = [e for e in episodes if (e.own >= 0).any()]  # the decisions need one's goal
    shown = [e for e in episodes if e.mode in INTERFACE_MODES]
    d, tod = None, None
    if shown and any((np.linalg.norm(e.human[:, :3], axis=1) == 0).any() for e in shown):
        rel = fit_release(shown, steady)
        fit.details["release"] = rel
        d, tod = int(rel["delay_steps"]), rel["take_over_distance"]
        for name in ("reaction_delay_s", "release_threshold", "take_over_distance"):
            fit.fitted[name] = rel[name]
        fit.notes["reaction_delay_s"] = (
            f"{d} steps: the lag between the belief shown and letting go (log-likelihood "
            f"{rel['next_best_delay_gap']:.1f} above the next delay)"
        )
        fit.notes["release_threshold"] = f"from {rel['releases']:.0f} steps let go, interface shown"
        fit.notes["take_over_distance"] = "where letting go stops near one's goal"
        tod = _no_take_over(fit, episodes)
        if np.isfinite(effort):
            inter = fit_intervene(shown, d, tod, steady, effort, lam)
            fit.details["intervene"] = inter
            if inter["strong_steps"] >= MIN_EVENTS:
                fit.fitted["intervene_margin"] = inter["intervene_margin"]
                fit.notes["intervene_margin"] = (
                    f"from {inter['strong_steps']:.0f} strong pushes (past the steady push)"
                )
            else:  # a flat likelihood: its middle would be a number the data never said
                fit.notes["intervene_margin"] = (
                    f"not fitted: {inter['strong_steps']:.0f} strong pushes (fewer than "
                    f"{MIN_EVENTS}) with the interface shown"
                )
            if "intervene_gain" in inter:
                fit.fitted["intervene_gain"] = inter["intervene_gain"]
                fit.notes["intervene_gain"] = (
                    f"from {inter['gain_steps']:.0f} unsaturated strong pushes"
                )
            else:
                fit.notes["intervene_gain"] = (
                    "not fitted: strong pushes saturate the stick (fewer than 5 unsaturated)"
                )
    else:
        for name in (
            "reaction_delay_s",
            "release_threshold",
            "take_over_distance",
            "intervene_margin",
            "intervene_gain",
        ):
            fit.notes[name] = "not fitted: no episode with the interface shown and let go"
    learning = [e for e in episodes if e.mode == "learning"]
    if (
        learning
        and d is not None
        and any((np.linalg.norm(e.human[:, :3], axis=1) == 0).any() for e in learning)
    ):
        motion = fit_motion(learning, d, float(tod))
        fit.details["motion"] = motion
        for name in ("motion_trust", "motion_margin", "motion_window_s", "motion_attribution"):
            fit.fitted[name] = motion[name]
            fit.notes[name] = f"from {motion['releases']:.0f} steps let go in learning"
        window = round(motion["motion_window_s"] * float(learning[0].control_freq))
        if window != STALL_WINDOW:  # the release fit again, with the fitted stall window
            rel = fit_release(shown, steady, window)
            fit.details["release"] = rel
            for name in ("reaction_delay_s", "release_threshold", "take_over_distance"):
                fit.fitted[name] = rel[name]
            _no_take_over(fit, episodes)
    else:
        for name in ("motion_trust", "motion_margin", "motion_window_s", "motion_attribution"):
            fit.notes[name] = (
                "not fitted: needs learning episodes with letting go, and the delay "
                "(from the interface modes)"
            )
    if d is not None:
        pauses = fit_pauses(shown, learning, fit.fitted, steady)
        fit.details["pauses"] = pauses
        if pauses["pauses"] >= MIN_EVENTS:
            fit.fitted["pause_rate"] = pauses["pause_rate"]
            fit.fitted["pause_s"] = pauses["pause_s"]
            fit.notes["pause_rate"] = fit.notes["pause_s"] = (
                f"{pauses['pauses']:.0f} let-go bouts the rules do not explain, in "
                f"{pauses['push_seconds']:.0f} s the rules say push"
            )
        else:
            fit.notes["pause_rate"] = fit.notes["pause_s"] = (
                f"not fitted: {pauses['pauses']:.0f} let-go bouts the rules do not explain "
                f"(fewer than {MIN_EVENTS})"
            )
    fit.notes["slow_radius"] = (
        "not identified (the waypoint a push slows for is not observed): drawn, with its "
        "stability floor under the fitted delay and lag"
    )
    return fit


def fit_pauses(
    shown: Sequence[EpisodeData],
    learning: Sequence[EpisodeData],
    fitted: dict[str, float],
    steady: float,
) -> dict[str, float]:
    """``pause_rate`` and ``pause_s``: the let-go bouts the fitted rules do not explain.

    Under the fitted rules (the interface's release rule where the belief was shown, the motion
    rule in learning, with the fitted delay, take-over distance and window), a bout of letting
    go that starts at a step where the rules say push is a pause: its rate is the bouts per
    second of such steps, its length the mean of theirs (the simulated operator's pauses are
    exponential, so the mean is the maximum-likelihood estimate). Steps settling a grasp, not at
    work, or within the take-over distance (where the operator steers itself) are not scored.
    """
    freq = float((shown or learning)[0].control_freq)
    d = round(fitted.get("reaction_delay_s", 0.25) * freq)
    tod = fitted.get("take_over_distance", 0.06)
    window = max(1, round(fitted.get("motion_window_s", STALL_WINDOW / freq) * freq))
    onsets, push_steps, lengths = 0, 0, []
    for e in [*shown, *learning]:
        lag = _lagged([e], d, steady, window)
        if e.mode in INTERFACE_MODES:
            rule = lag.top & ~lag.stalled & (lag.belief >= fitted.get("release_threshold", 2.0))
        else:
            rule = _motion_rule(e, d, window, tod, fitted)
        free = ~lag.settling & ~lag.low_near & (lag.distance > tod)
        say_push = free & ~rule
        released = lag.released
        push_steps += int((say_push & ~released).sum())
        start = np.flatnonzero(released & ~np.concatenate([[True], released[:-1]]) & say_push)
        for t in start:
            rest = np.flatnonzero(~released[t:])
            lengths.append(int(rest[0]) if rest.size else e.steps - int(t))
        onsets += int(start.size)
    seconds = push_steps / freq
    return {
        "pauses": float(onsets),
        "push_seconds": seconds,
        "pause_rate": float(min(onsets / seconds, 5.0)) if seconds > 0 else 0.0,
        "pause_s": float(np.clip(np.mean(lengths) / freq, 0.05, 10.0)) if lengths else 1.0,
    }


def _motion_rule(
    e: EpisodeData, d: int, window: int, tod: float, fitted: dict[str, float]
) -> NDArray[np.bool_]:
    """Per step (every step, not only the scored ones) where the fitted motion rule lets go."""
    if "motion_trust" not in fitted:
        return np.zeros(e.steps, dtype=bool)
    attribution = fitted.get("motion_attribution", 0.8)
    whole = EpisodeData(**{**e.__dict__, "active": None, "gripper": np.zeros(e.steps)})
    cos_own, lead, eligible, _ = _motion_features([whole], d, window, attribution, tod)
    with np.errstate(invalid="ignore"):
        return (
            eligible
            & (cos_own >= fitted["motion_trust"])
            & (lead >= fitted.get("motion_margin", 0.0))
        )


def fit_operators(episodes: Sequence[EpisodeData], logs: Sequence[Any] = ()) -> list[OperatorFit]:
    """:func:`fit_operator` for every participant, in order of appearance (``logs``: robot
    logs at their own rate, :attr:`~robosuite_sa.fit.data.ReadResult.logs`)."""
    by: dict[str, list[EpisodeData]] = {}
    for e in episodes:
        by.setdefault(e.participant, []).append(e)
    return [
        fit_operator(p, eps, [log for log in logs if log.participant == p]) for p, eps in by.items()
    ]
