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

__all__ = ["PAPER", "agreement", "claims", "write_csv", "write_outputs"]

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


def write_outputs(result: StudyResult, out: Path) -> dict[str, Path]:
    """Write the CSV, the JSON summary, both figures and the report into ``out``."""
    out.mkdir(parents=True, exist_ok=True)
    spec, rows = result.spec, result.rows
    modes = list(spec.modes)
    tests, group = _tests_for(result)
    tests_completed, _ = _tests_for(result, completed_only=True)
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
        "tests_completed_by_both": tests_completed,
        "claims": claims(_summary(rows, group, modes), tests_completed, group),
        "paper": PAPER.get(spec.name, []),
        "participant_params": [p.to_dict() for p in result.participants],
    }
    paths["json"] = out / "summary.json"
    paths["json"].write_text(json.dumps(summary, indent=1, default=float) + "\n")
    paths["report"] = out / "report.md"
    paths["report"].write_text(render_report(result, tests, group, summary, tests_completed))
    return paths


def claims(
    summary: Sequence[dict[str, Any]], tests_completed: Sequence[dict[str, Any]], group: str
) -> list[dict[str, Any]]:
    """Issue 11's questions, answered per group from the summary and the tests.

    Per group (task or layout): does every assisted mode succeed at least as often as
    ``teleop``; on the episodes completed by both, does every assisted mode need fewer inputs
    than teleop, and ``aligned`` at least 30 % fewer; does ``aligned`` need the fewest inputs
    of the assisted modes, with p < 0.01 against each (paired t-test on completed pairs).
    Answers are ``True``, ``False`` or ``None`` (a mode is missing, or no pairs).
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
        finite = [v for v in fewer.values() if math.isfinite(v)]
        entry["fewer_inputs_than_teleop"] = all(v > 0 for v in finite) if finite else None
        if "aligned" in fewer and math.isfinite(fewer["aligned"]):
            entry["aligned_30pct_fewer"] = fewer["aligned"] >= 0.30
        others = [m for m in assisted if m != "aligned"]
        if "aligned" in assisted and others:
            entry["aligned_fewest_p01"] = all(
                _aligned_fewer_p01(_find_test(tests_completed, group, g, m)) for m in others
            )
        out.append(entry)
    return out


def _inputs_saved(both: dict[str, Any]) -> float:
    """The share of teleop's inputs a mode saves on the episodes both completed (nan: none)."""
    mine, ref = both["total_inputs"]["mean"], both["total_inputs_teleop"]["mean"]
    return (1.0 - mine / ref) if both["n"] and ref > 0 else math.nan


def _find_test(
    tests: Sequence[dict[str, Any]], group: str, g: str, other: str
) -> dict[str, Any] | None:
    """The test of ``aligned`` against ``other`` in group ``g``, in either order, if any."""
    return next(
        (
            t
            for t in tests
            if str(t.get(group, t.get("task"))) == g and {t["a"], t["b"]} == {"aligned", other}
        ),
        None,
    )


def _aligned_fewer_p01(test: dict[str, Any] | None) -> bool:
    """Whether ``test`` says ``aligned`` needs fewer inputs, with p < 0.01."""
    if test is None or not math.isfinite(test["p"]):
        return False
    diff = test["mean_diff"] if test["a"] == "aligned" else -test["mean_diff"]
    return diff < 0 and test["p"] < 0.01


def _yes(x: Any) -> str:
    return {True: "yes", False: "**no**", None: "n/a"}.get(x, str(x))


def _tests_table(tests: Sequence[dict[str, Any]], group: str) -> list[str]:
    lines = [
        f"| {group} | a vs b | n | mean a | mean b | t | df | p | Cohen's d_z | Wilcoxon W | p |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for t in tests:
        g = t.get(group, t.get("task"))
        lines.append(
            f"| {g} | {t['a']} vs {t['b']} | {t['n']} | {_f(t['mean_a'], 0)} | "
            f"{_f(t['mean_b'], 0)} | {_f(t['t'])} | {t['df']} | {_f(t['p'])} | "
            f"{_f(t['cohens_dz'], 2)} | {_f(t['w'], 1)} | {_f(t['p_wilcoxon'])} |"
        )
    return lines


def render_report(
    result: StudyResult,
    tests: list[dict[str, Any]],
    group: str,
    summary: dict[str, Any],
    tests_completed: list[dict[str, Any]] | None = None,
) -> str:
    """The markdown report: setup, success and effort against teleop, tests, the paper."""
    lines = [*_setup_lines(result), *_summary_table(summary["summary"], group)]
    if summary.get("claims"):
        lines += _claims_table(summary["claims"], group)
    lines += [
        "",
        "## Paired tests on total inputs, all episodes (t < 0: fewer with the first mode)",
        "",
        "A failed episode runs to the horizon, so these mix effort and failure.",
        "",
        *_tests_table(tests, group),
    ]
    if tests_completed is not None:
        lines += [
            "",
            "## Paired tests on total inputs, episodes completed by both modes",
            "",
            *_tests_table(tests_completed, group),
        ]
    lines += ["", "## Beside the paper", ""]
    lines += _paper_lines(result.spec.name, tests, group)
    lines += [
        "",
        "The paper does not say which baseline its Study 2 t-tests compare against; both are",
        "listed. Figures: `total_inputs.png` (like the paper's Fig. 4 left) and",
        "`input_magnitude_over_time.png` (like its Fig. 3 right). Every episode is in",
        "`episodes.csv`; the numbers above are in `summary.json`.",
        "",
    ]
    return "\n".join(lines)


def _setup_lines(result: StudyResult) -> list[str]:
    """The report's title and the paragraph saying what ran."""
    spec = result.spec
    return [
        f"# {spec.name}: simulated participants",
        "",
        f"{spec.participants} simulated participants x {len(spec.conditions)} task variant(s) "
        f"x {len(spec.modes)} modes ({', '.join(spec.modes)}), paired, in randomised order; "
        f"seed {spec.seed}, horizon {spec.horizon} steps, preset `{spec.preset}`; "
        f"{len(result.rows)} episodes in {result.wall_time_s / 60:.1f} min with "
        f"{result.workers} worker(s). Operator model and its assumptions: docs/study.md.",
    ]


def _summary_table(summary: Sequence[dict[str, Any]], group: str) -> list[str]:
    """Success, and inputs and time on completed episodes, per group and mode."""
    lines = [
        "",
        "## Success, and effort on completed episodes",
        "",
        "Inputs: total user inputs (the stick sampled every 0.02 s), mean +- SEM. *Completed*: "
        "over the episodes this mode completed. *Both with teleop*: over the episodes that this "
        "mode and `teleop` both completed (same participant and condition), this mode's mean "
        "beside teleop's.",
        "",
        f"| {group} | mode | success | inputs (all) | inputs (completed) | time (s, completed) "
        "| n both | inputs: mode / teleop | time: mode / teleop |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for e in summary:
        c, b = e["completed"], e["both_with_teleop"]
        lines.append(
            f"| {e[group]} | {e['mode']} | {e['successes']}/{e['n']} | "
            f"{e['total_inputs']['mean']:.0f} +- {e['total_inputs']['sem']:.0f} | "
            f"{_f(c['total_inputs']['mean'], 0)} +- {_f(c['total_inputs']['sem'], 0)} | "
            f"{_f(c['task_time_s']['mean'], 1)} | {b['n']} | "
            f"{_f(b['total_inputs']['mean'], 0)} / {_f(b['total_inputs_teleop']['mean'], 0)} | "
            f"{_f(b['task_time_s']['mean'], 1)} / {_f(b['task_time_s_teleop']['mean'], 1)} |"
        )
    return lines


def _claims_table(answers: Sequence[dict[str, Any]], group: str) -> list[str]:
    """The answers of :func:`claims`, one row per group."""
    lines = [
        "",
        "## Does the assistance help? (issue 11's targets)",
        "",
        f"| {group} | success >= teleop (every assisted mode) | fewer inputs than teleop "
        "(completed by both) | inputs saved vs teleop | aligned >= 30 % fewer | aligned "
        "fewest, p < 0.01 vs each |",
        "|---|---|---|---|---|---|",
    ]
    for c in answers:
        saved = c.get("inputs_saved_vs_teleop", {})
        saved_s = ", ".join(f"{m} {_f(100 * v, 0)} %" for m, v in saved.items()) or "n/a"
        lines.append(
            f"| {c[group]} | {_yes(c.get('success_at_least_teleop'))} | "
            f"{_yes(c.get('fewer_inputs_than_teleop'))} | {saved_s} | "
            f"{_yes(c.get('aligned_30pct_fewer'))} | {_yes(c.get('aligned_fewest_p01'))} |"
        )
    return lines


def _paper_lines(study: str, tests: Sequence[dict[str, Any]], group: str) -> list[str]:
    """Each of the paper's tests for ``study`` beside ours, and whether they agree."""
    paper = PAPER.get(study, [])
    if not paper:
        return ["The paper has no matching study."]
    lines = []
    for ref in paper:
        fewer = ref["fewer"]
        task = "ReachCube" if ref["group"] == "all layouts" else ref["group"]
        for t in tests:
            if (
                t.get("task") != task
                or fewer not in (t["a"], t["b"])
                or "teleop" in (t["a"], t["b"])
            ):
                continue
            if group == "condition" and t.get("condition") != t.get("task"):
                continue  # the pooled test only, as the paper's
            lines.append(_paper_line(ref, t))
    return lines


def _paper_line(ref: dict[str, Any], t: dict[str, Any]) -> str:
    """One of the paper's tests (``ref``) and ours (``t``) on the same pair of modes."""
    fewer = ref["fewer"]
    other = t["b"] if t["a"] == fewer else t["a"]
    sign = -1.0 if t["a"] == fewer else 1.0  # as the paper: t of (other - fewer)
    m_fewer = t["mean_a"] if t["a"] == fewer else t["mean_b"]
    m_other = t["mean_b"] if t["a"] == fewer else t["mean_a"]
    return (
        f"- **{ref['group']}**, {fewer} vs {other}: paper t({ref['df']}) = {ref['t']}, "
        f"p {ref['p']}, fewer inputs with {fewer}. Here t({t['df']}) = "
        f"{_f(sign * t['t'])} ({other} minus {fewer}), p = {_f(t['p'])} "
        f"(Wilcoxon p = {_f(t['p_wilcoxon'])}), mean inputs "
        f"{_f(m_fewer, 0)} with {fewer} vs {_f(m_other, 0)} with {other}: "
        f"**{agreement(fewer, t)}**."
    )
