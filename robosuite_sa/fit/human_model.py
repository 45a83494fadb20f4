"""The human models fitted per participant and mode, compared, and the paper's hypothesis.

For every participant and mode: ``beta`` (and the release measure ``V``) by maximum likelihood
under ``effort`` (``+|u|``), ``belief`` (``+b(theta)|u|``) and ``aligned`` (the robot's
reading: letting go through the normaliser, pushes as rebuttals) with profile-likelihood
intervals (:mod:`~robosuite_sa.fit.beta`), the same pooled over participants, and the
held-out log-likelihood of each episode under every model, fitted on the participant's other
episodes of the mode (:func:`fit_human_models`) and, for data with few episodes per person
(a real study's), on every other episode of the mode, whoever's
(:func:`held_out_across_participants`).

The paper's hypothesis, as a test on held-out data: ``b(theta)|u|`` explains the episodes *with*
the interface (``communication``, ``aligned``) better than ``|u|``, and the episodes *without*
it (``teleop``, ``learning``) worse. Per participant, ``d_with`` and ``d_without`` are the
held-out log-likelihood differences (``belief`` minus ``effort``, nats per step, step-weighted
over the held-out episodes); across participants: ``d_with > 0`` and ``d_without < 0`` (one-
sample t-test and Wilcoxon against 0) and ``d_with > d_without`` (paired).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

from robosuite_sa.assist.config import INTERFACE_MODES, MODES
from robosuite_sa.fit.beta import BetaFit, HeldOut, fit_beta, held_out
from robosuite_sa.fit.data import EpisodeData
from robosuite_sa.fit.likelihood import (
    COMPARED_MODELS,
    HUMAN_MODELS,
    StepTable,
    concat,
    step_table,
)
from robosuite_sa.study.stats import paired_ttest, wilcoxon_signed_rank

__all__ = [
    "AcrossHeldOut",
    "ModelFit",
    "episode_table",
    "fit_human_models",
    "held_out_across_participants",
    "hypothesis_test",
    "model_comparison",
]

POOLED = "pooled"
"""The participant label of a fit over every participant's steps."""


def episode_table(episode: EpisodeData, index: int) -> tuple[StepTable, int]:
    """The episode's steps for the likelihood, and how many were left out (own goal unknown
    or not among the shown goals, or the operator not at work: :meth:`EpisodeData.active_steps`)."""
    own_shown, _, _ = episode.shown_own()
    keep = (episode.own >= 0) & np.isfinite(own_shown) & episode.active_steps()
    t = np.flatnonzero(keep)
    target = episode.targets[t, episode.own[t]]
    others = episode.targets[t].astype(np.float64)  # every goal but the own (NaN rows)
    others[np.arange(len(t)), episode.own[t]] = np.nan
    table = step_table(
        episode.eef[t],
        target,
        episode.human_world[t],
        own_shown[t],
        k=float(episode.config["k"]),
        input_threshold=float(episode.config["input_threshold"]),
        episode=index,
        others=others,
    )
    return table, int((~keep).sum())


@dataclass
class ModelFit:
    """The fits of one participant (or the pool) in one mode.

    Attributes:
        participant: the participant, or ``pooled``.
        mode: the mode.
        fits: per human model, the maximum-likelihood fit on every episode.
        held_out: the held-out episodes' log-likelihoods per step (both models).
        left_out: steps left out of the likelihood (own goal not known or not shown).
    """

    participant: str
    mode: str
    fits: dict[str, BetaFit]
    held_out: list[HeldOut] = field(default_factory=list)
    left_out: int = 0

    def held_out_difference(self) -> float:
        """``belief`` minus ``effort``, nats per step over the held-out episodes (NaN if none)."""
        if not self.held_out:
            return math.nan
        steps = np.array([h.steps for h in self.held_out], dtype=float)
        diffs = np.array([h.difference for h in self.held_out])
        return float((diffs * steps).sum() / steps.sum())

    def row(self) -> dict[str, Any]:
        """A flat row for the CSV and the report."""
        out: dict[str, Any] = {"participant": self.participant, "mode": self.mode}
        for name, fit in self.fits.items():
            for key, value in asdict(fit).items():
                if key != "human_model":
                    out[f"{name}_{key}"] = value
        out["held_out_episodes"] = len(self.held_out)
        out["held_out_difference"] = self.held_out_difference()
        out["left_out_steps"] = self.left_out
        return out


def fit_human_models(
    episodes: Sequence[EpisodeData], *, interval: bool = True, pooled: bool = True
) -> list[ModelFit]:
    """Both human models per participant and mode (and pooled over participants)."""
    tables: dict[tuple[str, str], list[StepTable]] = {}
    left: dict[tuple[str, str], int] = {}
    for i, e in enumerate(episodes):
        table, dropped = episode_table(e, i)
        key = (e.participant, e.mode)
        tables.setdefault(key, []).append(table)
        left[key] = left.get(key, 0) + dropped
    participants = list(dict.fromkeys(e.participant for e in episodes))
    out = []
    for mode in MODES:
        keys = [(p, mode) for p in participants if (p, mode) in tables]
        keys = [k for k in keys if _fittable(concat(tables[k]))]  # e.g. no goal known
        for key in keys:
            out.append(_fit(key[0], mode, concat(tables[key]), left[key], interval))
        if pooled and len(keys) > 1:
            every = concat([t for k in keys for t in tables[k]])
            out.append(_fit(POOLED, mode, every, sum(left[k] for k in keys), interval))
    return out


def _fittable(table: StepTable) -> bool:
    """At least one push: a model of pushes has nothing to be fitted on otherwise."""
    return len(table) > 0 and bool((~table.release).any())


def _fit(participant: str, mode: str, table: StepTable, left: int, interval: bool) -> ModelFit:
    fits = {m: fit_beta(table, m, interval=interval) for m in HUMAN_MODELS}
    return ModelFit(participant, mode, fits, held_out(table, HUMAN_MODELS), left)


@dataclass(frozen=True)
class AcrossHeldOut:
    """One episode held out from every other episode of its mode (any participant's).

    Attributes:
        where: the episode (file, group).
        participant: whose it is.
        mode: its mode.
        steps: steps scored.
        per_step: per human model, the held-out log-likelihood per step (nats).
        fitted_on: episodes the models were fitted on.
    """

    where: str
    participant: str
    mode: str
    steps: int
    per_step: dict[str, float]
    fitted_on: int


def held_out_across_participants(
    episodes: Sequence[EpisodeData], models: Sequence[str] = COMPARED_MODELS
) -> list[AcrossHeldOut]:
    """Leave each episode out in turn, fit every model on the other episodes of its mode
    (every participant's) and score the held-out one.

    For a study of few episodes per person (the paper's Study 1: one or two per condition),
    the per-participant comparison of :func:`fit_human_models` has nothing to hold out; this
    asks instead how well each model, fitted to the others, predicts a new episode.
    """
    tables = [episode_table(e, i)[0] for i, e in enumerate(episodes)]  # episode index = i
    out = []
    for mode in MODES:
        idx = [i for i, e in enumerate(episodes) if e.mode == mode and _fittable(tables[i])]
        if len(idx) < 2:
            continue
        for h in held_out(concat([tables[i] for i in idx]), tuple(models)):
            e = episodes[h.episode]
            out.append(
                AcrossHeldOut(e.where, e.participant, mode, h.steps, h.per_step, len(idx) - 1)
            )
    return out


def model_comparison(held: Sequence[AcrossHeldOut]) -> list[dict[str, Any]]:
    """Per mode and per participant (and ``all``): each model's held-out log-likelihood per
    step (step-weighted over the held-out episodes), its difference from ``effort``, and how
    many episodes each model explained best."""
    rows = []
    for mode in MODES:
        cells = [h for h in held if h.mode == mode]
        if not cells:
            continue
        groups = [("all", cells)] + [
            (p, [h for h in cells if h.participant == p])
            for p in dict.fromkeys(h.participant for h in cells)
        ]
        for who, group in groups:
            steps = np.array([h.steps for h in group], dtype=float)
            row: dict[str, Any] = {
                "mode": mode,
                "participant": who,
                "episodes": len(group),
                "steps": int(steps.sum()),
            }
            names = list(group[0].per_step)
            for name in names:
                ll = np.array([h.per_step[name] for h in group])
                row[f"{name}_per_step"] = float((ll * steps).sum() / steps.sum())
            for name in names:
                if name != "effort":
                    row[f"{name}_minus_effort"] = row[f"{name}_per_step"] - row["effort_per_step"]
            best = [max(h.per_step, key=h.per_step.__getitem__) for h in group]
            for name in names:
                row[f"{name}_best_episodes"] = best.count(name)
            rows.append(row)
    return rows


def hypothesis_test(fits: Sequence[ModelFit]) -> dict[str, Any]:
    """The paper's hypothesis on held-out data (module docstring), per participant and pooled.

    Returns:
        ``participants``: per participant ``d_with``, ``d_without`` (nats per step) and the
        held-out episodes they rest on; ``with``, ``without``: t-test and Wilcoxon of the
        differences against 0; ``paired``: ``d_with`` against ``d_without``; ``supported``:
        whether ``d_with > 0`` and ``d_without < 0`` (each p < 0.05) and ``d_with > d_without``.
    """
    per: dict[str, dict[str, list[HeldOut]]] = {}
    for f in fits:
        if f.participant == POOLED:
            continue
        side = "with" if f.mode in INTERFACE_MODES else "without"
        per.setdefault(f.participant, {"with": [], "without": []})[side].extend(f.held_out)
    rows = []
    for p, sides in per.items():
        row: dict[str, Any] = {"participant": p}
        for side, held in sides.items():
            steps = np.array([h.steps for h in held], dtype=float)
            diffs = np.array([h.difference for h in held])
            row[f"d_{side}"] = float((diffs * steps).sum() / steps.sum()) if held else math.nan
            row[f"episodes_{side}"] = len(held)
            row[f"episodes_{side}_belief_better"] = int((diffs > 0).sum())
        rows.append(row)
    both = [r for r in rows if np.isfinite(r["d_with"]) and np.isfinite(r["d_without"])]
    out: dict[str, Any] = {"participants": rows}
    for side in ("with", "without"):
        d = np.array([r[f"d_{side}"] for r in rows if np.isfinite(r[f"d_{side}"])])
        out[side] = {
            "n": int(d.size),
            "mean": float(d.mean()) if d.size else math.nan,
            "positive": int((d > 0).sum()),
            "t_test": paired_ttest(d, np.zeros_like(d)),
            "wilcoxon": wilcoxon_signed_rank(d, np.zeros_like(d)),
        }
    dw = np.array([r["d_with"] for r in both])
    dn = np.array([r["d_without"] for r in both])
    out["paired"] = {
        "n": len(both),
        "t_test": paired_ttest(dw, dn),
        "wilcoxon": wilcoxon_signed_rank(dw, dn),
    }
    w, n, pr = out["with"], out["without"], out["paired"]["t_test"]
    out["supported"] = bool(
        w["n"] > 1
        and n["n"] > 1
        and w["mean"] > 0
        and w["t_test"]["p"] < 0.05
        and n["mean"] < 0
        and n["t_test"]["p"] < 0.05
        and pr["mean_diff"] > 0
    )
    return out
