"""A study's ``report.md``: the setup, success and effort against teleop, the paired tests
and the results beside the paper's, test by test, with whether they agree."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

from robosuite_sa.study.provenance import environment

if TYPE_CHECKING:
    from robosuite_sa.study.runner import StudyResult

__all__ = ["PAPER", "agreement", "render_report", "tests_table"]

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


def _yes(x: Any) -> str:
    return {True: "yes", False: "**no**", None: "n/a"}.get(x, str(x))


def tests_table(tests: Sequence[dict[str, Any]], group: str, decimals: int = 0) -> list[str]:
    """The paired tests as a markdown table, one row per group and pair of modes (the means
    with ``decimals`` decimals)."""
    lines = [
        f"| {group} | a vs b | n | mean a | mean b | t | df | p | Cohen's d_z | Wilcoxon W | p |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for t in tests:
        g = t.get(group, t.get("task"))
        lines.append(
            f"| {g} | {t['a']} vs {t['b']} | {t['n']} | {_f(t['mean_a'], decimals)} | "
            f"{_f(t['mean_b'], decimals)} | {_f(t['t'])} | {t['df']} | {_f(t['p'])} | "
            f"{_f(t['cohens_dz'], 2)} | {_f(t['w'], 1)} | {_f(t['p_wilcoxon'])} |"
        )
    return lines


def render_report(
    result: StudyResult,
    tests: list[dict[str, Any]],
    group: str,
    summary: dict[str, Any],
    tests_completed: list[dict[str, Any]] | None = None,
    *,
    setup: Sequence[str] | None = None,
) -> str:
    """The markdown report: setup (``setup``, else a simulated study's), success and effort
    against teleop, tests, the paper."""
    head = list(setup) if setup is not None else _setup_lines(result)
    lines = [*head, *_summary_table(summary["summary"], group)]
    if summary.get("claims"):
        lines += _claims_table(summary["claims"], group)
    lines += [
        "",
        "## Paired tests on total inputs, all episodes (t < 0: fewer with the first mode)",
        "",
        "A failed episode runs to the horizon, so these mix effort and failure.",
        "",
        *tests_table(tests, group),
    ]
    if tests_completed is not None:
        lines += [
            "",
            "## Paired tests on total inputs, episodes completed by both modes",
            "",
            *tests_table(tests_completed, group),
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
    """The report's title, the paragraph saying what ran, and where."""
    spec = result.spec
    n, ran = len(result.rows), result.episodes_run
    when = (
        f"{n} episodes in {result.wall_time_s / 60:.1f} min"
        if ran is None or ran >= n
        else f"{n} episodes, resumed: {ran} of them run in {result.wall_time_s / 60:.1f} min"
    )
    return [
        f"# {spec.name}: simulated participants",
        "",
        f"{spec.participants} simulated participants x {len(spec.conditions)} task variant(s) "
        f"x {len(spec.modes)} modes ({', '.join(spec.modes)}), paired, in randomised order; "
        f"seed {spec.seed}, horizon {spec.horizon} steps, preset `{spec.preset}`; "
        f"{when} with {result.workers} worker(s). Operator model and its assumptions: "
        "docs/study.md." + _arm_words(spec) + _population_words(spec),
        "",
        _where_line(environment()),
    ]


def _arm_words(spec: Any) -> str:
    """What the arm was, when it was not robosuite's Panda at its own speed."""
    arm = spec.arm
    if arm == type(arm)():
        return ""
    return (
        f" The arm ran at {arm.scale:g} of its own speed ({arm.speed:.3f} m/s per unit of "
        f"stick), the robot up to {arm.robot_speed:g} times a full push, its evidence per push "
        f"{arm.inference_scale:g} of the preset's (`--arm`, docs/people.md)."
    )


def _population_words(spec: Any) -> str:
    """Where the participants came from, when not the default population."""
    from robosuite_sa.operators.participant_model import ParticipantDistribution
    from robosuite_sa.operators.populations import population

    if spec.distribution == ParticipantDistribution():
        return ""
    named = "`people`" if spec.distribution == population("people") else "a population file's"
    return f" Participants drawn from the {named} population (`--population`, docs/people.md)."


def _where_line(env: dict[str, str]) -> str:
    """Where it ran, and what that means for reproducing it."""
    return (
        f"Ran on {env['processor']} ({env['machine']}, {env['system']}) with robosuite-sa "
        f"{env['robosuite-sa']}, robosuite {env['robosuite']}, MuJoCo {env['mujoco']}, NumPy "
        f"{env['numpy']}, Python {env['python']}. The same seed and options give the same "
        "episodes, byte for byte, on this processor type and these versions; MuJoCo's results "
        "are not exact across processor types, so on another machine the counts may differ by "
        "a few steps and inputs."
    )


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
        "(completed by both) | inputs saved vs teleop (paired t-test p) | aligned >= 30 % "
        "fewer | aligned "
        "fewest, p < 0.01 vs each |",
        "|---|---|---|---|---|---|",
    ]
    for c in answers:
        saved, p = c.get("inputs_saved_vs_teleop", {}), c.get("p_vs_teleop", {})
        saved_s = (
            ", ".join(
                f"{m} {_f(100 * v, 0)} % (p = {_f(p.get(m, math.nan))})" for m, v in saved.items()
            )
            or "n/a"
        )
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
