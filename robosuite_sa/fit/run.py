"""The whole analysis of ``robosuite-sa-fit``: read, measure, fit, and write the outputs.

:func:`analyse` runs the four parts of issue 20 on recorded episodes (any mix of human and
simulated ones, read through one path, :mod:`~robosuite_sa.fit.data`):

1. the communication effect (:mod:`~robosuite_sa.fit.communication`);
2. ``beta`` under both human models per participant and mode, their held-out comparison and
   the paper's hypothesis (:mod:`~robosuite_sa.fit.human_model`);
3. the simulated operator's parameters per participant (:mod:`~robosuite_sa.fit.operator`),
   written as ``participants.json`` (:mod:`~robosuite_sa.fit.participants`);

and :func:`write_outputs` writes them with the report (:mod:`~robosuite_sa.fit.report`).
"""

from __future__ import annotations

import csv
import json
import logging
import math
import time
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from robosuite_sa.fit.communication import (
    CommunicationEffect,
    communication_effect,
    plot_communication_effect,
)
from robosuite_sa.fit.data import ReadResult, read_episodes
from robosuite_sa.fit.human_model import (
    AcrossHeldOut,
    ModelFit,
    fit_human_models,
    held_out_across_participants,
    hypothesis_test,
    model_comparison,
)
from robosuite_sa.fit.operator import OperatorFit
from robosuite_sa.fit.participants import write_participants
from robosuite_sa.fit.population import fit_population_of
from robosuite_sa.operators.participant_model import ParticipantDistribution
from robosuite_sa.operators.populations import population_document, write_population

__all__ = ["OUTPUTS", "FitResult", "analyse", "write_outputs"]

logger = logging.getLogger(__name__)

OUTPUTS = (
    "report.md",
    "fit.json",
    "participants.json",
    "communication_effect.png",
    "communication_effect.csv",
    "human_models.csv",
    "beta.png",
    "held_out.png",
    "operator_params.csv",
    "population.json",
)
"""What ``--out`` receives."""


@dataclass
class FitResult:
    """Everything :func:`analyse` found."""

    data: ReadResult
    communication: CommunicationEffect
    human_models: list[ModelFit]
    hypothesis: dict[str, Any]
    operators: list[OperatorFit]
    sources: list[str]
    seconds: dict[str, float] = field(default_factory=dict)
    across: list[AcrossHeldOut] = field(default_factory=list)
    population: ParticipantDistribution = field(default_factory=ParticipantDistribution)
    population_notes: dict[str, str] = field(default_factory=dict)


def analyse(
    paths: Sequence[str | Path],
    *,
    skip_bad: bool = False,
    resamples: int = 1000,
    intervals: bool = True,
    progress: bool = False,
) -> FitResult:
    """Read the episodes in ``paths`` and run every part (module docstring).

    Raises:
        FitDataError: for bad input (see :func:`~robosuite_sa.fit.data.read_episodes`).
    """
    seconds: dict[str, float] = {}
    started = time.perf_counter()
    data = read_episodes(paths, skip_bad=skip_bad, progress=progress)
    seconds["read"] = time.perf_counter() - started
    bar = _stages(progress)
    t = time.perf_counter()
    effect = communication_effect(data.episodes, resamples=resamples)
    seconds["communication"] = time.perf_counter() - t
    bar.update()
    t = time.perf_counter()
    models = fit_human_models(data.episodes, interval=intervals)
    hypothesis = hypothesis_test(models)
    bar.update()
    across = held_out_across_participants(data.episodes)
    seconds["human_models"] = time.perf_counter() - t
    bar.update()
    t = time.perf_counter()
    operators, population, notes = fit_population_of(data.episodes, data.logs)
    seconds["operators"] = time.perf_counter() - t
    bar.update()
    bar.close()
    return FitResult(
        data,
        effect,
        models,
        hypothesis,
        operators,
        [str(p) for p in paths],
        seconds,
        across,
        population,
        notes,
    )


def _stages(progress: bool) -> Any:
    """A tqdm bar over the fit's four parts (the communication effect, the human models, the
    held-out comparison across participants, the operators); it shows nothing without
    ``progress``."""
    from tqdm import tqdm

    return tqdm(total=4, desc="fit", unit="part", disable=not progress)


def _plain(value: Any) -> Any:
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    raise TypeError(f"{type(value).__name__} is not JSON serialisable")


def _clean(value: Any) -> Any:
    """``value`` with non-finite floats as None (JSON has no inf or NaN)."""
    if isinstance(value, dict):
        return {k: _clean(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_clean(v) for v in value]
    if isinstance(value, float | np.floating):
        return float(value) if math.isfinite(value) else None
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, np.bool_):
        return bool(value)
    return value


def _write_csv(path: Path, rows: list[dict[str, Any]]) -> Path:
    keys: list[str] = []
    for row in rows:
        keys += [k for k in row if k not in keys]
    with path.open("w", newline="", encoding="utf-8") as fh:
        writer = csv.DictWriter(fh, fieldnames=keys)
        writer.writeheader()
        for row in rows:
            writer.writerow({k: _clean(v) for k, v in row.items()})
    return path


def summary(result: FitResult) -> dict[str, Any]:
    """The JSON summary of a fit (``fit.json``)."""
    eff = result.communication
    contrasts = {
        mode: {a: eff.contrast(mode, a) for a in ("let go", "push against")} for mode in eff.modes
    }
    data = result.data
    per = {}
    for e in data.episodes:
        cell = per.setdefault(e.participant, {}).setdefault(e.mode, {"episodes": 0, "steps": 0})
        cell["episodes"] += 1
        cell["steps"] += e.steps
    return _clean(
        {
            "sources": result.sources,
            "episodes": len(data.episodes),
            "steps": sum(e.steps for e in data.episodes),
            "participants": per,
            "skipped": [{"where": s.where, "reason": s.reason} for s in data.skipped],
            "communication": {
                "contrasts": contrasts,
                "left_out_steps": eff.left_out,
                "resamples": eff.resamples,
            },
            "human_models": [m.row() for m in result.human_models],
            "hypothesis": result.hypothesis,
            "held_out_across_participants": {
                "episodes": [asdict(h) for h in result.across],
                "comparison": model_comparison(result.across),
            },
            "operators": [
                {
                    "participant": f.participant,
                    "fitted": f.fitted,
                    "notes": f.notes,
                    "details": f.details,
                    "episodes": f.episodes,
                    "steps": f.steps,
                }
                for f in result.operators
            ],
            "seconds": result.seconds,
        }
    )


def write_outputs(result: FitResult, out: Path) -> dict[str, Path]:
    """Write every file of :data:`OUTPUTS` into ``out`` (which exists)."""
    from robosuite_sa.fit.report import plot_beta, plot_held_out, render_report

    out = Path(out)
    paths: dict[str, Path] = {}
    paths["communication_effect.png"] = plot_communication_effect(
        result.communication, out / "communication_effect.png"
    )
    paths["communication_effect.csv"] = _write_csv(
        out / "communication_effect.csv", result.communication.rows()
    )
    paths["human_models.csv"] = _write_csv(
        out / "human_models.csv", [m.row() for m in result.human_models]
    )
    paths["beta.png"] = plot_beta(result.human_models, out / "beta.png")
    paths["held_out.png"] = plot_held_out(result.hypothesis, out / "held_out.png")
    rows = []
    for f in result.operators:
        entry = f.participant_entry()
        rows.append({"participant": f.participant, **entry.fitted})
    paths["operator_params.csv"] = _write_csv(out / "operator_params.csv", rows)
    paths["participants.json"] = write_participants(
        out / "participants.json",
        [f.participant_entry() for f in result.operators],
        source={"fitted_from": result.sources, "episodes": len(result.data.episodes)},
    )
    paths["population.json"] = write_population(
        out / "population.json",
        population_document(
            result.population,
            name="fitted",
            notes=result.population_notes,
            source={
                "fitted_from": result.sources,
                "participants": [f.participant for f in result.operators],
                "episodes": len(result.data.episodes),
            },
        ),
    )
    doc = summary(result)
    (out / "fit.json").write_text(json.dumps(doc, indent=1, default=_plain) + "\n")
    paths["fit.json"] = out / "fit.json"
    (out / "report.md").write_text(render_report(result, doc))
    paths["report.md"] = out / "report.md"
    return paths
