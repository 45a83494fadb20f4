"""Paired statistics of a study: t-tests and Wilcoxon signed-rank tests per task and pair."""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike
from scipy import stats

from robosuite_sa.checks import check_array

__all__ = ["paired_tests", "paired_ttest", "pivot", "wilcoxon_signed_rank"]


def _paired(a: ArrayLike, b: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """``a`` and ``b`` as float arrays if they are paired samples: 1-D, of equal length
    (NaN passes: scipy and the means carry it into the results)."""
    x = check_array(a, "a", shape=("n",), finite=False)
    y = check_array(b, "b", shape=x.shape, finite=False, shape_note="as `a` (paired samples)")
    return x, y


def paired_ttest(a: ArrayLike, b: ArrayLike) -> dict[str, float]:
    """Paired-sample t-test of ``a`` against ``b`` (``scipy.stats.ttest_rel``), two-sided.

    With differences ``d_j = a_j - b_j`` over ``n`` pairs: ``t = mean(d) / (sd(d) / sqrt(n))``,
    ``df = n - 1``, and the effect size is Cohen's ``d_z = mean(d) / sd(d)`` (``sd`` with
    ``ddof = 1``). A positive ``t`` means ``a`` is larger. With ``n < 2`` or no variance in the
    differences, ``t``, ``p`` and ``d_z`` are NaN (or +-inf for a constant non-zero
    difference, where scipy says so).

    Returns:
        ``n``, ``df``, ``mean_a``, ``mean_b``, ``mean_diff``, ``t``, ``p``, ``cohens_dz``.
    """
    x, y = _paired(a, b)
    n = int(x.size)
    d = x - y
    out: dict[str, float] = {
        "n": n,
        "df": n - 1,
        "mean_a": float(x.mean()) if n else math.nan,
        "mean_b": float(y.mean()) if n else math.nan,
        "mean_diff": float(d.mean()) if n else math.nan,
        "t": math.nan,
        "p": math.nan,
        "cohens_dz": math.nan,
    }
    if n < 2:
        return out
    sd = float(d.std(ddof=1))
    if sd > 0:
        res = stats.ttest_rel(x, y)
        out["t"], out["p"] = float(res.statistic), float(res.pvalue)
        out["cohens_dz"] = float(d.mean()) / sd
    return out


def wilcoxon_signed_rank(a: ArrayLike, b: ArrayLike) -> dict[str, float]:
    """Wilcoxon signed-rank test of ``a`` against ``b`` (``scipy.stats.wilcoxon``), two-sided.

    The rank test beside the paired t-test: it does not assume normal differences, which
    heavy-tailed episode counts (a few long episodes) are not. Zero differences are dropped
    (``zero_method="wilcox"``); ``w`` is the smaller of the signed rank sums. With no non-zero
    difference ``w`` and ``p`` are NaN.

    Returns:
        ``n_nonzero``, ``w``, ``p``.
    """
    x, y = _paired(a, b)
    d = x - y
    nz = int(np.count_nonzero(d))
    out: dict[str, float] = {"n_nonzero": nz, "w": math.nan, "p": math.nan}
    if nz == 0:
        return out
    res = stats.wilcoxon(x, y, zero_method="wilcox")
    out["w"], out["p"] = float(res.statistic), float(res.pvalue)
    return out


def pivot(
    rows: Sequence[dict[str, Any]], metric: str, group: str, key: Sequence[str] = ("participant",)
) -> dict[str, dict[str, dict[tuple[Any, ...], float]]]:
    """``{group value: {mode: {pairing key: metric}}}`` from episode rows."""
    out: dict[str, dict[str, dict[tuple[Any, ...], float]]] = {}
    for r in rows:
        k = tuple(r[f] for f in key)
        out.setdefault(str(r[group]), {}).setdefault(str(r["mode"]), {})[k] = float(r[metric])
    return out


def paired_tests(
    rows: Sequence[dict[str, Any]],
    *,
    metric: str = "total_inputs",
    group: str = "task",
    key: Sequence[str] = ("participant",),
    modes: Sequence[str] | None = None,
    completed_only: bool = False,
) -> list[dict[str, Any]]:
    """Paired t-tests and Wilcoxon signed-rank tests of ``metric`` per ``group`` and pair.

    Pairs are matched on ``key`` (the participant, plus the condition when a group holds
    several, e.g. the three ReachCube layouts of Study 1). In each pair of modes ``(a, b)``
    the order follows ``modes``; ``t > 0`` means more of ``metric`` under ``a``. With
    ``completed_only`` a pair counts only if both of its episodes succeeded (the comparison
    of effort on tasks both methods completed, free of the horizon's cut).

    Each test has the keys of :func:`paired_ttest`, plus ``w`` and ``p_wilcoxon`` of
    :func:`wilcoxon_signed_rank` and ``completed_only``.
    """
    table = pivot(rows, metric, group, key)
    done = pivot(rows, "success", group, key) if completed_only else None
    tests: list[dict[str, Any]] = []
    for g, by_mode in table.items():
        present = [m for m in (modes or list(by_mode)) if m in by_mode]
        for a, b in itertools.combinations(present, 2):
            common = sorted(set(by_mode[a]) & set(by_mode[b]))
            if done is not None:
                common = [k for k in common if done[g][a][k] and done[g][b][k]]
            xa = [by_mode[a][k] for k in common]
            xb = [by_mode[b][k] for k in common]
            res = paired_ttest(xa, xb)
            rank = wilcoxon_signed_rank(xa, xb)
            tests.append(
                {
                    group: g,
                    "metric": metric,
                    "a": a,
                    "b": b,
                    **res,
                    "w": rank["w"],
                    "p_wilcoxon": rank["p"],
                    "completed_only": completed_only,
                }
            )
    return tests
