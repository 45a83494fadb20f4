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
from robosuite_sa.study.provenance import environment
from robosuite_sa.study.report_md import PAPER, agreement, render_report
from robosuite_sa.study.runner import StudyResult
from robosuite_sa.study.stats import paired_tests

__all__ = ["PAPER", "agreement", "claims", "write_csv", "write_outputs"]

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


def _pair_key(r: dict[str, Any]) -> tuple[Any, Any]:
    return (r["participant"], r["condition"])


def _mean_sem(values: Sequence[float]) -> dict[str, float]:
    v = np.asarray(values, dtype=np.float64)
    if v.size == 0:
        return {"mean": math.nan, "sem": math.nan}
    sem = float(v.std(ddof=1) / math.sqrt(v.size)) if v.size > 1 else 0.0
    return {"mean": float(v.mean()), "sem": sem}


def _summary(rows: Sequence[dict[str, Any]], group: str, modes: Sequence[str]) -> list[dict]:
    """Per group and mode: every metric's mean and SEM over all episodes; inputs and time
    over the completed episodes; and over the episodes completed by both it and ``teleop``
    (paired on participant and condition), beside teleop's."""
    out = []
    groups = list(dict.fromkeys(str(r[group]) for r in rows))
    for g in groups:
        in_group = [r for r in rows if str(r[group]) == g]
        teleop = {_pair_key(r): r for r in in_group if r["mode"] == "teleop"}
        for m in modes:
            sel = [r for r in in_group if r["mode"] == m]
            if not sel:
                continue
            entry: dict[str, Any] = {group: g, "mode": m, "n": len(sel)}
            entry["successes"] = int(sum(bool(r["success"]) for r in sel))
            for metric in METRICS:
                entry[metric] = _mean_sem([float(r[metric]) for r in sel])
            done = [r for r in sel if r["success"]]
            entry["completed"] = {
                "n": len(done),
                "total_inputs": _mean_sem([float(r["total_inputs"]) for r in done]),
                "task_time_s": _mean_sem([float(r["task_time_s"]) for r in done]),
            }
            both = [r for r in done if teleop.get(_pair_key(r), {}).get("success")]
            ref = [teleop[_pair_key(r)] for r in both]
            entry["both_with_teleop"] = {
                "n": len(both),
                "total_inputs": _mean_sem([float(r["total_inputs"]) for r in both]),
                "total_inputs_teleop": _mean_sem([float(r["total_inputs"]) for r in ref]),
                "task_time_s": _mean_sem([float(r["task_time_s"]) for r in both]),
                "task_time_s_teleop": _mean_sem([float(r["task_time_s"]) for r in ref]),
            }
            out.append(entry)
    return out


def _tests_for(
    result: StudyResult, *, completed_only: bool = False
) -> tuple[list[dict[str, Any]], str]:
    rows, spec = result.rows, result.spec
    modes = list(spec.modes)
    # the paper's proposed method first, so t < 0 reads "fewer inputs with it"; teleop last
    preferred = [m for m in ("aligned", "communication", "learning", "teleop") if m in modes]
    kw: dict[str, Any] = {"metric": "total_inputs", "modes": preferred}
    kw["completed_only"] = completed_only
    tests = paired_tests(rows, group="task", **kw)
    group = "task"
    if len({r["condition"] for r in rows}) > len({r["task"] for r in rows}):
        group = "condition"
        tests = paired_tests(rows, group="task", key=("participant", "condition"), **kw)
        tests += paired_tests(rows, group="condition", **kw)
        for t in tests:
            t.setdefault("condition", t.get("task"))
    return tests, group


def write_outputs(
    result: StudyResult,
    out: Path,
    *,
    setup: Sequence[str] | None = None,
    extra: Sequence[str] = (),
    extra_summary: dict[str, Any] | None = None,
) -> dict[str, Path]:
    """Write the CSV, the JSON summary, both figures and the report into ``out``.

    Args:
        result: the study's rows and traces (a simulated study's, or people's sessions').
        out: the report's directory.
        setup: the report's title and setup paragraphs (default: a simulated study's).
        extra: more markdown at the report's end (the questionnaire of people's sessions).
        extra_summary: more keys of ``summary.json``.
    """
    out.mkdir(parents=True, exist_ok=True)
    spec, rows = result.spec, result.rows
    modes = list(spec.modes)
    tests, group = _tests_for(result)
    tests_completed, _ = _tests_for(result, completed_only=True)
    groups = list(dict.fromkeys(str(r[group]) for r in rows))
    summary_rows = _summary(rows, group, modes)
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
        "episodes_run": len(rows) if result.episodes_run is None else result.episodes_run,
        "python": platform.python_version(),
        "environment": environment(),
        "summary": summary_rows,
        "tests": tests,
        "tests_completed_by_both": tests_completed,
        "claims": claims(summary_rows, tests_completed, group),
        "paper": PAPER.get(spec.name, []),
        "participant_params": [p.to_dict() for p in result.participants],
        **(extra_summary or {}),
    }
    paths["json"] = out / "summary.json"
    paths["json"].write_text(json.dumps(summary, indent=1, default=float) + "\n")
    paths["report"] = out / "report.md"
    text = render_report(result, tests, group, summary, tests_completed, setup=setup)
    paths["report"].write_text(text + "".join(f"{line}\n" for line in extra))
    return paths


def claims(
    summary: Sequence[dict[str, Any]], tests_completed: Sequence[dict[str, Any]], group: str
) -> list[dict[str, Any]]:
    """Issue 11's questions, answered per group from the summary and the tests.

    Per group (task or layout): does every assisted mode succeed at least as often as
    ``teleop``; on the episodes completed by both, does every assisted mode need fewer inputs
    than teleop (means; the paired t-test's p beside, ``p_vs_teleop``), and ``aligned`` at
    least 30 % fewer; does ``aligned`` need the fewest inputs of the assisted modes, with
    p < 0.01 against each (paired t-test on completed pairs). Answers are ``True``, ``False``
    or ``None`` (a mode is missing, or no pairs).
    """
    out: list[dict[str, Any]] = []
    groups = list(dict.fromkeys(str(e[group]) for e in summary))
    for g in groups:
        by_mode = {e["mode"]: e for e in summary if str(e[group]) == g}
        assisted = [m for m in ("learning", "communication", "aligned") if m in by_mode]
        entry: dict[str, Any] = {group: g}
        tel = by_mode.get("teleop")
        if tel is None or not assisted:
            out.append(entry)
            continue
        rate = {m: by_mode[m]["successes"] / by_mode[m]["n"] for m in [*assisted, "teleop"]}
        entry["success_at_least_teleop"] = all(rate[m] >= rate["teleop"] for m in assisted)
        fewer = {m: _inputs_saved(by_mode[m]["both_with_teleop"]) for m in assisted}
        entry["inputs_saved_vs_teleop"] = fewer
        entry["p_vs_teleop"] = {
            m: float((_find_test(tests_completed, group, g, m, "teleop") or {}).get("p", math.nan))
            for m in assisted
        }
        finite = [v for v in fewer.values() if math.isfinite(v)]
        entry["fewer_inputs_than_teleop"] = all(v > 0 for v in finite) if finite else None
        if "aligned" in fewer and math.isfinite(fewer["aligned"]):
            entry["aligned_30pct_fewer"] = fewer["aligned"] >= 0.30
        others = [m for m in assisted if m != "aligned"]
        if "aligned" in assisted and others:
            entry["aligned_fewest_p01"] = all(
                _aligned_fewer_p01(_find_test(tests_completed, group, g, "aligned", m))
                for m in others
            )
        out.append(entry)
    return out


def _inputs_saved(both: dict[str, Any]) -> float:
    """The share of teleop's inputs a mode saves on the episodes both completed (nan: none)."""
    mine, ref = both["total_inputs"]["mean"], both["total_inputs_teleop"]["mean"]
    return (1.0 - mine / ref) if both["n"] and ref > 0 else math.nan


def _find_test(
    tests: Sequence[dict[str, Any]], group: str, g: str, mode: str, other: str
) -> dict[str, Any] | None:
    """The test of ``mode`` against ``other`` in group ``g``, in either order, if any."""
    return next(
        (
            t
            for t in tests
            if str(t.get(group, t.get("task"))) == g and {t["a"], t["b"]} == {mode, other}
        ),
        None,
    )


def _aligned_fewer_p01(test: dict[str, Any] | None) -> bool:
    """Whether ``test`` says ``aligned`` needs fewer inputs, with p < 0.01."""
    if test is None or not math.isfinite(test["p"]):
        return False
    diff = test["mean_diff"] if test["a"] == "aligned" else -test["mean_diff"]
    return diff < 0 and test["p"] < 0.01
