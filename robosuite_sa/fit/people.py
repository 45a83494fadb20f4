"""Simulated people against real people: the behaviours both leave in their stick and arm.

One trace type, :class:`BehaviourTrace`, holds what every source records (the stick's
translation axes as read, the end effector, the leader the robot's belief had before each
sample, the sample period, the arm's speed per unit of stick), built from a robot log
(:func:`from_log`, :mod:`robosuite_sa.fit.logs`) or from a simulated episode
(:func:`from_simulated`); :func:`behaviour_rows` computes every metric of the comparison the
same way on each. The metrics (docs/people.md):

======================  ==================================================================
metric                  what (per episode, then the mean over a condition's episodes)
======================  ==================================================================
inputs_0.02s            samples with any input, the stick read every 0.02 s (the paper's
                        count) over the whole episode
inputs_native           the same at the source's own period (a log's 0.005 s, the
                        simulation's control step 0.05 s)
input_distance_m        ``inputs_0.02s x 0.02 s x`` the arm's speed per unit of stick: how
                        far a full push would have moved the arm in the time pushed (m)
inputs_ratio            mean ``inputs_0.02s`` with the interface over without (one number)
let_go_share            samples let go while active (first input to the first arrival
                        within 0.1 m of where the episode ended), pooled over episodes
push_size               mean ``min(|stick|, 1)`` (the translation axes' norm, capped at the
                        unit circle) while pushing
push_full_share         pushing samples at the stick's rim: ``|stick| >= 0.95``
push_axis_share         pushing samples whose largest axis reads at least 0.95 (the
                        paper's "bang-bang" figure; it depends on the pad's gate)
push_norm               mean ``|stick|`` uncapped while pushing (the gate again)
p_let_go_own            P(let go) while active, the robot's leading goal (before the
                        sample; shown with the interface, unseen without) one's own
p_let_go_other          P(let go) while active, another goal leading (both P: NaN over
                        fewer than :data:`MIN_SAMPLES` samples)
active_time_norm        active time x the arm's speed per unit of stick / the straight
                        distance from where the first input was to the arrival: 1 is a
                        straight full push all the way
active_time_s           active time, seconds (not comparable across arms of other speeds)
idle_start_s            seconds before the first input
======================  ==================================================================

Which rows can be compared across a real arm and the simulated one, whose speeds differ
eightfold (0.031 against 0.256 m/s per unit of stick): every row but the raw counts and times
(``inputs_0.02s``, ``inputs_native``, ``active_time_s``, ``idle_start_s``), which are printed
for reference (:data:`COMPARED`), and the two that read the pad's gate rather than the person
(``push_axis_share``, ``push_norm``): the F710's square-ish gate reads ``(1.0, 0.48)`` at 25
degrees, a norm of 1.1, where this package's pad (a radial dead zone, docs/gamepad.md) reads
every stick inside the unit circle, so a person at the rim scores 1.1 there and 1.0 here. The
capped ``push_size`` and the rim share ``|stick| >= 0.95`` are the same person on either pad.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from robosuite_sa.assist.config import INTERFACE_MODES
from robosuite_sa.study.metrics import PAPER_SAMPLE_PERIOD_S

__all__ = [
    "ARRIVAL_RADIUS",
    "COMPARED",
    "CONDITION_NAMES",
    "FULL_PUSH",
    "METRICS",
    "MIN_SAMPLES",
    "TIE",
    "BehaviourTrace",
    "active_window",
    "behaviour_rows",
    "comparison_figure",
    "comparison_rows",
    "episode_metrics",
    "from_log",
    "from_simulated",
    "plot_comparison",
    "push_aim",
    "push_size_histogram",
]

FloatArray = NDArray[np.float64]

ARRIVAL_RADIUS = 0.1
"""m: an episode is active from the first input until the arm first comes this close to where
the episode ended (the paper's data README's definition, usable where the goals are not known)."""
FULL_PUSH = 0.95
"""A stick reading (or axis) at least this is at full deflection."""
CONDITION_NAMES = ("with_interface", "without_interface")
MIN_SAMPLES = 20
"""A P(let go | who leads) over fewer active samples than this is not given (NaN): the
simulated people hardly ever see another goal lead (docs/people.md)."""
TIE = 0.02
"""Populations whose distances to the real value differ by less than this share of it tie."""
METRICS: tuple[str, ...] = (
    "inputs_0.02s",
    "inputs_native",
    "input_distance_m",
    "inputs_ratio",
    "let_go_share",
    "push_size",
    "push_full_share",
    "push_axis_share",
    "push_norm",
    "p_let_go_own",
    "p_let_go_other",
    "active_time_norm",
    "active_time_s",
    "idle_start_s",
)
COMPARED: frozenset[str] = frozenset(METRICS) - {
    "inputs_0.02s",
    "inputs_native",
    "active_time_s",
    "idle_start_s",
    "push_axis_share",
    "push_norm",
}
"""The metrics that mean the same on arms of different speeds (module docstring)."""


@dataclass(frozen=True)
class BehaviourTrace:
    """What one episode shows of the person (``N`` samples at ``period_s``).

    Attributes:
        participant: who.
        condition: ``with_interface`` or ``without_interface``.
        period_s: seconds between samples.
        speed_per_unit: the arm's speed per unit of stick (m/s).
        stick: ``(N, 3)`` the translation axes as read (0 exactly: let go).
        eef: ``(N, 3)`` the end effector at each sample (m).
        own_leads: ``(N,)`` 1 where the robot's leading goal before the sample was one's own,
            0 where another led, NaN where unknown (no goals, or a tie).
    """

    participant: str
    condition: str
    period_s: float
    speed_per_unit: float
    stick: FloatArray
    eef: FloatArray
    own_leads: FloatArray


def _leader_is_own(belief: FloatArray, own: int) -> FloatArray:
    """Per row of ``belief`` ``(N, G)``: 1 if goal ``own`` leads, 0 if another, NaN on a tie."""
    out = np.full(len(belief), np.nan)
    if own < 0 or belief.shape[1] == 0:
        return out
    top = np.sort(belief, axis=1)
    clear = top[:, -1] - (top[:, -2] if belief.shape[1] > 1 else 0.0) > 1e-9
    out[clear] = (np.argmax(belief[clear], axis=1) == own).astype(float)
    return out


def from_log(log: Any) -> BehaviourTrace:
    """The trace of a :class:`~robosuite_sa.fit.logs.LogEpisode` at the log's own rate."""
    shown = log.shown_belief()
    own = np.full(log.samples, np.nan) if shown is None else _leader_is_own(shown, log.own)
    return BehaviourTrace(
        participant=log.participant,
        condition=log.condition,
        period_s=float(log.period_s),
        speed_per_unit=float(log.speed_per_unit),
        stick=np.asarray(log.stick, dtype=np.float64),
        eef=np.asarray(log.eef, dtype=np.float64),
        own_leads=own,
    )


def from_simulated(
    participant: str,
    mode: str,
    human: Sequence[Any],
    eef: Sequence[Any],
    top_is_intended: Sequence[bool],
    *,
    control_freq: float,
    k: float,
) -> BehaviourTrace:
    """The trace of a simulated episode (:class:`~robosuite_sa.study.participant_episode.
    EpisodeTrace`'s ``human``, ``eef`` and ``top_is_intended``).

    ``eef`` holds the position before the first step and after every step (``T + 1``); the
    leader before step ``t`` is the one after step ``t - 1`` (``hud_at``'s definition; the
    first step's is unknown: the prior is a tie). ``k`` is the assistance's metres per unit
    per step, so the arm's speed per unit of stick is ``k x control_freq``.
    """
    stick = (
        np.asarray(human, dtype=np.float64).reshape(-1, 6)[:, :3]
        if len(human)
        else (np.zeros((0, 3)))
    )
    steps = len(stick)
    top = np.asarray(top_is_intended, dtype=float)
    own = np.concatenate([[np.nan], top[: steps - 1]]) if steps else np.zeros(0)
    return BehaviourTrace(
        participant=participant,
        condition="with_interface" if mode in INTERFACE_MODES else "without_interface",
        period_s=1.0 / float(control_freq),
        speed_per_unit=float(k) * float(control_freq),
        stick=stick,
        eef=np.asarray(eef, dtype=np.float64)[:steps],
        own_leads=own,
    )


def _count_every(trace: BehaviourTrace, period: float) -> int:
    """Samples with any input, the stick read every ``period`` s (``study.metrics``'s rule:
    sample ``j`` at ``j x period`` reads the sample then held)."""
    pressed = _pushing(trace.stick)
    n = math.floor(len(pressed) * trace.period_s / period + 1e-9)
    idx = np.minimum(
        np.floor(np.arange(n) * period / trace.period_s + 1e-9).astype(int), len(pressed) - 1
    )
    return int(pressed[idx].sum()) if n else 0


def active_window(stick: FloatArray, eef: FloatArray) -> tuple[int, int] | None:
    """``(first input, first arrival)`` sample indices: the first sample with any stick axis off
    zero, and the first after it within :data:`ARRIVAL_RADIUS` of the last position (the last
    sample if none); None without an input before the arrival."""
    pushing = _pushing(stick)
    if not pushing.any():
        return None
    first = int(np.argmax(pushing))
    near = np.linalg.norm(eef - eef[-1], axis=1) < ARRIVAL_RADIUS
    near[:first] = False
    arrival = int(np.argmax(near)) if near.any() else len(eef) - 1
    if arrival <= first:
        return None
    return first, arrival


def episode_metrics(trace: BehaviourTrace) -> dict[str, float]:
    """Every per-episode quantity the metrics pool (NaN where the episode has none).

    Keys: the counts (``inputs_0.02s``, ``inputs_native``, ``input_distance_m``), the
    active window's sample counts (``active``, ``let_go``, ``own_n``, ``own_let_go``,
    ``other_n``, ``other_let_go``), the push samples (``push_n``, ``push_size_sum``,
    ``push_full``, ``push_axis``, ``push_norm_sum``), and the times (``active_time_s``,
    ``active_time_norm``, ``idle_start_s``).
    """
    out: dict[str, float] = {}
    counted = _count_every(trace, PAPER_SAMPLE_PERIOD_S)
    out["inputs_0.02s"] = float(counted)
    out["inputs_native"] = float(_count_every(trace, trace.period_s))
    out["input_distance_m"] = counted * PAPER_SAMPLE_PERIOD_S * trace.speed_per_unit
    size = np.linalg.norm(trace.stick, axis=1)
    pushing = _pushing(trace.stick)
    out["push_n"] = float(pushing.sum())
    out["push_size_sum"] = float(np.minimum(size[pushing], 1.0).sum())
    out["push_norm_sum"] = float(size[pushing].sum())
    out["push_full"] = float((size[pushing] >= FULL_PUSH).sum())
    out["push_axis"] = float((np.abs(trace.stick[pushing]).max(axis=1) >= FULL_PUSH).sum())
    window = active_window(trace.stick, trace.eef)
    nan = math.nan
    if window is None:
        out.update(
            active=0.0,
            let_go=0.0,
            own_n=0.0,
            own_let_go=0.0,
            other_n=0.0,
            other_let_go=0.0,
            active_time_s=nan,
            active_time_norm=nan,
            idle_start_s=nan,
        )
        return out
    first, arrival = window
    let_go = ~pushing[first:arrival]
    own = trace.own_leads[first:arrival]
    out["active"] = float(arrival - first)
    out["let_go"] = float(let_go.sum())
    out["own_n"] = float((own == 1.0).sum())
    out["own_let_go"] = float(let_go[own == 1.0].sum())
    out["other_n"] = float((own == 0.0).sum())
    out["other_let_go"] = float(let_go[own == 0.0].sum())
    seconds = (arrival - first) * trace.period_s
    straight = float(np.linalg.norm(trace.eef[arrival] - trace.eef[first]))
    out["active_time_s"] = seconds
    out["active_time_norm"] = seconds * trace.speed_per_unit / straight if straight > 0 else nan
    out["idle_start_s"] = first * trace.period_s
    return out


def _ratio(num: float, den: float) -> float:
    return num / den if den > 0 else math.nan


def _share(num: float, den: float) -> float:
    """``num / den``, NaN below :data:`MIN_SAMPLES` samples (a probability of nothing)."""
    return num / den if den >= MIN_SAMPLES else math.nan


def _mean(values: list[float]) -> float:
    finite = [v for v in values if math.isfinite(v)]
    return float(np.mean(finite)) if finite else math.nan


def condition_metrics(per_episode: Sequence[dict[str, float]]) -> dict[str, float]:
    """The metrics of :data:`METRICS` over one condition's episodes (``inputs_ratio`` aside:
    it spans both conditions, :func:`behaviour_rows`)."""

    def total(key: str) -> float:
        return float(sum(e[key] for e in per_episode))

    return {
        "inputs_0.02s": _mean([e["inputs_0.02s"] for e in per_episode]),
        "inputs_native": _mean([e["inputs_native"] for e in per_episode]),
        "input_distance_m": _mean([e["input_distance_m"] for e in per_episode]),
        "let_go_share": _ratio(total("let_go"), total("active")),
        "push_size": _ratio(total("push_size_sum"), total("push_n")),
        "push_full_share": _ratio(total("push_full"), total("push_n")),
        "push_axis_share": _ratio(total("push_axis"), total("push_n")),
        "push_norm": _ratio(total("push_norm_sum"), total("push_n")),
        "p_let_go_own": _share(total("own_let_go"), total("own_n")),
        "p_let_go_other": _share(total("other_let_go"), total("other_n")),
        "active_time_norm": _mean([e["active_time_norm"] for e in per_episode]),
        "active_time_s": _mean([e["active_time_s"] for e in per_episode]),
        "idle_start_s": _mean([e["idle_start_s"] for e in per_episode]),
        "episodes": float(len(per_episode)),
    }


def behaviour_rows(traces: Sequence[BehaviourTrace]) -> dict[tuple[str, str], float]:
    """``{(metric, condition): value}`` for every metric of :data:`METRICS` and condition
    (``inputs_ratio`` under the condition ``with/without``)."""
    per: dict[str, list[dict[str, float]]] = {c: [] for c in CONDITION_NAMES}
    for trace in traces:
        per[trace.condition].append(episode_metrics(trace))
    out: dict[tuple[str, str], float] = {}
    for condition, episodes in per.items():
        if not episodes:
            continue
        for metric, value in condition_metrics(episodes).items():
            out[(metric, condition)] = value
    with_, without = (out.get(("inputs_0.02s", c), math.nan) for c in CONDITION_NAMES)
    out[("inputs_ratio", "with/without")] = (
        _ratio(with_, without) if without == without else (math.nan)
    )
    return out


def comparison_rows(
    real: Sequence[BehaviourTrace], populations: dict[str, Sequence[BehaviourTrace]]
) -> list[dict[str, Any]]:
    """One row per metric and condition: the real value, each population's, which population
    is closest where the metric is :data:`COMPARED` and every source gives it (``tie`` where
    the distances differ by less than :data:`TIE` of the real value)."""
    truth = behaviour_rows(real)
    sims = {name: behaviour_rows(traces) for name, traces in populations.items()}
    rows = []
    for metric in METRICS:
        for condition in (*CONDITION_NAMES, "with/without"):
            key = (metric, condition)
            if key not in truth and not any(key in s for s in sims.values()):
                continue
            row: dict[str, Any] = {
                "metric": metric,
                "condition": condition,
                "real": truth.get(key, math.nan),
            }
            for name, values in sims.items():
                row[name] = values.get(key, math.nan)
            row["compared"] = (
                metric in COMPARED
                and math.isfinite(row["real"])
                and all(math.isfinite(row[n]) for n in sims)
            )
            if row["compared"]:
                gaps = {n: abs(row[n] - row["real"]) for n in sims if math.isfinite(row[n])}
                best = min(gaps.values()) if gaps else math.nan
                near = [n for n, g in gaps.items() if g - best <= TIE * max(abs(row["real"]), 1e-9)]
                row["closest"] = None if not gaps else near[0] if len(near) == 1 else "tie"
            rows.append(row)
    return rows


def push_size_histogram(
    traces: Sequence[BehaviourTrace], bins: FloatArray | None = None
) -> tuple[FloatArray, FloatArray]:
    """``(edges, shares)``: the distribution of ``min(|stick|, 1)`` (``push_size``'s) over the
    pushing samples; 20 bins over [0, 1] by default."""
    edges = np.linspace(0.0, 1.0 + 1e-9, 21) if bins is None else np.asarray(bins, dtype=float)
    sizes = [np.minimum(np.linalg.norm(t.stick[_pushing(t.stick)], axis=1), 1.0) for t in traces]
    values = np.concatenate(sizes) if sizes else np.zeros(0)
    counts, _ = np.histogram(np.clip(values, edges[0], edges[-1] - 1e-9), bins=edges)
    return edges, counts / max(counts.sum(), 1)


def _pushing(stick: FloatArray) -> NDArray[np.bool_]:
    """``(N,)`` the samples with any stick axis off zero."""
    return np.abs(stick).max(axis=1) > 0.0 if len(stick) else np.zeros(0, dtype=bool)


#: The compared rows the figure draws, in its order (label, metric).
FIGURE_ROWS: tuple[tuple[str, str], ...] = (
    ("let go while active", "let_go_share"),
    ("push at the rim", "push_full_share"),
    ("push size (capped)", "push_size"),
    ("P(let go | own leads)", "p_let_go_own"),
    ("P(let go | other leads)", "p_let_go_other"),
    ("active time / straight push", "active_time_norm"),
)


def plot_comparison(
    real: Sequence[BehaviourTrace],
    populations: dict[str, Sequence[BehaviourTrace]],
    path: Any,
) -> Any:
    """docs/people.md's figure (:func:`comparison_figure`), saved to ``path``."""
    import matplotlib.pyplot as plt

    fig = comparison_figure(real, populations)
    fig.savefig(path)
    plt.close(fig)
    return path


def comparison_figure(
    real: Sequence[BehaviourTrace], populations: dict[str, Sequence[BehaviourTrace]]
) -> Any:
    """Left, the histogram of ``min(|stick|, 1)`` over pushing samples (real and each
    population, :func:`push_size_histogram`); right, the metrics of :data:`FIGURE_ROWS` per
    condition, real beside each population (bars). A matplotlib ``Figure``, not yet saved."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    colours = {"real": "#222222", "default": "#1f77b4", "fitted": "#d62728"}
    fig, (left, right) = plt.subplots(
        1, 2, figsize=(12.5, 4.8), dpi=110, gridspec_kw={"width_ratios": [1, 2.2]}
    )
    sources = {"real": real, **populations}
    for name, traces in sources.items():
        edges, share = push_size_histogram(traces)
        left.step(edges[:-1], share, where="post", color=colours.get(name), label=name, lw=1.8)
    left.set_xlabel("push size min(|stick|, 1), pushing samples")
    left.set_ylabel("share of pushing samples")
    left.set_title("How hard people push")
    left.legend(frameon=False)
    rows = {n: behaviour_rows(t) for n, t in sources.items()}
    labels, x = [], 0.0
    width = 0.8 / len(sources)
    for label, metric in FIGURE_ROWS:
        for condition, short in (("without_interface", "without"), ("with_interface", "with")):
            for i, name in enumerate(sources):
                value = rows[name].get((metric, condition), math.nan)
                if math.isfinite(value):
                    right.bar(x + i * width, value, width, color=colours.get(name))
            labels.append((x + 0.4 - width / 2, f"{label}\n{short}"))
            x += 1.0
    right.set_xticks([p for p, _ in labels], [t for _, t in labels], rotation=60, ha="right")
    right.tick_params(axis="x", labelsize=7)
    right.set_title("Behaviours, real beside simulated (same definitions, docs/people.md)")
    right.axhline(1.0, color="#999999", lw=0.6)
    fig.tight_layout()
    return fig


def push_aim(logs: Sequence[Any]) -> dict[str, float]:
    """How the pushes of robot logs (:class:`~robosuite_sa.fit.logs.LogEpisode`, goals known)
    point relative to one's own goal, over every pushing sample:

    - ``cos_3d``: mean cosine between the stick's Cartesian command and the direction to the
      goal;
    - ``cos_xy``: the same in the horizontal plane (samples with a horizontal command);
    - ``z_agrees``: mean of ``sign(command z) x sign(goal z - arm z)``: 1 when every push moves
      toward the goal's height, 0 when pushes leave the height alone;
    - ``consistency``: mean cosine of successive commands at 20 Hz (what the rim fit's
      rationality reads: persistence, not aim).

    The paper's participants: ``cos_3d`` 0.61, ``cos_xy`` 0.82, ``z_agrees`` 0.27,
    ``consistency`` 0.987: they travel over the goals and then down, pushing in persistent
    directions about 35 degrees off their goal in the plane (docs/people.md).
    """
    cos3, cosxy, z, cons = [], [], [], []
    for log in logs:
        if log.own < 0:
            continue
        push = _pushing(np.asarray(log.stick))
        v = np.asarray(log.human_velocity)[push]
        to = (log.goals[log.own] - np.asarray(log.eef))[push]
        nv, nt = np.linalg.norm(v, axis=1), np.linalg.norm(to, axis=1)
        ok = (nv > 1e-9) & (nt > 1e-9)
        cos3.append((v[ok] * to[ok]).sum(axis=1) / (nv[ok] * nt[ok]))
        hv, ht = np.linalg.norm(v[:, :2], axis=1), np.linalg.norm(to[:, :2], axis=1)
        okh = (hv > 1e-9) & (ht > 1e-9)
        cosxy.append((v[okh, :2] * to[okh, :2]).sum(axis=1) / (hv[okh] * ht[okh]))
        z.append(np.sign(v[:, 2]) * np.sign(to[:, 2]))
        every = max(1, round(0.05 / float(log.period_s)))
        w = np.asarray(log.human_velocity)[np.flatnonzero(push)[::every]]
        w = w / np.maximum(np.linalg.norm(w, axis=1), 1e-12)[:, None]
        cons.append((w[1:] * w[:-1]).sum(axis=1))

    def mean(parts: list[FloatArray]) -> float:
        joined = np.concatenate(parts) if parts else np.zeros(0)
        return float(joined.mean()) if joined.size else math.nan

    return {
        "cos_3d": mean(cos3),
        "cos_xy": mean(cosxy),
        "z_agrees": mean(z),
        "consistency": mean(cons),
    }
