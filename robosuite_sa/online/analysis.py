"""The online study's export (one CSV row per answer) and its report.

The report is the paper's analysis of its online study: per participant, the share of
interactions in which they let the robot continue, with and without the interface; a paired
t-test and a Wilcoxon signed-rank test of with against without across participants (the paper
reports ``t(24) = 4.271, p < 0.005`` for 25 participants); a bar figure of the two means with
their standard errors and every participant's pair; and the Likert items' means. Participants
who failed the qualifying question or did not finish are listed and left out of the analysis.
"""

from __future__ import annotations

import csv
import io
import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from robosuite_sa.durable import write_text
from robosuite_sa.online.app import CONDITIONS, FIRST_ROUND_STEP
from robosuite_sa.online.store import DB_NAME, Answer, Store
from robosuite_sa.study.stats import paired_ttest, wilcoxon_signed_rank

__all__ = ["EXPORT_COLUMNS", "ParticipantSummary", "export_csv", "render_report", "summarise"]

EXPORT_COLUMNS = (
    "study",
    "participant",
    "step",
    "kind",
    "setting",
    "condition",
    "order",
    "choice",
    "let_go",
    "item",
    "value",
    "response_ms",
)


def _open(directory: str | Path) -> Store:
    d = Path(directory)
    if not (d / DB_NAME).is_file():
        raise FileNotFoundError(f"{d}: no online study here (no {DB_NAME})")
    return Store(d)


def export_csv(directories: list[Path], out: Path) -> int:
    """One row per answer of every study in ``directories`` into ``out``; the row count.

    ``order`` is the interaction's place in the participant's order (1-10); ``let_go`` is 1 if
    the participant let the robot continue, 0 if they steered (interactions only).
    """
    rows = []
    for directory in directories:
        for a in _open(directory).answers():
            order = a.step - FIRST_ROUND_STEP + 1 if a.kind == "interaction" else ""
            rows.append(
                {
                    "study": str(directory),
                    "participant": a.participant,
                    "step": a.step,
                    "kind": a.kind,
                    "setting": a.setting or "",
                    "condition": a.condition or "",
                    "order": order,
                    "choice": a.choice or "",
                    "let_go": int(a.choice == "continue") if a.kind == "interaction" else "",
                    "item": a.item,
                    "value": "" if a.value is None else a.value,
                    "response_ms": "" if a.response_ms is None else round(a.response_ms, 1),
                }
            )
    out.parent.mkdir(parents=True, exist_ok=True)
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=EXPORT_COLUMNS, lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    write_text(out, buffer.getvalue())
    return len(rows)


@dataclass(frozen=True)
class ParticipantSummary:
    """One participant's outcome: ``status`` ``analysed``, ``not qualified`` or ``not
    finished``; the let-go shares with and without the interface; the Likert answers."""

    study: str
    participant: int
    status: str
    interactions: int
    let_go_with: float
    let_go_without: float
    likert: dict[str, int]


def summarise(directories: list[Path], expected: int) -> list[ParticipantSummary]:
    """Every participant of every study, with their shares (``expected`` interactions make a
    finished participant)."""
    out = []
    for directory in directories:
        store = _open(directory)
        answers = store.answers()
        for p in store.participants():
            mine = [a for a in answers if a.participant == p.number]
            rounds = [a for a in mine if a.kind == "interaction"]
            likert = {a.item: int(a.value) for a in mine if a.kind == "questionnaire"}
            if p.qualified is False:
                status = "not qualified"
            elif len(rounds) < expected:
                status = "not finished"
            else:
                status = "analysed"
            out.append(
                ParticipantSummary(
                    str(directory),
                    p.number,
                    status,
                    len(rounds),
                    _share(rounds, CONDITIONS[0]),
                    _share(rounds, CONDITIONS[1]),
                    likert,
                )
            )
    return out


def _share(rounds: list[Answer], condition: str) -> float:
    picked = [a.choice == "continue" for a in rounds if a.condition == condition]
    return float(np.mean(picked)) if picked else math.nan


def _plot(analysed: list[ParticipantSummary], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    w = np.array([p.let_go_without for p in analysed])
    c = np.array([p.let_go_with for p in analysed])
    fig, ax = plt.subplots(figsize=(4.8, 4.0), dpi=120)
    means = [w.mean(), c.mean()]
    sems = [w.std(ddof=1) / math.sqrt(len(w)), c.std(ddof=1) / math.sqrt(len(c))]
    ax.bar([0, 1], means, yerr=sems, capsize=6, color=["#4c72b0", "#dd8452"], width=0.6)
    rng = np.random.default_rng(0)
    jitter = rng.uniform(-0.08, 0.08, len(w))
    for i in range(len(w)):
        ax.plot([0 + jitter[i], 1 + jitter[i]], [w[i], c[i]], color="#555", alpha=0.35, lw=0.8)
    ax.scatter(jitter, w, s=10, color="#222", zorder=3)
    ax.scatter(1 + jitter, c, s=10, color="#222", zorder=3)
    for x, m in zip([0, 1], means, strict=True):
        ax.text(x, 0.03, f"mean {m:.2f}", ha="center", fontsize=10, color="white", weight="bold")
    ax.set_xticks([0, 1], ["Without interface", "With interface"])
    ax.set_ylim(0, 1.1)
    ax.set_ylabel("share of rounds: let the robot continue")
    ax.set_title(f"Online study, {len(w)} participants", fontsize=11)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def render_report(directories: list[Path], out: Path, expected: int) -> dict[str, Any]:
    """Write ``report.md``, ``report.json`` and ``let_go.png`` into ``out``; the summary."""
    people = summarise(directories, expected)
    analysed = [p for p in people if p.status == "analysed"]
    out.mkdir(parents=True, exist_ok=True)
    summary: dict[str, Any] = {
        "participants": len(people),
        "analysed": len(analysed),
        "left_out": [
            {"study": p.study, "participant": p.participant, "status": p.status}
            for p in people
            if p.status != "analysed"
        ],
    }
    lines = ["# The online study", ""]
    lines.append(
        f"{len(people)} participant(s) in {', '.join(str(d) for d in directories)}; "
        f"{len(analysed)} analysed (finished all {expected} rounds and answered the "
        "qualifying question right)."
    )
    if analysed:
        w = [p.let_go_with for p in analysed]
        wo = [p.let_go_without for p in analysed]
        t = paired_ttest(w, wo)
        wx = wilcoxon_signed_rank(w, wo)
        summary.update(
            {
                "let_go_with": float(np.mean(w)),
                "let_go_without": float(np.mean(wo)),
                "ttest": t,
                "wilcoxon": wx,
            }
        )
        lines += [
            "",
            "## Letting the robot continue, with against without the interface",
            "",
            "![let go](let_go.png)",
            "",
            "| | without the interface | with the interface |",
            "|---|---|---|",
            f"| share of rounds let go, mean (SEM) | {np.mean(wo):.3f} ({_sem(wo):.3f}) | "
            f"{np.mean(w):.3f} ({_sem(w):.3f}) |",
            "",
            f"Paired t-test (with minus without): t({int(t['df'])}) = {t['t']:.3f}, "
            f"p = {t['p']:.3g}, mean difference {t['mean_diff']:.3f}, Cohen's d_z = "
            f"{t['cohens_dz']:.2f}. Wilcoxon signed-rank: W = {wx['w']:.1f}, p = {wx['p']:.3g} "
            f"({int(wx['n_nonzero'])} non-zero differences). The paper: t(24) = 4.271, "
            "p < 0.005, more letting go with the interface.",
        ]
        if len(analysed) >= 2:
            _plot(analysed, out / "let_go.png")
        items = sorted({k for p in analysed for k in p.likert})
        if items:
            lines += [
                "",
                "## The questionnaire",
                "",
                "| item | n | mean | SD |",
                "|---|---|---|---|",
            ]
            summary["likert"] = {}
            for item in items:
                v = [p.likert[item] for p in analysed if item in p.likert]
                sd = float(np.std(v, ddof=1)) if len(v) > 1 else math.nan
                summary["likert"][item] = {"n": len(v), "mean": float(np.mean(v)), "sd": sd}
                lines.append(f"| {item} | {len(v)} | {np.mean(v):.2f} | {sd:.2f} |")
    lines += [
        "",
        "## Every participant",
        "",
        "| study | participant | status | rounds | let go with | let go without |",
        "|---|---|---|---|---|---|",
    ]
    for p in people:
        lines.append(
            f"| {p.study} | {p.participant} | {p.status} | {p.interactions} | "
            f"{_fmt(p.let_go_with)} | {_fmt(p.let_go_without)} |"
        )
    write_text(out / "report.md", "\n".join(lines) + "\n")
    write_text(out / "report.json", json.dumps(summary, indent=1, default=_plain) + "\n")
    return summary


def _sem(values: list[float]) -> float:
    return float(np.std(values, ddof=1) / math.sqrt(len(values))) if len(values) > 1 else math.nan


def _fmt(value: float) -> str:
    return "-" if not math.isfinite(value) else f"{value:.2f}"


def _plain(value: Any) -> Any:
    if isinstance(value, np.generic):
        return value.item()
    raise TypeError(f"not JSON: {value!r}")
