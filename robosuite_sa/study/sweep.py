"""Sensitivity sweep: where the aligned method's advantage holds, over operator parameters.

On a grid of one or two :class:`~robosuite_sa.operators.OperatorParams` fields (default: the
release threshold and the rationality), every simulated participant gets those values pinned
and the rest drawn as usual; each cell runs a paired study and records the mean difference in
total inputs between the modes (the last mode minus the first, e.g. aligned minus learning:
negative means the aligned method needs fewer) and its paired t-test, and the same of the last
mode against every other mode (``diff_vs_<mode>``, ``t_vs_<mode>``, ``p_vs_<mode>``).
"""

from __future__ import annotations

import csv
import itertools
import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from robosuite_sa.operators.participant_model import ParticipantDistribution
from robosuite_sa.study.executor import Executor
from robosuite_sa.study.journal import StudyJournal
from robosuite_sa.study.provenance import environment
from robosuite_sa.study.runner import Condition, StudyResult, StudySpec, run_studies

__all__ = [
    "DEFAULT_GRID",
    "DEFAULT_MODES",
    "DEFAULT_PARTICIPANTS",
    "DEFAULT_TASKS",
    "plot_sweep",
    "plot_sweep_line",
    "run_sweep",
    "sweep_specs",
]

# The sweep's defaults, here only: run_sweep, sweep_specs and robosuite-sa-study's options and
# their help text all read them from these names.
DEFAULT_GRID: dict[str, tuple[float, ...]] = {
    "release_threshold": (0.4, 0.6, 0.8),
    "rationality": (5.0, 20.0, 80.0),
}
DEFAULT_PARTICIPANTS = 4
DEFAULT_TASKS: tuple[str, ...] = ("Utensil",)
#: The first mode is the reference, the last the one compared with it (and with every other).
DEFAULT_MODES: tuple[str, ...] = ("communication", "aligned")


def run_sweep(
    grid: dict[str, Sequence[float]],
    *,
    out: Path,
    participants: int = DEFAULT_PARTICIPANTS,
    tasks: Sequence[str] = DEFAULT_TASKS,
    modes: Sequence[str] = DEFAULT_MODES,
    seed: int = 0,
    horizon: int = 1000,
    preset: str = "paper",
    workers: int = 1,
    progress: bool = True,
    executor: Executor | None = None,
    journal: StudyJournal | None = None,
) -> dict[str, Path]:
    """Run the grid, write ``sweep.csv``, ``sweep.json``, ``sweep.png`` and ``sweep.md``.

    The cells are the studies of :func:`sweep_specs`. Every cell's episodes go through one
    executor (``executor``, default a local pool of ``workers``), so a cluster runs the whole
    grid at once; with a ``journal`` each finished episode is on disk as it ends and a resumed
    sweep skips them.
    """
    out.mkdir(parents=True, exist_ok=True)
    names = list(grid)
    specs = sweep_specs(
        grid,
        participants=participants,
        tasks=tasks,
        modes=modes,
        seed=seed,
        horizon=horizon,
        preset=preset,
    )
    results = run_studies(
        specs, workers=workers, progress=progress, executor=executor, journal=journal
    )
    cells = [_cell(result, modes, names) for result in results]
    paths = {"csv": out / "sweep.csv", "json": out / "sweep.json"}
    _write_csv(cells, paths["csv"])
    paths["json"].write_text(
        json.dumps(
            {
                "grid": grid,
                "cells": cells,
                "environment": environment(),
                "wall_time_s": results[0].wall_time_s,  # this run's: after a resume, its part
                "episodes": sum(len(r.rows) for r in results),
                "episodes_run": sum(r.episodes_run or 0 for r in results),
            },
            indent=1,
        )
        + "\n"
    )
    if len(names) == 2:
        paths["png"] = plot_sweep(cells, names, out / "sweep.png")
    elif len(names) == 1:
        paths["png"] = plot_sweep_line(cells, names[0], modes, out / "sweep.png")
    paths["md"] = out / "sweep.md"
    paths["md"].write_text(_markdown(cells, names, participants, tasks, modes))
    return paths


def sweep_specs(
    grid: dict[str, Sequence[float]],
    *,
    participants: int = DEFAULT_PARTICIPANTS,
    tasks: Sequence[str] = DEFAULT_TASKS,
    modes: Sequence[str] = DEFAULT_MODES,
    seed: int = 0,
    horizon: int = 1000,
    preset: str = "paper",
) -> list[StudySpec]:
    """The sweep's studies, one per cell of ``grid``, in the grid's order.

    Cell ``{field: value, ...}`` is a study named ``sweep field=value, ...`` (the name keys its
    episodes in the journal, so a resumed sweep finds them), whose participants have those
    fields pinned and the others drawn as usual. ``robosuite-sa-study sweep`` checks these
    specs and :func:`run_sweep` runs them: one definition, so what is checked is what runs.

    Raises:
        InvalidConfig: a count or the seed out of range, a mode given twice, or a field of
            ``grid`` that no operator parameter has (its values are checked as the
            participants are drawn: :func:`~robosuite_sa.study.runner.build_episodes`).
        UnknownName: an unknown mode.
    """
    return [
        StudySpec(
            name="sweep " + ", ".join(f"{k}={v:g}" for k, v in fixed.items()),
            conditions=tuple(Condition(t, t) for t in tasks),
            modes=tuple(modes),
            participants=participants,
            seed=seed,
            horizon=horizon,
            preset=preset,
            distribution=ParticipantDistribution.with_fixed(**fixed),
        )
        for fixed in _cells(grid)
    ]


def _cells(grid: dict[str, Sequence[float]]) -> list[dict[str, float]]:
    """Every combination of the grid's values, as ``{field: value}``."""
    names = list(grid)
    return [
        dict(zip(names, (float(v) for v in values), strict=True))
        for values in itertools.product(*(grid[n] for n in names))
    ]


def _cell(result: StudyResult, modes: Sequence[str], names: Sequence[str]) -> dict[str, Any]:
    """One cell's figures: its pinned values (in the grid's order ``names``), the paired test
    of the last mode against the first on total inputs, both modes' success rates, and every
    mode's success and inputs."""
    # scipy.stats (about 0.6 s) on first use: robosuite-sa-study's parser reads this module's
    # defaults, and its help and option errors need no statistics
    from robosuite_sa.study.stats import paired_ttest

    pinned = dict(result.spec.distribution.fixed)  # sorted by name there
    fixed = {n: pinned[n] for n in names}
    first, last = modes[0], modes[-1]
    by = {(r["participant"], r["condition"], r["mode"]): r for r in result.rows}
    keys = sorted({(r["participant"], r["condition"]) for r in result.rows})
    a = [by[(*k, last)]["total_inputs"] for k in keys]
    b = [by[(*k, first)]["total_inputs"] for k in keys]
    test = paired_ttest(a, b)
    per_mode: dict[str, float] = {}
    for m in modes:  # every mode's success and mean inputs, not only the two compared
        per_mode[f"success_{m}"] = float(np.mean([by[(*k, m)]["success"] for k in keys]))
        per_mode[f"inputs_{m}"] = float(np.mean([by[(*k, m)]["total_inputs"] for k in keys]))
    for m in modes[1:-1]:  # the last mode against each of the others, too
        other = paired_ttest(a, [by[(*k, m)]["total_inputs"] for k in keys])
        per_mode[f"diff_vs_{m}"] = other["mean_diff"]
        per_mode[f"t_vs_{m}"] = other["t"]
        per_mode[f"p_vs_{m}"] = other["p"]
    return {
        **fixed,
        "a": last,
        "b": first,
        **test,
        "success_a": float(np.mean([by[(*k, last)]["success"] for k in keys])),
        "success_b": float(np.mean([by[(*k, first)]["success"] for k in keys])),
        **per_mode,
    }


def _write_csv(cells: list[dict[str, Any]], path: Path) -> None:
    """``sweep.csv``: one row per cell, floats to 6 significant digits."""
    with path.open("w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=list(cells[0]), lineterminator="\n")
        writer.writeheader()
        for c in cells:
            writer.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in c.items()})


def _markdown(
    cells: list[dict[str, Any]],
    names: list[str],
    participants: int,
    tasks: Sequence[str],
    modes: Sequence[str],
) -> str:
    """``sweep.md``: the compared pair per cell, then every mode per cell."""
    lines = [
        f"# Sensitivity sweep over {' x '.join(names)}",
        "",
        f"{participants} participants per cell, tasks {', '.join(tasks)}, {modes[-1]} vs "
        f"{modes[0]}; difference = {modes[-1]} minus {modes[0]} in total inputs "
        "(negative: fewer with " + modes[-1] + ").",
        "",
        "| "
        + " | ".join(names)
        + " | mean diff | t | p | success "
        + modes[-1]
        + " | success "
        + modes[0]
        + " |",
        "|" + "---|" * (len(names) + 5),
    ]
    for c in cells:
        lines.append(
            "| "
            + " | ".join(f"{c[n]:g}" for n in names)
            + f" | {c['mean_diff']:.0f} | {c['t']:.2f} | {c['p']:.3g} | {c['success_a']:.0%} | "
            f"{c['success_b']:.0%} |"
        )
    lines += [
        "",
        "Every mode, per cell: success and mean total inputs.",
        "",
        "| " + " | ".join(names) + " | " + " | ".join(modes) + " |",
        "|" + "---|" * (len(names) + len(modes)),
    ]
    for c in cells:
        lines.append(
            "| "
            + " | ".join(f"{c[n]:g}" for n in names)
            + " | "
            + " | ".join(f"{c[f'success_{m}']:.0%}, {c[f'inputs_{m}']:.0f}" for m in modes)
            + " |"
        )
    for m in modes[1:-1]:
        lines += [
            "",
            f"{modes[-1]} minus {m} in total inputs, per cell (paired t-test).",
            "",
            "| " + " | ".join(names) + " | mean diff | t | p |",
            "|" + "---|" * (len(names) + 3),
        ]
        for c in cells:
            lines.append(
                "| "
                + " | ".join(f"{c[n]:g}" for n in names)
                + f" | {c[f'diff_vs_{m}']:.0f} | {c[f't_vs_{m}']:.2f} | {c[f'p_vs_{m}']:.3g} |"
            )
    return "\n".join(lines) + "\n"


def plot_sweep(cells: list[dict[str, Any]], names: list[str], path: Path) -> Path:
    """Heat map of the mean difference in total inputs over the 2-D grid, p in each cell."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    xs = sorted({c[names[1]] for c in cells})
    ys = sorted({c[names[0]] for c in cells})
    z = np.full((len(ys), len(xs)), np.nan)
    pv = np.full_like(z, np.nan)
    for c in cells:
        i, j = ys.index(c[names[0]]), xs.index(c[names[1]])
        z[i, j], pv[i, j] = c["mean_diff"], c["p"]
    lim = float(np.nanmax(np.abs(z))) if np.isfinite(z).any() else 1.0
    fig, ax = plt.subplots(figsize=(4.6, 3.6), dpi=120)
    im = ax.imshow(z, cmap="RdBu_r", vmin=-lim, vmax=lim, origin="lower", aspect="auto")
    for i in range(len(ys)):
        for j in range(len(xs)):
            # white on the dark ends of the colour map, black elsewhere: readable in every cell
            dark = np.isfinite(z[i, j]) and abs(z[i, j]) > 0.6 * lim
            ax.text(
                j,
                i,
                f"{z[i, j]:.0f}\np={pv[i, j]:.2g}",
                ha="center",
                va="center",
                fontsize=7,
                color="white" if dark else "black",
            )
    ax.set_xticks(range(len(xs)), [f"{x:g}" for x in xs])
    ax.set_yticks(range(len(ys)), [f"{y:g}" for y in ys])
    ax.set_xlabel(names[1])
    ax.set_ylabel(names[0])
    fig.colorbar(im, ax=ax, label=f"{cells[0]['a']} - {cells[0]['b']} total inputs")
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return path


def plot_sweep_line(
    cells: list[dict[str, Any]], name: str, modes: Sequence[str], path: Path
) -> Path:
    """Mean total inputs of every mode over a 1-D grid, one line per mode."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ordered = sorted(cells, key=lambda c: c[name])
    xs = [c[name] for c in ordered]
    fig, ax = plt.subplots(figsize=(4.8, 3.4), dpi=120)
    for m in modes:
        ax.plot(xs, [c[f"inputs_{m}"] for c in ordered], marker="o", label=m)
    ax.set_xticks(xs, [f"{x:g}" for x in xs])
    ax.set_xlabel(name)
    ax.set_ylabel("mean total inputs")
    ax.set_ylim(bottom=0)
    ax.legend(frameon=False, fontsize=8)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return path
