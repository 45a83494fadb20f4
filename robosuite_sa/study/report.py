"""A study's outputs: the episode CSV, a JSON summary, the figures and a markdown report.

The report puts the results beside the paper's and says, test by test, whether they agree:
``agrees`` (same direction, p < 0.05), ``same direction, not significant`` or ``disagrees``
(the opposite direction).
"""

from __future__ import annotations

import csv
import json
import math
import platform
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from robosuite_sa.study.plots import magnitude_profiles, plot_inputs, plot_magnitude_over_time
from robosuite_sa.study.runner import StudyResult
from robosuite_sa.study.stats import paired_tests

__all__ = ["PAPER", "agreement", "write_csv", "write_outputs"]

#: The paper's headline tests on total inputs (fewer inputs with the first method).
PAPER: dict[str, list[dict[str, Any]]] = {
    "study2": [
        {"group": "Seasoning", "fewer": "aligned", "t": 4.106, "df": 11, "p": "< 0.001"},
        {"group": "Drink", "fewer": "aligned", "t": 5.806, "df": 11, "p": "< 0.001"},
        {"group": "Utensil", "fewer": "aligned", "t": 9.636, "df": 11, "p": "< 0.001"},
    ],
    "study1": [
        {"group": "all layouts", "fewer": "communication", "t": 2.986, "df": 29, "p": "< 0.005"},
    ],
}

METRICS = (
    "total_inputs",
    "input_magnitude",
    "task_time_s",
    "success",
    "path_length_m",
    "robot_led_share",
    "belief_accuracy",
    "top_goal_accuracy",
    "release_share",
    "intervene_share",
)


def write_csv(rows: Sequence[dict[str, Any]], path: Path) -> Path:
    """Every episode, one row each, columns in the rows' own order."""
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=list(rows[0]) if rows else [], lineterminator="\n")
        writer.writeheader()
        for r in rows:
            writer.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in r.items()})
    return path


def agreement(fewer_with: str, test: dict[str, Any]) -> str:
    """Whether ``test`` (of ``a`` against ``b``) agrees that ``fewer_with`` needs fewer inputs."""
    diff = test["mean_diff"] if test["a"] == fewer_with else -test["mean_diff"]
    p = test["p"]
    if not math.isfinite(diff) or diff == 0:
        return "no difference"
    if diff > 0:
        return "disagrees" + (" (significant)" if p < 0.05 else " (not significant)")
    return "agrees" if p < 0.05 else "same direction, not significant"


def _f(x: Any, nd: int = 3) -> str:
    if isinstance(x, float):
        if math.isnan(x):
            return "nan"
        if abs(x) < 1e-3 and x != 0:
            return f"{x:.1e}"
        return f"{x:.{nd}f}"
    return str(x)


def _summary(rows: Sequence[dict[str, Any]], group: str, modes: Sequence[str]) -> list[dict]:
    out = []
    groups = list(dict.fromkeys(str(r[group]) for r in rows))
    for g in groups:
        for m in modes:
            sel = [r for r in rows if str(r[group]) == g and r["mode"] == m]
            if not sel:
                continue
            entry: dict[str, Any] = {group: g, "mode": m, "n": len(sel)}
            for metric in METRICS:
                v = np.array([float(r[metric]) for r in sel])
                entry[metric] = {
                    "mean": float(v.mean()),
                    "sem": float(v.std(ddof=1) / math.sqrt(v.size)) if v.size > 1 else 0.0,
                }
            out.append(entry)
    return out


def _tests_for(result: StudyResult) -> tuple[list[dict[str, Any]], str]:
    rows, spec = result.rows, result.spec
    modes = list(spec.modes)
    # the paper's proposed method first, so t < 0 reads "fewer inputs with it"
    preferred = [m for m in ("aligned", "communication", "learning", "teleop") if m in modes]
    tests = paired_tests(rows, metric="total_inputs", group="task", modes=preferred)
    group = "task"
    if len({r["condition"] for r in rows}) > len({r["task"] for r in rows}):
        group = "condition"
        tests = paired_tests(
            rows,
            metric="total_inputs",
            group="task",
            key=("participant", "condition"),
            modes=preferred,
        )
        tests += paired_tests(rows, metric="total_inputs", group="condition", modes=preferred)
        for t in tests:
            t.setdefault("condition", t.get("task"))
    return tests, group


def write_outputs(result: StudyResult, out: Path) -> dict[str, Path]:
    """Write the CSV, the JSON summary, both figures and the report into ``out``."""
    out.mkdir(parents=True, exist_ok=True)
    spec, rows = result.spec, result.rows
    modes = list(spec.modes)
    tests, group = _tests_for(result)
    groups = list(dict.fromkeys(str(r[group]) for r in rows))
    paths = {"csv": write_csv(rows, out / "episodes.csv")}
    paths["inputs_png"] = plot_inputs(
        rows, out / "total_inputs.png", groups=groups, modes=modes, group=group
    )
    profiles = magnitude_profiles(rows, result.traces, group=group)
    paths["magnitude_png"] = plot_magnitude_over_time(
        profiles, out / "input_magnitude_over_time.png", groups=groups, modes=modes
    )
    summary = {
        "study": spec.name,
        "participants": spec.participants,
        "conditions": [c.label for c in spec.conditions],
        "modes": modes,
        "seed": spec.seed,
        "horizon": spec.horizon,
        "preset": spec.preset,
        "episodes": len(rows),
        "workers": result.workers,
        "wall_time_s": result.wall_time_s,
        "python": platform.python_version(),
        "summary": _summary(rows, group, modes),
        "tests": tests,
        "paper": PAPER.get(spec.name, []),
        "participant_params": [p.to_dict() for p in result.participants],
    }
    paths["json"] = out / "summary.json"
    paths["json"].write_text(json.dumps(summary, indent=1, default=float) + "\n")
    paths["report"] = out / "report.md"
    paths["report"].write_text(render_report(result, tests, group, summary))
    return paths


def render_report(
    result: StudyResult, tests: list[dict[str, Any]], group: str, summary: dict[str, Any]
) -> str:
    """The markdown report: setup, headline table, tests beside the paper's, other metrics."""
    spec, rows = result.spec, result.rows
    lines = [
        f"# {spec.name}: simulated participants",
        "",
        f"{spec.participants} simulated participants x {len(spec.conditions)} task variant(s) "
        f"x {len(spec.modes)} modes ({', '.join(spec.modes)}), paired, in randomised order; "
        f"seed {spec.seed}, horizon {spec.horizon} steps, preset `{spec.preset}`; "
        f"{len(rows)} episodes in {result.wall_time_s / 60:.1f} min with {result.workers} "
        "worker(s). Operator model and its assumptions: docs/study.md.",
        "",
        "## Total inputs (mean +- SEM) and success",
        "",
        "| " + group + " | mode | total inputs | success | task time (s) | release share "
        "| belief in intended |",
        "|---|---|---|---|---|---|---|",
    ]
    for e in summary["summary"]:
        lines.append(
            f"| {e[group]} | {e['mode']} | {e['total_inputs']['mean']:.0f} +- "
            f"{e['total_inputs']['sem']:.0f} | {e['success']['mean']:.0%} | "
            f"{e['task_time_s']['mean']:.1f} | {e['release_share']['mean']:.2f} | "
            f"{e['belief_accuracy']['mean']:.2f} |"
        )
    lines += [
        "",
        "## Paired t-tests on total inputs (t < 0: fewer inputs with the first mode)",
        "",
        f"| {group} | a vs b | n | mean a | mean b | t | df | p | Cohen's d_z |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for t in tests:
        g = t.get(group, t.get("task"))
        lines.append(
            f"| {g} | {t['a']} vs {t['b']} | {t['n']} | {_f(t['mean_a'], 0)} | "
            f"{_f(t['mean_b'], 0)} | {_f(t['t'])} | {t['df']} | {_f(t['p'])} | "
            f"{_f(t['cohens_dz'], 2)} |"
        )
    lines += ["", "## Beside the paper", ""]
    paper = PAPER.get(spec.name, [])
    if not paper:
        lines.append("The paper has no matching study.")
    for ref in paper:
        fewer = ref["fewer"]
        task = "ReachCube" if ref["group"] == "all layouts" else ref["group"]
        for t in tests:
            if t.get("task") != task or fewer not in (t["a"], t["b"]):
                continue
            other = t["b"] if t["a"] == fewer else t["a"]
            sign = -1.0 if t["a"] == fewer else 1.0  # as the paper: t of (other - fewer)
            m_fewer = t["mean_a"] if t["a"] == fewer else t["mean_b"]
            m_other = t["mean_b"] if t["a"] == fewer else t["mean_a"]
            lines.append(
                f"- **{ref['group']}**, {fewer} vs {other}: paper t({ref['df']}) = {ref['t']}, "
                f"p {ref['p']}, fewer inputs with {fewer}. Here t({t['df']}) = "
                f"{_f(sign * t['t'])} ({other} minus {fewer}), p = {_f(t['p'])}, mean inputs "
                f"{_f(m_fewer, 0)} with {fewer} vs {_f(m_other, 0)} with {other}: "
                f"**{agreement(fewer, t)}**."
            )
    lines += [
        "",
        "The paper does not say which baseline its Study 2 t-tests compare against; both are",
        "listed. Figures: `total_inputs.png` (like the paper's Fig. 4 left) and",
        "`input_magnitude_over_time.png` (like its Fig. 3 right). Every episode is in",
        "`episodes.csv`; the numbers above are in `summary.json`.",
        "",
    ]
    return "\n".join(lines)
