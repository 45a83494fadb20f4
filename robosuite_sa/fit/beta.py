"""``beta`` by maximum likelihood, its profile-likelihood interval, and held-out comparison.

Per participant and mode, under each human model (:mod:`~robosuite_sa.fit.likelihood`), the
two parameters ``beta`` (rationality, 1/m) and ``V`` (the release atom's measure) maximise the
log-likelihood of the steps: ``V`` is profiled out exactly for each ``beta`` (the score in
``log V`` is monotone; ``scipy.optimize.brentq``), and the profile is maximised over
``log beta`` on a grid, then by Brent's method (``scipy.optimize.minimize_scalar``). The
interval is the profile likelihood's: every ``beta`` whose profile (``V`` re-maximised) lies within
``chi2_1(0.95) / 2 = 1.92`` nats of the maximum, its ends found with ``scipy.optimize.brentq``;
an end that reaches the search range's bound is reported as open (inf or 0).

The two human models are compared on episodes they were not fitted on: each episode is held
out in turn, both models are fitted on the participant's other episodes of that mode, and the
held-out episode's log-likelihood per step is recorded (:func:`held_out`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import optimize, special, stats

from robosuite_sa.assist import model
from robosuite_sa.fit.likelihood import StepTable, ball_volume, log_likelihood_steps

__all__ = ["BETA_RANGE", "BetaFit", "HeldOut", "fit_beta", "held_out", "profile_interval"]

#: Where ``beta`` is searched (1/m): ``beta U`` from about 0.001 to 130 at Panda's k.
BETA_RANGE = (0.1, 1.0e4)
#: Where ``log(V / ball volume)`` is searched: release probabilities from ~1e-11 to 1 - 1e-11.
LOG_VOLUME_RANGE = (-25.0, 25.0)
_CHI2_HALF = float(stats.chi2.ppf(0.95, 1)) / 2.0


@dataclass(frozen=True)
class BetaFit:
    """The maximum-likelihood fit of one human model to some steps.

    Attributes:
        human_model: ``effort`` or ``belief``.
        beta: the MLE of ``beta`` (1/m).
        beta_low, beta_high: the 95 % profile-likelihood interval (0 or inf: open).
        log_volume: the MLE of ``log V`` (V in m^3).
        release_probability: ``V / (V + Z)`` at the median step (for reading ``V``).
        log_likelihood: the maximum (nats).
        steps, releases, episodes: what it rests on.
    """

    human_model: str
    beta: float
    beta_low: float
    beta_high: float
    log_volume: float
    release_probability: float
    log_likelihood: float
    steps: int
    releases: int
    episodes: int


def _profile_at(table: StepTable, human_model: str, log_beta: float) -> tuple[float, float]:
    """``(profile log-likelihood, its log V)`` at ``beta = exp(log_beta)``.

    For fixed ``beta`` the normalisers ``Z_t`` are fixed, and the log-likelihood's derivative in
    ``v = log V`` is ``n_release - sum_t V / (V + Z_t)``, decreasing in ``v``: its root (by
    ``brentq``) is the profile's ``V``, so each ``beta`` costs one normaliser evaluation (two
    for ``aligned``, whose pushes have a normaliser of their own).
    """
    beta = math.exp(log_beta)
    log_z, log_q = table.log_terms(human_model, beta)
    lo, hi = (math.log(ball_volume(table.radius)) + b for b in LOG_VOLUME_RANGE)
    releases = int(table.release.sum())

    def slope(v: float) -> float:
        return releases - float(special.expit(v - log_z).sum())

    if slope(lo) <= 0.0:
        v = lo
    elif slope(hi) >= 0.0:
        v = hi
    else:
        v = optimize.brentq(slope, lo, hi, xtol=1e-9)
    ll = np.where(table.release, v, log_q) - np.logaddexp(v, log_z)
    return float(ll.sum()), float(v)


def _maximise(table: StepTable, human_model: str) -> tuple[float, float, float]:
    """``(log beta, log V, max log-likelihood)``: a grid over ``log beta``, then Brent's method
    on the profile about the grid's best point."""
    lo, hi = (math.log(b) for b in BETA_RANGE)
    grid = np.linspace(lo, hi, 25)
    values = [_profile_at(table, human_model, x)[0] for x in grid]
    i = int(np.argmax(values))
    a, b = grid[max(i - 1, 0)], grid[min(i + 1, len(grid) - 1)]
    res = optimize.minimize_scalar(
        lambda x: -_profile_at(table, human_model, x)[0],
        bounds=(a, b),
        method="bounded",
        options={"xatol": 1e-5},
    )
    log_beta = float(res.x) if -res.fun >= values[i] else float(grid[i])
    best, v = _profile_at(table, human_model, log_beta)
    return log_beta, v, best


def _profile(table: StepTable, human_model: str, log_beta: float) -> float:
    """The profile log-likelihood at ``beta = exp(log_beta)``: ``V`` re-maximised."""
    return _profile_at(table, human_model, log_beta)[0]


def profile_interval(
    table: StepTable, human_model: str, log_beta: float, best: float
) -> tuple[float, float]:
    """The 95 % profile-likelihood interval of ``beta`` about its MLE ``exp(log_beta)``."""
    lo_b, hi_b = (math.log(b) for b in BETA_RANGE)

    def gap(x: float) -> float:
        return best - _profile(table, human_model, x) - _CHI2_HALF

    ends = []
    for bound in (lo_b, hi_b):
        if gap(bound) <= 0.0:
            ends.append(0.0 if bound == lo_b else math.inf)
            continue
        a, b = sorted((log_beta, bound))
        ends.append(math.exp(optimize.brentq(gap, a, b, xtol=1e-4)))
    return ends[0], ends[1]


def fit_beta(table: StepTable, human_model: str, *, interval: bool = True) -> BetaFit:
    """The maximum-likelihood ``beta`` and ``V`` of ``human_model`` on ``table``.

    Args:
        table: the steps (at least one push and, for a finite ``V``, one release).
        human_model: ``effort`` or ``belief``.
        interval: compute the profile-likelihood interval (the slower part).
    """
    log_beta, log_volume, best = _maximise(table, human_model)
    low, high = math.nan, math.nan
    if interval:
        low, high = profile_interval(table, human_model, log_beta, best)
    beta = math.exp(log_beta)
    w, _ = table.weights(human_model)
    middle = np.array([float(np.median(table.distance))])
    log_z = float(
        model.log_normalizer(middle, np.array([float(np.median(w))]), beta, table.radius)[0]
    )
    return BetaFit(
        human_model=human_model,
        beta=beta,
        beta_low=low,
        beta_high=high,
        log_volume=log_volume,
        release_probability=float(math.exp(log_volume - np.logaddexp(log_volume, log_z))),
        log_likelihood=best,
        steps=len(table),
        releases=int(table.release.sum()),
        episodes=len(np.unique(table.episode)),
    )


@dataclass(frozen=True)
class HeldOut:
    """One held-out episode's log-likelihood per step under each human model."""

    episode: int
    steps: int
    per_step: dict[str, float]

    @property
    def difference(self) -> float:
        """``belief`` minus ``effort`` (nats per step): > 0 where ``b(theta)|u|`` explains
        the episode better."""
        return self.per_step["belief"] - self.per_step["effort"]


def held_out(table: StepTable, models: tuple[str, ...] = ("effort", "belief")) -> list[HeldOut]:
    """Leave each episode out in turn: fit every model on the others, score the held-out one.

    Needs at least two episodes; returns one :class:`HeldOut` per episode.
    """
    episodes = np.unique(table.episode)
    out = []
    if len(episodes) < 2:
        return out
    for ep in episodes:
        test = table.episode == ep
        train = table.select(~test)
        held = table.select(test)
        per_step = {}
        for human_model in models:
            log_beta, log_volume, _ = _maximise(train, human_model)
            ll = log_likelihood_steps(held, human_model, math.exp(log_beta), log_volume)
            per_step[human_model] = float(ll.mean())
        out.append(HeldOut(int(ep), int(test.sum()), per_step))
    return out
