"""The committed study outputs (docs/results) agree with themselves and with the docs.

Every number here is recomputed from the committed ``episodes.csv`` / ``sweep.csv`` with
scipy: the paired tests in ``summary.json``, the tables in docs/study.md and the sentence of
README.md. A regenerated CSV with docs left stale fails here. No simulation.
"""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest
from scipy import stats

ROOT = Path(__file__).resolve().parents[2]
RESULTS = ROOT / "docs" / "results"
STUDY_MD = (ROOT / "docs" / "study.md").read_text()
MODES = ("teleop", "learning", "communication", "aligned")


def _rows(study: str) -> list[dict[str, str]]:
    with (RESULTS / study / "episodes.csv").open() as fh:
        return list(csv.DictReader(fh))


def _inputs(rows: list[dict[str, str]]) -> dict[tuple[str, str, str], float]:
    return {(r["participant"], r["condition"], r["mode"]): float(r["total_inputs"]) for r in rows}


@pytest.mark.parametrize("study", ["study1", "study2"])
def test_the_summarys_paired_tests_are_those_of_the_committed_csv(study: str) -> None:
    rows = _rows(study)
    inputs = _inputs(rows)
    people = sorted({r["participant"] for r in rows})
    summary = json.loads((RESULTS / study / "summary.json").read_text())
    assert summary["episodes"] == len(rows)
    checked = 0
    for t in summary["tests"]:
        group = t.get("condition", t.get("task"))
        conds = sorted({r["condition"] for r in rows if group in (r["condition"], r["task"])})
        pairs = [(p, c) for p in people for c in conds]  # paired: same participant, condition
        a = [inputs[(p, c, t["a"])] for p, c in pairs]
        b = [inputs[(p, c, t["b"])] for p, c in pairs]
        assert t["n"] == len(pairs)
        assert t["mean_a"] == pytest.approx(np.mean(a)) and t["mean_b"] == pytest.approx(np.mean(b))
        ref = stats.ttest_rel(a, b)
        assert t["t"] == pytest.approx(ref.statistic) and t["p"] == pytest.approx(ref.pvalue)
        checked += 1
    assert checked >= 6


def test_study_md_and_readme_state_study_2_as_the_csv_has_it() -> None:
    rows = _rows("study2")
    inputs = _inputs(rows)
    people = sorted({r["participant"] for r in rows})
    assert all(r["success"] == "True" for r in rows)  # "144 of 144" in the docs
    assert f"({len(rows)} of {len(rows)})" in STUDY_MD
    saved = []
    for task in ("Seasoning", "Drink", "Utensil"):
        cells = []
        tel = np.mean([inputs[(p, task, "teleop")] for p in people])
        for mode in ("teleop", "learning", "communication", "aligned"):
            v = np.array([inputs[(p, task, mode)] for p in people])
            cell = f"{v.mean():.0f} +- {stats.sem(v):.0f}"
            if mode != "teleop":
                cell += f" ({100 * (1 - v.mean() / tel):.0f} %)"
            cells.append(cell)
        assert f"| {task} | " + " | ".join(cells) + " |" in STUDY_MD, task
        a = [inputs[(p, task, "aligned")] for p in people]
        c = [inputs[(p, task, "communication")] for p in people]
        t = stats.ttest_rel(a, c).statistic
        assert f"| {task} | t = {t:+.2f}, p = " in STUDY_MD, task  # aligned vs communication
        saved.append(100 * (1 - np.mean(a) / tel))
    readme = " ".join((ROOT / "README.md").read_text().split())
    assert f"aligned {min(saved):.0f}-{max(saved):.0f} % fewer" in readme


def test_study_md_states_study_1_as_the_csv_has_it() -> None:
    rows = _rows("study1")
    assert all(r["success"] == "True" for r in rows)  # teleop too: "90 of 90" in the docs
    assert f"({len(rows)} of {len(rows)})" in STUDY_MD
    mean = {
        m: np.mean([float(r["total_inputs"]) for r in rows if r["mode"] == m])
        for m in ("communication", "learning", "teleop")
    }
    expected = (
        f"with the interface {mean['communication']:.0f}, without {mean['learning']:.0f}, "
        f"teleop {mean['teleop']:.0f}"
    )
    assert expected in " ".join(STUDY_MD.split()), expected


@pytest.mark.parametrize("sweep", ["sweep_motion", "sweep_intervene", "sweep_release"])
def test_study_md_states_each_sweep_cell_as_its_csv_has_it(sweep: str) -> None:
    with (RESULTS / sweep / "sweep.csv").open() as fh:
        cells = list(csv.DictReader(fh))
    assert len(cells) == 4
    for c in cells:
        if sweep == "sweep_release":  # one field: its table has the threshold and the means
            means = " | ".join(f"{float(c[f'inputs_{m}']):.0f}" for m in MODES[1:])
            assert f"| {float(c['release_threshold']):g} | {means} |" in STUDY_MD, c
            continue
        per_mode = " | ".join(
            f"{float(c[f'success_{m}']):.0%}, {float(c[f'inputs_{m}']):.0f}".replace("%", " %")
            for m in ("learning", "communication", "aligned")
        )
        assert f"| {per_mode} |" in STUDY_MD, (sweep, c)


@pytest.mark.parametrize("task", ["Seasoning", "Drink", "Utensil"])
def test_in_the_committed_study_2_assistance_helps_against_teleop(task: str) -> None:
    """test_assistance_helps.py's two properties, on every participant of the committed run:
    no assisted mode completes fewer episodes than teleop, and each needs fewer inputs than
    teleop in total over the pairs both completed."""
    rows = [r for r in _rows("study2") if r["task"] == task]
    done = {m: sum(r["success"] == "True" for r in rows if r["mode"] == m) for m in MODES}
    by = {(r["participant"], r["condition"], r["mode"]): r for r in rows}
    assert done["teleop"] >= 1, done
    for mode in MODES[1:]:
        assert done[mode] >= done["teleop"], (mode, done)
        pairs = [
            (float(r["total_inputs"]), float(by[(p, c, "teleop")]["total_inputs"]))
            for (p, c, m), r in by.items()
            if m == mode and r["success"] == "True" and by[(p, c, "teleop")]["success"] == "True"
        ]
        assert len(pairs) >= 6, (mode, len(pairs))
        assert sum(a for a, _ in pairs) < sum(t for _, t in pairs), mode
