"""The communication effect, measured: what operators do with the stick given the belief shown.

The paper's first study found that, with the robot's belief shown, people let go when the
robot is right and push against it when it is wrong. On any recorded episodes this module
measures, per mode, the probability of each of three things at a step:

- **let go**: no input, by the study's count (:mod:`robosuite_sa.study.metrics`: a step is an
  input when any stick axis is outside the deadzone, here 0, so
  ``input_magnitude_per_step > 0``);
- **push against the robot**: an input whose translation points against the robot's action,
  by the assistance's own test (:func:`robosuite_sa.assist.model.opposes` with the episode's
  ``yield_cos`` and ``input_threshold``: the pushes the arbitration yields to);
- **steer**: any other input.

as a function of the belief the interface showed in the operator's own goal before the step
(:func:`robosuite_sa.collection.demo_playback.hud_at`), split by whether the shown leader was the
operator's goal or another. In modes without the interface nothing was shown: the same belief
(the robot's, unseen) is the control. The probabilities pool the steps of the participants;
the intervals are percentile bootstraps over participants (participants resampled with
replacement, their steps kept together). Steps whose own goal the interface did not show (the
first step of a new phase), and those in which the operator was not at work (a robot log's idle
start and its arm standing at the goal, :meth:`~robosuite_sa.fit.data.EpisodeData.active_steps`)
are left out and counted.
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from robosuite_sa.assist import model
from robosuite_sa.assist.config import INTERFACE_MODES, MODES
from robosuite_sa.fit.data import EpisodeData
from robosuite_sa.study.metrics import input_magnitude_per_step

__all__ = [
    "ACTIONS",
    "BINS",
    "CommunicationEffect",
    "classify_steps",
    "communication_effect",
    "plot_communication_effect",
]

ACTIONS: tuple[str, ...] = ("let go", "steer", "push against")
"""The three things an operator does with the stick at a step."""
BINS = np.linspace(0.0, 1.0, 6)
"""Edges of the shown-belief bins (0.2 wide)."""
SPLITS: tuple[str, ...] = ("own goal leads", "another goal leads")


def classify_steps(episode: EpisodeData) -> NDArray[np.int64]:
    """``(T,)`` per step the index in :data:`ACTIONS` of what the operator did."""
    pressed = input_magnitude_per_step(episode.human) > 0.0
    yield_cos = float(episode.config["yield_cos"])
    threshold = float(episode.config["input_threshold"])
    against = np.array(
        [
            model.opposes(h, r, yield_cos, threshold)
            for h, r in zip(episode.human_world, episode.robot_world, strict=True)
        ],
        dtype=bool,
    )
    out = np.zeros(episode.steps, dtype=np.int64)
    out[pressed] = 1
    out[pressed & against] = 2
    return out


@dataclass
class CommunicationEffect:
    """Counts and probabilities of :data:`ACTIONS` per mode, split and shown-belief bin.

    Attributes:
        participants: the participants, in the order of ``counts``' first axis.
        modes: the modes, in the order of its second axis.
        counts: ``(P, M, 2, B, 3)`` steps per participant, mode, split (:data:`SPLITS`), bin
            (:data:`BINS`) and action.
        left_out: per mode, steps whose own goal the interface did not show.
        probability: ``(M, 2, B, 3)`` pooled probabilities (NaN where a cell has no steps).
        low, high: ``(M, 2, B, 3)`` the 95 % bootstrap interval over participants.
        resamples: bootstrap resamples.
    """

    participants: list[str]
    modes: list[str]
    counts: NDArray[np.int64]
    left_out: dict[str, int]
    probability: NDArray[np.float64]
    low: NDArray[np.float64]
    high: NDArray[np.float64]
    resamples: int

    def steps(self, mode: str) -> int:
        """Steps the mode's cells rest on."""
        return int(self.counts[:, self.modes.index(mode)].sum())

    def rows(self) -> list[dict[str, Any]]:
        """One row per mode, split, bin and action (the CSV of the figure)."""
        out = []
        for m, mode in enumerate(self.modes):
            for s, split in enumerate(SPLITS):
                for b in range(len(BINS) - 1):
                    n = int(self.counts[:, m, s, b].sum())
                    for a, action in enumerate(ACTIONS):
                        out.append(
                            {
                                "mode": mode,
                                "shown": mode in INTERFACE_MODES,
                                "leader": split,
                                "belief_low": round(float(BINS[b]), 3),
                                "belief_high": round(float(BINS[b + 1]), 3),
                                "action": action,
                                "steps": n,
                                "participants": int((self.counts[:, m, s, b].sum(1) > 0).sum()),
                                "probability": _round(self.probability[m, s, b, a]),
                                "ci_low": _round(self.low[m, s, b, a]),
                                "ci_high": _round(self.high[m, s, b, a]),
                            }
                        )
        return out

    def contrast(self, mode: str, action: str, min_belief: float = 0.6) -> dict[str, float]:
        """P(``action``) while the shown leader is one's own goal at belief >= ``min_belief``,
        minus P(``action``) while another goal leads, with its bootstrap interval."""
        m, a = self.modes.index(mode), ACTIONS.index(action)
        high_bins = BINS[:-1] >= min_belief - 1e-9
        right = self.counts[:, m, 0][:, high_bins].sum(1)  # (P, 3)
        wrong = self.counts[:, m, 1].sum(1)
        est = _prob(right.sum(0))[a] - _prob(wrong.sum(0))[a]
        rng = np.random.default_rng(0)
        draws = []
        for _ in range(self.resamples):
            pick = rng.integers(len(self.participants), size=len(self.participants))
            draws.append(_prob(right[pick].sum(0))[a] - _prob(wrong[pick].sum(0))[a])
        lo, hi = _interval(np.array(draws))
        return {
            "difference": float(est),
            "ci_low": lo,
            "ci_high": hi,
            "steps_right": int(right.sum()),
            "steps_wrong": int(wrong.sum()),
        }


def _round(x: float) -> float | None:
    return None if not np.isfinite(x) else round(float(x), 4)


def _prob(counts: NDArray[np.int64]) -> NDArray[np.float64]:
    total = counts.sum(-1, keepdims=True)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(total > 0, counts / np.maximum(total, 1), np.nan)


def _interval(draws: NDArray[np.float64]) -> tuple[float, float]:
    draws = draws[np.isfinite(draws)]
    if draws.size == 0:
        return float("nan"), float("nan")
    lo, hi = np.percentile(draws, [2.5, 97.5])
    return float(lo), float(hi)


def communication_effect(
    episodes: Sequence[EpisodeData], *, resamples: int = 1000, seed: int = 0
) -> CommunicationEffect:
    """Measure the effect on ``episodes`` (see the module docstring)."""
    participants = list(dict.fromkeys(e.participant for e in episodes))
    modes = [m for m in MODES if any(e.mode == m for e in episodes)]
    nb = len(BINS) - 1
    counts = np.zeros((len(participants), len(modes), 2, nb, len(ACTIONS)), dtype=np.int64)
    left_out = {m: 0 for m in modes}
    for e in episodes:
        p, m = participants.index(e.participant), modes.index(e.mode)
        own, top, _ = e.shown_own()
        action = classify_steps(e)
        shown = np.isfinite(own) & e.active_steps()
        left_out[e.mode] += int((~shown).sum())
        b = np.clip(np.digitize(own[shown], BINS[1:-1]), 0, nb - 1)
        split = np.where(top[shown], 0, 1)
        np.add.at(counts[p, m], (split, b, action[shown]), 1)
    probability = _prob(counts.sum(0))
    rng = np.random.default_rng(seed)
    draws = np.empty((resamples, *probability.shape))
    for i in range(resamples):
        pick = rng.integers(len(participants), size=len(participants))
        draws[i] = _prob(counts[pick].sum(0))
    with warnings.catch_warnings():  # a cell no resample has steps in stays NaN
        warnings.simplefilter("ignore", RuntimeWarning)
        low = np.nanpercentile(draws, 2.5, axis=0) if resamples else probability
        high = np.nanpercentile(draws, 97.5, axis=0) if resamples else probability
    return CommunicationEffect(
        participants, modes, counts, left_out, probability, low, high, resamples
    )


_SPLIT_STYLE = {0: ("#2a9d4b", "-", "o"), 1: ("#c0392b", "--", "s")}


def plot_communication_effect(effect: CommunicationEffect, path: Path) -> Path:
    """Rows: let go, steer, push against; columns: modes; x the shown belief in one's goal;
    a line per split with its bootstrap band; bins with fewer than 20 steps are not drawn."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    centres = 0.5 * (BINS[:-1] + BINS[1:])
    n_modes = len(effect.modes)
    fig, axes = plt.subplots(
        len(ACTIONS),
        n_modes,
        figsize=(2.6 * n_modes + 0.6, 6.6),
        dpi=120,
        sharex=True,
        sharey=True,
        squeeze=False,
    )
    for m, mode in enumerate(effect.modes):
        n_bin = effect.counts[:, m].sum(axis=(0, 3))  # (2, B)
        for a, action in enumerate(ACTIONS):
            ax = axes[a, m]
            for s, split in enumerate(SPLITS):
                ok = n_bin[s] >= 20
                if not ok.any():
                    continue
                color, style, marker = _SPLIT_STYLE[s]
                x = centres[ok]
                ax.fill_between(
                    x, effect.low[m, s, ok, a], effect.high[m, s, ok, a], color=color, alpha=0.18
                )
                ax.plot(
                    x,
                    effect.probability[m, s, ok, a],
                    style,
                    color=color,
                    marker=marker,
                    ms=3.5,
                    lw=1.4,
                    label=split,
                )
            ax.set_ylim(-0.02, 1.02)
            ax.set_xlim(0.0, 1.0)
            ax.grid(alpha=0.3)
            if m == 0:
                ax.set_ylabel(f"P({action})")
            if a == 0:
                shown = "belief shown" if mode in INTERFACE_MODES else "belief not shown"
                ax.set_title(f"{mode}\n({shown}, {effect.steps(mode)} steps)", fontsize=9)
            if a == len(ACTIONS) - 1:
                ax.set_xlabel("belief in one's own goal")
    handles, labels = axes[0, 0].get_legend_handles_labels()
    for row in axes:
        for ax in row:
            h, lab = ax.get_legend_handles_labels()
            if len(h) > len(handles):
                handles, labels = h, lab
    fig.legend(handles, labels, loc="lower center", ncol=2, fontsize=8, frameon=False)
    fig.suptitle(
        f"What operators do given the belief shown\n({len(effect.participants)} participants; "
        "bands: 95 % bootstrap over participants)",
        fontsize=9,
    )
    fig.tight_layout(rect=(0, 0.04, 1, 0.93))
    fig.savefig(path)
    plt.close(fig)
    return Path(path)
