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
    mean = {
        m: np.mean([float(r["total_inputs"]) for r in rows if r["mode"] == m])
        for m in ("communication", "learning", "teleop")
    }
    expected = (
        f"with the interface {mean['communication']:.0f}, without {mean['learning']:.0f}, "
        f"teleop {mean['teleop']:.0f}"
    )
    assert expected in " ".join(STUDY_MD.split()), expected


@pytest.mark.parametrize("sweep", ["sweep_motion", "sweep_intervene"])
def test_study_md_states_each_sweep_cell_as_its_csv_has_it(sweep: str) -> None:
    with (RESULTS / sweep / "sweep.csv").open() as fh:
        cells = list(csv.DictReader(fh))
    assert len(cells) == 4
    for c in cells:
        per_mode = " | ".join(
            f"{float(c[f'success_{m}']):.0%}, {float(c[f'inputs_{m}']):.0f}".replace("%", " %")
            for m in ("learning", "communication", "aligned")
        )
        assert f"| {per_mode} |" in STUDY_MD, (sweep, c)
