"""The report's answer to "does the assistance help?": measured against teleop on the same
participants, only on the episodes both completed, with the paired test's p beside it."""

from __future__ import annotations

import pytest
from scipy import stats

from robosuite_sa.study.report import METRICS, _summary, claims
from robosuite_sa.study.report_md import _claims_table
from robosuite_sa.study.stats import paired_tests

MODES = ["aligned", "learning", "teleop"]
#: participant -> (aligned, learning, teleop) inputs; participant 3's teleop episode failed
INPUTS = {0: (300, 500, 610), 1: (350, 480, 650), 2: (280, 520, 700), 3: (310, 470, 1000)}


def _rows() -> list[dict]:
    rows = []
    for p, values in INPUTS.items():
        for m, v in zip(MODES, values, strict=True):
            row = {k: 0.0 for k in METRICS}
            ok = not (p == 3 and m == "teleop")
            row.update(
                participant=p, task="T", condition="T", mode=m, total_inputs=float(v), success=ok
            )
            rows.append(row)
    return rows


def test_help_is_measured_on_pairs_both_completed_with_the_paired_p() -> None:
    rows = _rows()
    summary = _summary(rows, "task", MODES)
    tests = paired_tests(rows, modes=MODES, completed_only=True)
    (answer,) = claims(summary, tests, "task")
    pairs = [p for p in INPUTS if p != 3]  # teleop failed participant 3: that pair is out
    teleop = [INPUTS[p][2] for p in pairs]
    for i, mode in enumerate(("aligned", "learning")):
        mine = [INPUTS[p][i] for p in pairs]
        saved = 1 - sum(mine) / sum(teleop)
        assert answer["inputs_saved_vs_teleop"][mode] == pytest.approx(saved)
        assert answer["p_vs_teleop"][mode] == pytest.approx(stats.ttest_rel(mine, teleop).pvalue)
    assert answer["fewer_inputs_than_teleop"] is True
    assert answer["aligned_30pct_fewer"] is True  # 1 - 930 / 1960 = 53 %
    assert answer["success_at_least_teleop"] is True  # 4/4 against 3/4
    line = _claims_table([answer], "task")[-1]
    p_aligned = stats.ttest_rel([300, 350, 280], teleop).pvalue
    assert f"aligned 53 % (p = {p_aligned:.3f})" in line, line


def test_an_assisted_mode_that_fails_more_often_than_teleop_is_not_called_helpful() -> None:
    rows = _rows()
    for r in rows:
        if r["mode"] == "learning" and r["participant"] in (0, 1):
            r["success"] = False
    summary = _summary(rows, "task", MODES)
    (answer,) = claims(summary, paired_tests(rows, modes=MODES, completed_only=True), "task")
    assert answer["success_at_least_teleop"] is False  # learning 2/4 against teleop 3/4
    # learning's saving is over participant 2 alone, the one pair both completed
    assert answer["inputs_saved_vs_teleop"]["learning"] == pytest.approx(1 - 520 / 700)
