"""Paired t-tests: scipy's ttest_rel, df, effect size, and grouping by task and mode."""

from __future__ import annotations

import math

import numpy as np
import pytest

from robosuite_sa.errors import InvalidInput
from robosuite_sa.study.stats import paired_tests, paired_ttest, wilcoxon_signed_rank


def test_paired_ttest_matches_the_formula() -> None:
    a = np.array([10.0, 12.0, 9.0, 14.0, 11.0])
    b = np.array([12.0, 15.0, 10.0, 18.0, 12.0])
    d = a - b  # -2, -3, -1, -4, -1
    res = paired_ttest(a, b)
    sd = d.std(ddof=1)
    assert res["df"] == 4 and res["n"] == 5
    assert res["t"] == pytest.approx(d.mean() / (sd / math.sqrt(5)))
    assert res["cohens_dz"] == pytest.approx(d.mean() / sd)
    assert res["mean_diff"] == pytest.approx(-2.2)
    assert 0.0 < res["p"] < 0.05


def test_degenerate_pairs_give_nan_not_an_error() -> None:
    assert math.isnan(paired_ttest([1.0], [2.0])["t"])
    assert math.isnan(paired_ttest([1.0, 2.0], [1.0, 2.0])["p"])


def test_paired_tests_pair_by_participant_per_task() -> None:
    rows = [
        {"participant": p, "task": "T", "mode": m, "total_inputs": v}
        for p, (x, y) in enumerate([(5, 9), (6, 8), (4, 9)])
        for m, v in (("aligned", x), ("learning", y))
    ]
    (test,) = paired_tests(rows, modes=["aligned", "learning"])
    assert (test["task"], test["a"], test["b"], test["df"]) == ("T", "aligned", "learning", 2)
    assert test["t"] < 0  # fewer inputs with the first mode


def test_wilcoxon_beside_the_t_test_and_nan_without_differences() -> None:
    from scipy import stats as sps

    from robosuite_sa.study.stats import wilcoxon_signed_rank

    a, b = [10.0, 12.0, 9.0, 14.0, 11.0, 30.0], [12.0, 15.0, 10.0, 18.0, 12.0, 31.0]
    res = wilcoxon_signed_rank(a, b)
    ref = sps.wilcoxon(a, b)
    assert (res["w"], res["p"], res["n_nonzero"]) == (ref.statistic, ref.pvalue, 6)
    assert math.isnan(wilcoxon_signed_rank([1.0, 2.0], [1.0, 2.0])["p"])


def test_completed_only_pairs_need_both_episodes_to_succeed() -> None:
    rows = [
        {"participant": p, "task": "T", "mode": m, "total_inputs": v, "success": ok}
        for p, (x, y, ok_a, ok_b) in enumerate(
            [(5, 9, True, True), (6, 8, True, False), (4, 9, True, True), (3, 7, False, True)]
        )
        for m, v, ok in (("aligned", x, ok_a), ("teleop", y, ok_b))
    ]
    (every,) = paired_tests(rows, modes=["aligned", "teleop"])
    (both,) = paired_tests(rows, modes=["aligned", "teleop"], completed_only=True)
    assert (every["n"], both["n"]) == (4, 2)
    assert both["mean_a"] == pytest.approx(4.5) and both["mean_b"] == pytest.approx(9.0)
    assert both["completed_only"] and "p_wilcoxon" in both


@pytest.mark.parametrize("test", [paired_ttest, wilcoxon_signed_rank], ids=["t", "wilcoxon"])
def test_samples_that_are_not_paired_are_refused_naming_the_shapes(test) -> None:
    with pytest.raises(InvalidInput, match=r"`b` must have shape \(3,\) as `a` .*got shape \(2,\)"):
        test([1.0, 2.0, 3.0], [1.0, 2.0])
    with pytest.raises(InvalidInput, match=r"`a` must have shape \(n,\), got shape \(2, 2\)"):
        test([[1.0, 2.0], [3.0, 4.0]], [[1.0, 2.0], [3.0, 4.0]])
