"""The study's figures, like the paper's: total inputs by method, input magnitude over time."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from robosuite_sa.study.metrics import input_magnitude_per_step
from robosuite_sa.study.participant_episode import EpisodeTrace

__all__ = ["magnitude_profiles", "plot_inputs", "plot_magnitude_over_time"]

_COLORS = {
    "teleop": "#7f7f7f",
    "learning": "#4c72b0",
    "communication": "#dd8452",
    "aligned": "#55a868",
}
_LABELS = {
    "teleop": "Teleop",
    "learning": "Without interface",
    "communication": "With interface",
    "aligned": "Ours (aligned)",
}


def _pyplot() -> Any:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def plot_inputs(
    rows: Sequence[dict[str, Any]],
    path: Path,
    *,
    groups: Sequence[str],
    modes: Sequence[str],
    group: str = "task",
    metric: str = "total_inputs",
    ylabel: str = "total user inputs (samples every 0.02 s)",
    ylim: tuple[float, float] | None = None,
) -> Path:
    """Bar chart of the mean ``metric`` per group and mode, error bars one SEM (Fig. 4 left;
    with a questionnaire's answers per item, Fig. 5 right)."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(1.6 + 1.5 * len(groups), 3.4), dpi=120)
    width = 0.8 / max(1, len(modes))
    for j, mode in enumerate(modes):
        means, sems = [], []
        for g in groups:
            v = np.array([r[metric] for r in rows if r[group] == g and r["mode"] == mode], float)
            means.append(v.mean() if v.size else np.nan)
            sems.append(v.std(ddof=1) / np.sqrt(v.size) if v.size > 1 else 0.0)
        x = np.arange(len(groups)) + (j - (len(modes) - 1) / 2) * width
        ax.bar(
            x,
            means,
            width,
            yerr=sems,
            capsize=3,
            color=_COLORS.get(mode),
            label=_LABELS.get(mode, mode),
        )
    ax.set_xticks(np.arange(len(groups)), groups)
    ax.set_ylabel(ylabel)
    if ylim is not None:
        ax.set_ylim(*ylim)
    # above the axes, in one row: inside them "best" still sat on a bar when every group is tall
    ax.legend(
        frameon=False, fontsize=8, loc="lower center", bbox_to_anchor=(0.5, 1.0), ncol=len(modes)
    )
    ax.spines[["top", "right"]].set_visible(False)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return path


def magnitude_profiles(
    rows: Sequence[dict[str, Any]],
    traces: Sequence[EpisodeTrace],
    *,
    group: str = "task",
    control_freq: float = 20.0,
    bin_s: float = 0.5,
) -> dict[tuple[str, str], tuple[np.ndarray, np.ndarray]]:
    """``{(group, mode): (bin start times s, mean input magnitude)}``.

    The magnitude at a step is the sum of absolute stick values; episodes that have ended
    count as zero input (the operator is done), so a faster method's curve drops sooner.
    """
    per: dict[tuple[str, str], list[np.ndarray]] = {}
    for r, t in zip(rows, traces, strict=True):
        if t.human:
            mag = input_magnitude_per_step(np.array(t.human))
        else:  # a trace read back from a study's journal keeps the magnitude only
            mag = np.asarray(t.magnitude, dtype=np.float64)
        per.setdefault((str(r[group]), str(r["mode"])), []).append(mag)
    out: dict[tuple[str, str], tuple[np.ndarray, np.ndarray]] = {}
    steps_per_bin = max(1, round(bin_s * control_freq))
    for key, mags in per.items():
        longest = max(m.size for m in mags)
        n_bins = max(1, -(-longest // steps_per_bin))
        padded = np.zeros((len(mags), n_bins * steps_per_bin))
        for i, m in enumerate(mags):
            padded[i, : m.size] = m
        mean = padded.reshape(len(mags), n_bins, steps_per_bin).mean(axis=(0, 2))
        out[key] = (np.arange(n_bins) * bin_s, mean)
    return out


def plot_magnitude_over_time(
    profiles: dict[tuple[str, str], tuple[np.ndarray, np.ndarray]],
    path: Path,
    *,
    groups: Sequence[str],
    modes: Sequence[str],
) -> Path:
    """Mean input magnitude over time, one panel per group, a line per mode (Fig. 3 right)."""
    plt = _pyplot()
    fig, axes = plt.subplots(
        1, len(groups), figsize=(3.2 * len(groups), 2.8), dpi=120, squeeze=False, sharey=True
    )
    for ax, g in zip(axes[0], groups, strict=True):
        for mode in modes:
            if (g, mode) in profiles:
                t, m = profiles[(g, mode)]
                ax.plot(t, m, color=_COLORS.get(mode), label=_LABELS.get(mode, mode), lw=1.4)
        ax.set_title(g, fontsize=10)
        ax.set_xlabel("time (s)")
        ax.spines[["top", "right"]].set_visible(False)
    axes[0][0].set_ylabel("mean |stick| (sum of axes)")
    axes[0][-1].legend(frameon=False, fontsize=8)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return path
