"""The push-size law of people who push at full deflection: the thumb's fit where it is hidden.

:func:`~robosuite_sa.fit.operator.fit_thumb` reads the thumb through the pad's deadzone and
finds the one push size a simulated operator travels at; it needs pushes inside the stick's
gate. The paper's participants push to the rim (93 % of their pushing samples at ``|stick| >=
0.95``): their thumb is past the gate, where the reading hides how far. What the rim does show,
:func:`fit_rim_pushes` reads:

- ``effort = 1``: most pushes (at least :data:`RIM_SHARE`) at the rim means the intended push is
  at least the gate's (with the deadzone compensation, ``effort + 0.08 >= 1``);
- ``fine_effort``: the median push size within :data:`NEAR_GOAL` of one's goal, the careful part
  of a reach, over the travelling one (1); from a robot log's own samples where given (people
  rarely push that close: the robot finishes the reach);
- ``rationality``: successive rim pushes' directions (their size is the gate's, their
  direction the thumb's), ``E[v_t . v_t+1] = A(kappa)^2`` as for steady pushes;
- ``smoothing_s``: where the log's own samples are given (a robot log at 200 Hz), from the
  rise of a push: the simulated thumb ``x = raw (1 - e^{-t / tau})``, ``raw = 1.08``, reads
  from ``|x| > 0.1`` and reaches the rim (0.95 after the deadzone) at ``|x| = 0.955``, so the
  first reading to the rim takes ``2.06 tau`` (``tau`` = the median rise / 2.06). A 20 Hz
  control step is too coarse to see a rise of tens of milliseconds.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from scipy import optimize

from robosuite_sa.fit.data import EpisodeData

__all__ = ["NEAR_GOAL", "RIM", "RIM_SHARE", "fit_rim_pushes", "rim_share"]

RIM = 0.95
"""A push at least this is at the stick's rim."""
RIM_SHARE = 0.5
"""At least this share of pushes at the rim: ``effort = 1``."""
NEAR_GOAL = 0.15
"""m: pushes this close to one's goal are the careful part of a reach."""
_MIN_PUSHES = 20
#: ``2.06 tau``: from the first reading off zero to the rim (module docstring).
_RISE_TAUS = -math.log(1.0 - 0.955 / 1.08) + math.log(1.0 - 0.1 / 1.08)


def _mean_resultant_length(kappa: float) -> float:
    return kappa / 3.0 if kappa < 1e-6 else 1.0 / math.tanh(kappa) - 1.0 / kappa


def rim_share(episodes: Sequence[EpisodeData]) -> float:
    """The share of pushing steps at the rim (NaN without pushes)."""
    sizes = [
        np.minimum(np.linalg.norm(e.human[:, :3], axis=1), 1.0)[
            np.abs(e.human[:, :3]).max(axis=1) > 0.0
        ]
        for e in episodes
    ]
    every = np.concatenate(sizes) if sizes else np.zeros(0)
    return float((every >= RIM).mean()) if every.size else math.nan


def fit_rim_pushes(episodes: Sequence[EpisodeData], logs: Sequence[Any] = ()) -> dict[str, float]:
    """The law of rim pushes (module docstring), over every push.

    Args:
        episodes: one participant's episodes (at the control rate).
        logs: the same participant's robot logs at their own rate
            (:class:`~robosuite_sa.fit.logs.LogEpisode`), for the thumb's rise.

    Returns:
        ``pushes``, ``rim_share`` always; ``effort`` (and what else the data show) when most
        pushes are at the rim.
    """
    sizes, dots, near = [], [], []
    for e in episodes:
        stick = e.human[:, :3]
        size = np.minimum(np.linalg.norm(stick, axis=1), 1.0)
        pushing = np.abs(stick).max(axis=1) > 0.0
        sizes.append(size[pushing])
        rim = pushing & (size >= RIM)
        v = e.human_world / np.maximum(np.linalg.norm(e.human_world, axis=1), 1e-12)[:, None]
        both = rim[1:] & rim[:-1]
        dots.append(np.einsum("ij,ij->i", v[1:][both], v[:-1][both]))
        own = e.own >= 0
        if own.any():
            close = own & (np.linalg.norm(e.own_goals() - e.eef, axis=1) < NEAR_GOAL)
            near.append(size[pushing & close])
    every = np.concatenate(sizes) if sizes else np.zeros(0)
    out: dict[str, float] = {"pushes": float(every.size)}
    out["rim_share"] = float((every >= RIM).mean()) if every.size else math.nan
    if every.size < _MIN_PUSHES or not out["rim_share"] >= RIM_SHARE:
        return out
    out["effort"] = 1.0
    if logs:  # at the log's own rate: people rarely push this close (the robot finishes)
        near = [_near_sizes(log) for log in logs]
    close = np.concatenate(near) if near else np.zeros(0)
    out["near_pushes"] = float(close.size)
    if close.size >= _MIN_PUSHES:
        out["fine_effort"] = float(np.clip(np.median(close), 0.1, 1.0))
    successive = np.concatenate(dots) if dots else np.zeros(0)
    out["direction_pairs"] = float(successive.size)
    if successive.size >= 10:
        m = float(np.clip(successive.mean(), 1e-6, 1.0 - 1e-9))
        out["mean_dot"] = m
        kappa = optimize.brentq(lambda k: _mean_resultant_length(k) ** 2 - m, 1e-4, 1e5)
        out["rationality"] = float(min(kappa, 1000.0))
    rises = [r for log in logs for r in _rises(log)]
    out["rises"] = float(len(rises))
    if len(rises) >= 5:
        out["rise_s"] = float(np.median(rises))
        out["smoothing_s"] = float(min(out["rise_s"] / _RISE_TAUS, 1.0))
    return out


def _near_sizes(log: Any) -> np.ndarray:
    """``min(|stick|, 1)`` of a log's pushing samples within :data:`NEAR_GOAL` of its goal."""
    if log.own < 0:
        return np.zeros(0)
    stick = np.asarray(log.stick, dtype=np.float64)
    pushing = np.abs(stick).max(axis=1) > 0.0
    close = np.linalg.norm(np.asarray(log.eef) - log.goals[log.own], axis=1) < NEAR_GOAL
    return np.minimum(np.linalg.norm(stick, axis=1), 1.0)[pushing & close]


def _rises(log: Any) -> list[float]:
    """Seconds from each push's first reading off zero to its first at the rim, for pushes
    that reach the rim without letting go in between."""
    stick = np.asarray(log.stick, dtype=np.float64)
    size = np.linalg.norm(stick, axis=1)
    pushing = np.abs(stick).max(axis=1) > 0.0
    onsets = np.flatnonzero(~pushing[:-1] & pushing[1:]) + 1
    out = []
    for t in onsets:
        ahead = np.flatnonzero(~pushing[t:])
        stop = t + (int(ahead[0]) if ahead.size else len(pushing) - t)
        reach = np.flatnonzero(size[t:stop] >= RIM)
        if reach.size:
            out.append(float(reach[0]) * float(log.period_s))
    return out
