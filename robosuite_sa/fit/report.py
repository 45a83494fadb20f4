"""The fit's ``report.md`` and its figures of ``beta`` and of the held-out comparison."""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from robosuite_sa.assist.config import INTERFACE_MODES, MODES
from robosuite_sa.fit.communication import ACTIONS, BINS
from robosuite_sa.fit.human_model import POOLED, ModelFit

if TYPE_CHECKING:
    from robosuite_sa.fit.run import FitResult

__all__ = ["plot_beta", "plot_held_out", "render_report"]

_MODEL_STYLE = {
    "effort": ("#4c72b0", "o", "|u|"),
    "belief": ("#c44e52", "s", "b(θ)|u|"),
    "aligned": ("#55a868", "^", "release + rebuttal"),
    "away": ("#8172b2", "v", "release + away-rebuttal"),
}


def _pyplot() -> Any:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _bar_ends(b: Any) -> tuple[float, float]:
    """The ends of a fit's interval bar: an open end drawn to a factor 100 from the estimate."""
    lo = b.beta_low if b.beta_low > 0 else b.beta / 100.0
    hi = b.beta_high if math.isfinite(b.beta_high) else b.beta * 100.0
    return lo, hi


def plot_beta(fits: Sequence[ModelFit], path: Path) -> Path:
    """``beta`` per participant (and pooled) and mode under every model, 95 % profile
    intervals as bars (on a log scale where the values span more than a factor 4)."""
    plt = _pyplot()
    fig = beta_figure(fits)
    fig.savefig(path)
    plt.close(fig)
    return Path(path)


def beta_figure(fits: Sequence[ModelFit]) -> Any:
    """The figure of :func:`plot_beta` (a matplotlib ``Figure``), not yet saved."""
    plt = _pyplot()
    modes = [m for m in MODES if any(f.mode == m for f in fits)]
    people = list(dict.fromkeys(f.participant for f in fits))
    fig, axes = plt.subplots(
        1,
        len(modes),
        figsize=(2.2 + 2.4 * len(modes), 1.6 + 0.32 * len(people)),
        dpi=120,
        sharex=True,
        sharey=True,
        squeeze=False,
    )
    from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter

    shown = [
        x
        for f in fits
        for b in f.fits.values()
        for x in (b.beta, b.beta_low, b.beta_high)
        if math.isfinite(x) and x > 0
    ]
    wide = bool(shown) and max(shown) / min(shown) > 4.0  # log scale only where it helps
    ends = [x for f in fits for b in f.fits.values() for x in _bar_ends(b) if x > 0]
    # 1-2-5 ticks; over nine decades or more matplotlib's LogLocator gives none with them
    subs = (1.0, 2.0, 5.0) if ends and max(ends) / min(ends) < 1e8 else (1.0,)

    for ax, mode in zip(axes[0], modes, strict=True):
        for k, name in enumerate(_MODEL_STYLE):
            color, marker, label = _MODEL_STYLE[name]
            for i, p in enumerate(people):
                f = next((x for x in fits if x.mode == mode and x.participant == p), None)
                if f is None:
                    continue
                b = f.fits.get(name)
                if b is None:
                    continue
                y = i + (k - 1.0) * 0.25
                ax.plot(_bar_ends(b), [y, y], color=color, lw=1.2)
                ax.plot([b.beta], [y], marker, color=color, ms=4, label=label if i == 0 else None)
        if wide:
            ax.set_xscale("log")
            ax.xaxis.set_major_locator(LogLocator(subs=subs))
            ax.xaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
            ax.xaxis.set_minor_formatter(NullFormatter())  # log minor labels overlap
        ax.set_title(mode, fontsize=9)
        ax.set_xlabel("β (1/m)")
        ax.grid(alpha=0.3, axis="x")
    axes[0, 0].set_yticks(range(len(people)))
    axes[0, 0].set_yticklabels([p.split("/")[-1] for p in people], fontsize=7)
    axes[0, 0].invert_yaxis()
    handles, labels = axes[0, 0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=3, fontsize=7, frameon=False)
    fig.suptitle("β by maximum likelihood, 95 % profile-likelihood intervals", fontsize=9)
    fig.tight_layout(rect=(0, 0.08, 1, 1))
    return fig


def plot_held_out(hypothesis: dict[str, Any], path: Path) -> Path:
    """Per participant, the held-out log-likelihood of ``b(theta)|u|`` minus ``|u|`` (nats per
    step) on the episodes with and without the interface: the paper's hypothesis is every line
    falling from left (> 0) to right (< 0)."""
    plt = _pyplot()
    rows = hypothesis["participants"]
    fig, ax = plt.subplots(figsize=(4.2, 3.4), dpi=120)
    for r in rows:
        ys = [r.get("d_with", math.nan), r.get("d_without", math.nan)]
        ax.plot([0, 1], ys, "-o", color="#555555", alpha=0.7, ms=4)
    for x, side in ((0, "with"), (1, "without")):
        m = hypothesis[side]["mean"]
        if m is not None and math.isfinite(m):
            ax.plot([x - 0.15, x + 0.15], [m, m], color="#c44e52", lw=2.5)
    ax.axhline(0.0, color="black", lw=0.8)
    ax.set_xticks([0, 1])
    ax.set_xticklabels(
        ["interface shown\n(communication, aligned)", "not shown\n(teleop, learning)"], fontsize=8
    )
    ax.set_xlim(-0.4, 1.4)
    ax.set_ylabel("held-out LL, b(θ)|u| − |u| (nats/step)", fontsize=8)
    drawn = sum(
        any(r.get(k) is not None and math.isfinite(r[k]) for k in ("d_with", "d_without"))
        for r in rows
    )
    ax.set_title(f"{drawn} participants with held-out episodes (red: mean)", fontsize=9)
    ax.grid(alpha=0.3, axis="y")
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return Path(path)


def _f(x: Any, digits: int = 3) -> str:
    if x is None:
        return "-"
    if isinstance(x, float) and not math.isfinite(x):
        return "inf" if x > 0 else "-"
    if isinstance(x, float):
        if abs(x) >= 1e4:
            return f"{x:.0f}"
        return f"{x:.{digits}g}" if abs(x) < 1e-3 else f"{x:.{digits}f}"
    return str(x)


def _p(x: Any) -> str:
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "-"
    return f"{x:.2g}" if x >= 1e-3 else f"{x:.1e}"


def _interval(low: float, high: float) -> str:
    lo = "0" if low == 0 else _f(low, 3)
    hi = "inf" if not math.isfinite(high) else _f(high, 3)
    return f"[{lo}, {hi}]"


def render_report(result: FitResult, doc: dict[str, Any]) -> str:
    """The markdown report (figures beside it in the same directory)."""
    lines = ["# Learning the human model from recorded inputs", ""]
    lines += _data_lines(result, doc)
    lines += _communication_lines(result, doc)
    lines += _beta_lines(result)
    lines += _hypothesis_lines(doc["hypothesis"])
    lines += _across_lines(doc["held_out_across_participants"]["comparison"])
    lines += _operator_lines(result)
    return "\n".join(lines) + "\n"


def _data_lines(result: FitResult, doc: dict[str, Any]) -> list[str]:
    data = result.data
    lines = [
        "## Data",
        "",
        f"Read from {', '.join(f'`{s}`' for s in result.sources)}: {doc['episodes']} episodes, "
        f"{doc['steps']} steps, {len(data.participants)} participant(s) "
        f"(read in {result.seconds.get('read', 0):.0f} s).",
        "",
        "| participant | " + " | ".join(MODES) + " |",
        "|---|" + "---|" * len(MODES),
    ]
    for p, cells in doc["participants"].items():
        row = [
            f"{cells[m]['episodes']} ep, {cells[m]['steps']} steps" if m in cells else "-"
            for m in MODES
        ]
        lines.append(f"| {p} | " + " | ".join(row) + " |")
    lines.append("")
    if data.logs:
        sources = sorted({log.belief_source for log in data.logs})
        said = {
            "log": "from the log",
            "replayed": "replayed by the project's assistance core on the log's positions "
            "and commands",
            "none": "none (the goals are not known)",
        }
        periods = sorted({log.period_s for log in data.logs})
        no_goal = [log for log in data.logs if not log.goal_names]
        lines += [
            f"{len(data.logs)} episode(s) are robot logs without MuJoCo state "
            f"(`robosuite_sa.fit.logs`), sampled every {', '.join(f'{p:g}' for p in periods)} s "
            f"and resampled to 20 Hz, the model's control rate, for the fit (every "
            f"{round(0.05 / periods[0])}th sample: the Boltzmann model takes each step as an "
            "independent choice, a thumb holds its push for seconds). The belief shown: "
            + "; ".join(
                f"{said[s]} ({sum(log.belief_source == s for log in data.logs)} episodes)"
                for s in sources
            )
            + ". The goals are where the log's belief was inferred over; k = the arm's speed "
            "per unit of stick / 20 Hz "
            f"({', '.join(sorted({f'{log.speed_per_unit:g}' for log in data.logs}))} m/s).",
            "",
        ]
        if no_goal:
            lines += [
                f"Goals not known for {len(no_goal)} episode(s) "
                f"({', '.join(sorted({log.participant for log in no_goal}))}): they count in "
                "what needs no goal (the thumb's fit) and are left out of the rest.",
                "",
            ]
    if data.skipped:
        lines += [f"**{len(data.skipped)} episode(s) skipped**, each with its reason:", ""]
        lines += [f"- `{s.where}`: {s.reason}" for s in data.skipped]
    else:
        lines.append("No episode was skipped.")
    lines.append("")
    return lines


def _communication_lines(result: FitResult, doc: dict[str, Any]) -> list[str]:
    eff = result.communication
    lines = [
        "## 1. The communication effect",
        "",
        "![communication effect](communication_effect.png)",
        "",
        "Per step: *let go* is no input by the study's count (`robosuite_sa.study.metrics`); "
        "*push against* is an input the arbitration reads as against the robot "
        "(`assist.model.opposes`); *steer* any other input. The belief is the one shown before "
        "the step (`collection.demo_playback.hud_at`); in teleop and learning it was not shown. "
        f"Bands and intervals: 95 % bootstrap over participants ({eff.resamples} resamples). "
        "Every cell's steps and participants are in `communication_effect.csv`.",
        "",
        "The effect in one number per mode: the probability while the shown leader is one's own "
        "goal at a belief of at least 0.6, minus the probability while another goal leads.",
        "",
        "| mode | belief shown | steps (own leads >= 0.6 / another leads) | Δ P(let go) [95 % CI] "
        "| Δ P(push against) [95 % CI] | steps left out |",
        "|---|---|---|---|---|---|",
    ]
    for mode in eff.modes:
        c = doc["communication"]["contrasts"][mode]
        g, a = c["let go"], c["push against"]
        lines.append(
            f"| {mode} | {'yes' if mode in INTERFACE_MODES else 'no'} | "
            f"{g['steps_right']} / {g['steps_wrong']} | {_f(g['difference'])} "
            f"[{_f(g['ci_low'])}, {_f(g['ci_high'])}] | {_f(a['difference'])} "
            f"[{_f(a['ci_low'])}, {_f(a['ci_high'])}] | {eff.left_out.get(mode, 0)} |"
        )
    lines += [
        "",
        f"Bins of the shown belief: {', '.join(_f(float(b), 2) for b in BINS)}; "
        f"actions: {', '.join(ACTIONS)}.",
        "",
    ]
    return lines


def _beta_lines(result: FitResult) -> list[str]:
    lines = [
        "## 2. β under each human model",
        "",
        "![beta](beta.png)",
        "",
        "Maximum likelihood per participant and mode (and pooled over participants) of the "
        "paper's Boltzmann model with a release atom (docs/fit.md): `|u|` is the cost "
        "without communication, `b(θ)|u|` with it, *aligned* the robot's own reading in the "
        "aligned mode (letting go through the normaliser of `b(θ)|u|`, a push by `|u|` plus the "
        "belief shown times its part that another goal explains better). β in 1/m (the "
        "assistance uses 60); the interval is the 95 % profile likelihood; P(let go) is the "
        "fitted atom of `|u|` at the median step; *held-out* is the log-likelihood per step of "
        "`b(θ)|u|` minus `|u|` on episodes left out of the fit (each episode in turn), > 0 "
        "where `b(θ)|u|` explains them better.",
        "",
        "| participant | mode | steps (let go) | β, \\|u\\| [95 %] | β, b(θ)\\|u\\| [95 %] "
        "| β, aligned [95 %] | P(let go) | LL \\|u\\| | LL b(θ)\\|u\\| | LL aligned "
        "| held-out Δ (episodes) |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for f in result.human_models:
        e, b = f.fits["effort"], f.fits["belief"]
        a = f.fits.get("aligned")
        beta_a = "-" if a is None else f"{_f(a.beta)} {_interval(a.beta_low, a.beta_high)}"
        ll_a = "-" if a is None else _f(a.log_likelihood, 1)
        lines.append(
            f"| {f.participant} | {f.mode} | {e.steps} ({e.releases}) | {_f(e.beta)} "
            f"{_interval(e.beta_low, e.beta_high)} | {_f(b.beta)} "
            f"{_interval(b.beta_low, b.beta_high)} | {beta_a} | {_f(e.release_probability)} | "
            f"{_f(e.log_likelihood, 1)} | {_f(b.log_likelihood, 1)} | {ll_a} | "
            f"{_f(f.held_out_difference(), 3)} ({len(f.held_out)}) |"
        )
    left = sum(f.left_out for f in result.human_models if f.participant != POOLED)
    lines += ["", f"Steps left out of the likelihood (own goal not among those shown): {left}.", ""]
    return lines


def _hypothesis_lines(h: dict[str, Any]) -> list[str]:
    lines = [
        "## The paper's hypothesis, on held-out episodes",
        "",
        "![held out](held_out.png)",
        "",
        "`d_with`, `d_without`: held-out log-likelihood of `b(θ)|u|` minus `|u|`, nats per step, "
        "over the episodes with the interface (communication, aligned) and without it (teleop, "
        "learning). The hypothesis: `d_with > 0`, `d_without < 0`.",
        "",
        "| participant | d_with (episodes, b(θ)\\|u\\| better) | d_without (episodes, b(θ)\\|u\\| "
        "better) |",
        "|---|---|---|",
    ]
    for r in h["participants"]:
        lines.append(
            f"| {r['participant']} | {_f(r.get('d_with'), 4)} ({r.get('episodes_with', 0)}, "
            f"{r.get('episodes_with_belief_better', 0)}) | {_f(r.get('d_without'), 4)} "
            f"({r.get('episodes_without', 0)}, {r.get('episodes_without_belief_better', 0)}) |"
        )
    w, n, pr = h["with"], h["without"], h["paired"]
    lines += [
        "",
        "| test | n | mean | t | p (t-test) | p (Wilcoxon) |",
        "|---|---|---|---|---|---|",
        f"| d_with against 0 | {w['n']} | {_f(w['mean'], 4)} | {_f(w['t_test']['t'])} | "
        f"{_p(w['t_test']['p'])} | {_p(w['wilcoxon']['p'])} |",
        f"| d_without against 0 | {n['n']} | {_f(n['mean'], 4)} | {_f(n['t_test']['t'])} | "
        f"{_p(n['t_test']['p'])} | {_p(n['wilcoxon']['p'])} |",
        f"| d_with against d_without (paired) | {pr['n']} | {_f(pr['t_test']['mean_diff'], 4)} | "
        f"{_f(pr['t_test']['t'])} | {_p(pr['t_test']['p'])} | {_p(pr['wilcoxon']['p'])} |",
        "",
        f"**Supported: {'yes' if h['supported'] else 'no'}** (both one-sample tests at p < 0.05 in "
        "the hypothesis' direction, and d_with above d_without).",
        "",
    ]
    return lines


def _across_lines(rows: list[dict[str, Any]]) -> list[str]:
    """The held-out comparison across participants (``human_model.model_comparison``)."""
    if not rows:
        return []
    lines = [
        "## The human models on episodes no fit has seen",
        "",
        "Each episode is held out in turn; every model is fitted (β and the release atom) on "
        "every other episode of its mode, whoever's, and scores the held-out episode "
        "(log-likelihood per step, nats, step-weighted over the held-out episodes; higher is "
        "better). This needs no second episode of the same person in the same mode, which a "
        "real study rarely has. *aligned* is the robot's reading now (a push counts against "
        "the goal shown by its part that another goal explains better, issue 33), *away* the "
        "reading before it (only the part pointing away from the goal).",
        "",
        "| mode | participant | episodes (steps) | \\|u\\| | b(θ)\\|u\\| − \\|u\\| "
        "| aligned − \\|u\\| | away − \\|u\\| "
        "| episodes best: \\|u\\| / b(θ)\\|u\\| / aligned / away |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r['mode']} | {r['participant']} | {r['episodes']} ({r['steps']}) | "
            f"{_f(r['effort_per_step'], 4)} | {_f(r.get('belief_minus_effort'), 4)} | "
            f"{_f(r.get('aligned_minus_effort'), 4)} | {_f(r.get('away_minus_effort'), 4)} | "
            f"{r.get('effort_best_episodes', 0)} / {r.get('belief_best_episodes', 0)} / "
            f"{r.get('aligned_best_episodes', 0)} / {r.get('away_best_episodes', 0)} |"
        )
    lines.append("")
    return lines


def _operator_lines(result: FitResult) -> list[str]:
    names = [
        "rationality",
        "reaction_delay_s",
        "effort",
        "smoothing_s",
        "release_threshold",
        "take_over_distance",
        "intervene_margin",
        "intervene_gain",
        "motion_trust",
        "motion_margin",
        "motion_window_s",
        "motion_attribution",
    ]
    lines = [
        "## 3. Participants fitted for simulation",
        "",
        "`participants.json` holds them; `robosuite-sa-study study2 --participants-from "
        "participants.json` runs them (fields not fitted are drawn from "
        "`ParticipantDistribution` as for the study's own participants). How each is fitted "
        "and which data identify it: docs/fit.md.",
        "",
        "| participant | " + " | ".join(n.replace("_", " ") for n in names) + " |",
        "|---|" + "---|" * len(names),
    ]
    for f in result.operators:
        entry = f.participant_entry()
        cells = [_f(entry.fitted[n], 3) if n in entry.fitted else "drawn" for n in names]
        lines.append(f"| {f.participant} | " + " | ".join(cells) + " |")
    lines += ["", "What could not be fitted, and why:", ""]
    for f in result.operators:
        entry = f.participant_entry()
        missing = [n for n in entry.drawn]
        if missing:
            why = "; ".join(f"{n}: {entry.notes.get(n, '')}" for n in missing)
            lines.append(f"- {f.participant}: {why}")
    truth = _truth_lines(result)
    if truth:
        lines += ["", *truth]
    lines.append("")
    return lines


def _truth_lines(result: FitResult) -> list[str]:
    """Where the files carry the simulated participants' parameters: fit against truth."""
    truths = {}
    for e in result.data.episodes:
        if e.operator_params is not None:
            truths.setdefault(e.participant, e.operator_params)
    if not truths:
        return []
    names = sorted({n for f in result.operators for n in f.fitted})
    lines = [
        "The files say the simulated participants' true parameters (`--record`): "
        "the error of every fitted one (fit minus truth; reaction delay in control steps, as the "
        "operator rounds it).",
        "",
        "| parameter | median abs error | worst abs error | participants |",
        "|---|---|---|---|",
    ]
    for n in names:
        errs = []
        for f in result.operators:
            if f.participant in truths and n in f.fitted:
                t = truths[f.participant][n]
                if n == "reaction_delay_s":
                    freq = next(e.control_freq for e in result.data.episodes)
                    errs.append(abs(round(f.fitted[n] * freq) - round(t * freq)))
                else:
                    errs.append(abs(f.fitted[n] - t))
        if errs:
            label = f"{n} (pinned, not fitted)" if n == "deadzone_compensation" else n
            lines.append(
                f"| {label} | {_f(float(np.median(errs)))} | {_f(float(np.max(errs)))} "
                f"| {len(errs)} |"
            )
    return lines
