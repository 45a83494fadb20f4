"""A population of simulated participants fitted to recorded people: ``population.json``.

From the operator fits of every participant (:mod:`robosuite_sa.fit.operator`) and of all of
them pooled, :func:`fit_population` builds a
:class:`~robosuite_sa.operators.participant_model.ParticipantDistribution` (the file format:
:mod:`robosuite_sa.operators.populations`):

- a field fitted for two or more participants is drawn from ``U(min, max)`` over their values
  (one value for everyone where they agree);
- a field fitted for fewer is pinned at the pooled fit's value (every participant's episodes
  taken as one person's: rare events, the pauses, add up), or at the one participant's;
- a field fitted for no one keeps the default population's draw, and its note says why.

With three or four participants these ranges are what the data span, not a population
estimate with its tails; docs/people.md says how the population does on people it has not
seen (leave one participant out).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import fields
from typing import Any

from robosuite_sa.fit.data import EpisodeData
from robosuite_sa.fit.operator import OperatorFit, clip_to_range, fit_operator, fit_operators
from robosuite_sa.operators.participant_model import OperatorParams, ParticipantDistribution

__all__ = ["fit_population", "fit_population_of"]


def fit_population(
    operators: Sequence[OperatorFit], pooled: OperatorFit | None = None
) -> tuple[ParticipantDistribution, dict[str, str]]:
    """The population of ``operators`` (module docstring), and a note per field."""
    ranges: list[tuple[str, float, float]] = []
    fixed: list[tuple[str, float]] = []
    notes: dict[str, str] = {}
    for f in fields(OperatorParams):
        name = f.name
        values = [clip_to_range(name, op.fitted[name]) for op in operators if name in op.fitted]
        who = [op.participant for op in operators if name in op.fitted]
        if len(values) >= 2:
            lo, hi = min(values), max(values)
            if hi - lo < 1e-12:
                fixed.append((name, lo))
            else:
                ranges.append((name, lo, hi))
            notes[name] = f"U over {len(values)} participants' fits ({', '.join(who)})"
        elif pooled is not None and name in pooled.fitted:
            fixed.append((name, clip_to_range(name, pooled.fitted[name])))
            notes[name] = (
                f"the pooled fit (fitted for {len(values)} participant(s) alone): "
                f"{pooled.notes.get(name, '')}"
            )
        elif values:
            fixed.append((name, values[0]))
            notes[name] = f"{who[0]}'s fit, the only one"
        else:
            why = {op.notes.get(name, "") for op in operators} - {""}
            notes[name] = "the default population's draw: " + ("; ".join(sorted(why)) or "-")
    return ParticipantDistribution(fixed=tuple(sorted(fixed)), ranges=tuple(sorted(ranges))), notes


def fit_population_of(
    episodes: Sequence[EpisodeData], logs: Sequence[Any] = ()
) -> tuple[list[OperatorFit], ParticipantDistribution, dict[str, str]]:
    """Every participant's operator fit (:func:`~robosuite_sa.fit.operator.fit_operators`,
    ``logs`` at their own rate), and the population of them with the pooled fit of everyone's
    episodes (:func:`fit_population`): what ``robosuite-sa-fit`` writes."""
    operators = fit_operators(episodes, logs)
    pooled = fit_operator("everyone", episodes, logs) if len(operators) > 1 else None
    distribution, notes = fit_population(operators, pooled)
    return operators, distribution, notes
