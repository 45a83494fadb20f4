"""The study's figures show what they say: bars as tall as the means, nothing drawn over
them, and every number of the sweep's heat map readable on its cell's colour.

No simulation: the figures are drawn from hand-made rows and cells and read back as pixels.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from matplotlib import colormaps
from matplotlib.colors import to_rgb
from matplotlib.image import imread

from robosuite_sa.study.plots import _COLORS, plot_inputs
from robosuite_sa.study.sweep import plot_sweep


def _mask(img: np.ndarray, rgb: tuple[float, float, float], tol: float = 0.02) -> np.ndarray:
    return np.all(np.abs(img[..., :3] - np.asarray(rgb)) < tol, axis=-1)


def _bar_columns(mask: np.ndarray) -> list[tuple[int, int]]:
    """Runs of columns that hold the colour in at least 20 rows: ``[(first, last), ...]``."""
    cols = np.flatnonzero(mask.sum(axis=0) >= 20)
    runs: list[tuple[int, int]] = []
    for c in cols:
        if runs and c == runs[-1][1] + 1:
            runs[-1] = (runs[-1][0], int(c))
        else:
            runs.append((int(c), int(c)))
    return runs


def test_the_bars_are_as_tall_as_the_means_and_nothing_covers_them(tmp_path: Path) -> None:
    # Study 1's shape: three groups, teleop's bars tall everywhere (the legend once sat on them).
    means = {"teleop": (250, 268, 256), "learning": (102, 172, 218), "communication": (32, 28, 26)}
    groups = ["G/0", "G/1", "G/2"]
    rows = [
        {"task": g, "mode": m, "total_inputs": v}
        for m, vals in means.items()
        for g, v in zip(groups, vals, strict=True)
        for _ in range(2)  # two equal episodes: no error bar
    ]
    img = imread(plot_inputs(rows, tmp_path / "bars.png", groups=groups, modes=list(means)))
    heights: dict[str, list[int]] = {}
    for mode in means:
        mask = _mask(img, to_rgb(_COLORS[mode]))
        runs = [r for r in _bar_columns(mask) if r[1] - r[0] >= 10]  # bars, not legend swatches
        assert len(runs) == 3, (mode, runs)
        heights[mode] = []
        for first, last in runs:
            mid = (first + last) // 2
            rows_in = np.flatnonzero(mask[:, mid])
            top, bottom = int(rows_in.min()), int(rows_in.max())
            # one uninterrupted block of the bar's colour below its top: nothing drawn over it
            assert mask[top + 2 : bottom, first + 2 : last - 1].all(), (mode, first)
            heights[mode].append(bottom - top + 1)
    scale = heights["teleop"][0] / means["teleop"][0]
    for mode, vals in means.items():
        for h, v in zip(heights[mode], vals, strict=True):
            assert abs(h - v * scale) <= 2, (mode, h, v * scale)


def test_every_number_of_the_heat_map_is_readable_on_its_cell(tmp_path: Path) -> None:
    cells = [
        {"x": x, "y": y, "mean_diff": d, "p": 0.01, "a": "aligned", "b": "learning"}
        for (x, y), d in {(0, 0): -400.0, (0, 1): -60.0, (1, 0): -150.0, (1, 1): 400.0}.items()
    ]
    img = imread(plot_sweep(cells, ["y", "x"], tmp_path / "sweep.png"))
    cmap = colormaps["RdBu_r"]
    for diff, text_is_white in ((-400.0, True), (400.0, True), (-60.0, False)):
        cell = _mask(img, cmap((diff + 400.0) / 800.0)[:3], tol=0.01)
        rows_in, cols_in = np.nonzero(cell)
        assert rows_in.size > 1000, diff  # the cell is drawn in its colour
        box = img[rows_in.min() : rows_in.max(), cols_in.min() : cols_in.max(), :3]
        if text_is_white:  # dark cell: its number in white
            assert (box.min(axis=-1) > 0.9).sum() > 30, diff
        else:  # light cell: its number in black
            assert (box.max(axis=-1) < 0.2).sum() > 30, diff


def test_a_sweep_cell_pairs_the_modes_per_participant_and_task_in_the_grid_order() -> None:
    from types import SimpleNamespace

    from scipy import stats

    from robosuite_sa.operators.participant_model import ParticipantDistribution
    from robosuite_sa.study.sweep import _cell

    # learning, aligned inputs per (participant, task); rows shuffled: pairing is by key
    inputs = {
        (0, "A"): (500, 300),
        (0, "B"): (450, 420),
        (1, "A"): (610, 330),
        (1, "B"): (400, 390),
    }
    rows = [
        {"participant": p, "condition": c, "mode": m, "total_inputs": v, "success": v < 600}
        for (p, c), vals in reversed(inputs.items())
        for m, v in zip(("aligned", "learning"), vals[::-1], strict=True)
    ]
    dist = ParticipantDistribution.with_fixed(rationality=20.0, motion_trust=0.9)
    result = SimpleNamespace(spec=SimpleNamespace(distribution=dist), rows=rows)
    cell = _cell(result, ["learning", "aligned"], ["rationality", "motion_trust"])
    assert list(cell)[:4] == ["rationality", "motion_trust", "a", "b"]  # the grid's order
    keys = sorted(inputs)
    aligned = [inputs[k][1] for k in keys]
    learning = [inputs[k][0] for k in keys]
    assert (cell["a"], cell["b"], cell["n"]) == ("aligned", "learning", 4)
    assert cell["mean_diff"] == pytest.approx(np.mean(aligned) - np.mean(learning))
    assert cell["t"] == pytest.approx(stats.ttest_rel(aligned, learning).statistic)
    assert (cell["success_learning"], cell["success_aligned"]) == (0.75, 1.0)


def test_a_sweep_cell_tests_the_last_mode_against_every_other() -> None:
    from types import SimpleNamespace

    from scipy import stats

    from robosuite_sa.operators.participant_model import ParticipantDistribution
    from robosuite_sa.study.sweep import _cell

    inputs = {(0, "A"): (500, 350, 300), (0, "B"): (450, 400, 420), (1, "A"): (610, 380, 330)}
    modes = ["learning", "communication", "aligned"]
    rows = [
        {"participant": p, "condition": c, "mode": m, "total_inputs": v, "success": True}
        for (p, c), vals in inputs.items()
        for m, v in zip(modes, vals, strict=True)
    ]
    dist = ParticipantDistribution.with_fixed(release_threshold=0.5)
    result = SimpleNamespace(spec=SimpleNamespace(distribution=dist), rows=rows)
    cell = _cell(result, modes, ["release_threshold"])
    keys = sorted(inputs)
    aligned = [inputs[k][2] for k in keys]
    comm = [inputs[k][1] for k in keys]
    assert cell["diff_vs_communication"] == pytest.approx(np.mean(aligned) - np.mean(comm))
    assert cell["t_vs_communication"] == pytest.approx(stats.ttest_rel(aligned, comm).statistic)
    assert cell["p_vs_communication"] == pytest.approx(stats.ttest_rel(aligned, comm).pvalue)
    assert "diff_vs_learning" not in cell  # the first mode is the cell's own a/b test


def test_a_one_field_sweep_draws_each_mode_as_a_line_at_its_means(tmp_path: Path) -> None:
    from robosuite_sa.study.sweep import plot_sweep_line

    modes = ["learning", "communication", "aligned"]
    means = {0.35: (600, 500, 300), 0.8: (600, 350, 340)}
    cells = [
        {"release_threshold": x, **{f"inputs_{m}": v for m, v in zip(modes, vals, strict=True)}}
        for x, vals in means.items()
    ]
    img = imread(plot_sweep_line(cells, "release_threshold", modes, tmp_path / "s.png"))
    cycle = [to_rgb(f"C{i}") for i in range(3)]
    heights = {}
    for m, rgb in zip(modes, cycle, strict=True):
        rows, cols = np.nonzero(_mask(img, rgb, tol=0.05))
        assert rows.size > 50, m  # the line is drawn
        left = cols < np.percentile(cols, 20)  # its marker at the first value
        heights[m] = rows[left].mean()
    # At 0.35: learning 600 above communication 500 above aligned 300 (rows grow downward).
    assert heights["learning"] < heights["communication"] < heights["aligned"]
