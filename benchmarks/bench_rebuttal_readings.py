"""Which reading of a push explains recorded operators best: held-out log-likelihood per step.

Run: ``python benchmarks/bench_rebuttal_readings.py PATH... [--gains 0 0.25 0.5 1 2 4]
[--modes communication aligned]`` (prints figures; no assertions; on a recorded Study 2 of
6 participants each mode takes minutes). ``PATH``: anything ``robosuite-sa-fit`` reads (a robot-log
directory such as ``../shared/people/paper_study1``, a recorded study's ``recorded/``
folder, session or collection directories).

Every model of :mod:`robosuite_sa.fit.likelihood` lets go as the belief-weighted cost says
(except ``effort``) and differs in how it reads a push; the candidates are:

- ``away``: the aligned reading before issue 33, the rebuttal the part of the push pointing
  away from the own goal;
- ``aligned x g``: the reading now, the rebuttal the part another goal explains better
  (:func:`robosuite_sa.assist.model.rebuttal`), its weight ``g`` times the belief shown
  (``g = 1`` is the robot's; ``g = 0`` keeps only letting go's evidence);
- ``belief``: the paper's ``b(theta) |u|``, for reference.

Per mode of the data, each episode is held out in turn; every candidate is fitted (beta and
the release atom, by maximum likelihood) on every other episode of that mode and scores the
held-out one. One JSON line per mode and candidate: ``{"mode", "reading", "gain", "episodes",
"steps", "minus_effort"}``: the held-out log-likelihood per step (step-weighted) minus that of
``|u|``, nats; higher explains the held-out episodes better. Then one line with the wall time.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import logging
import os
import sys
import time

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("PYOPENGL_PLATFORM", "egl")

import numpy as np

from robosuite_sa.assist.config import MODES
from robosuite_sa.fit.beta import held_out
from robosuite_sa.fit.data import read_episodes
from robosuite_sa.fit.human_model import episode_table
from robosuite_sa.fit.likelihood import StepTable, concat


def with_gain(table: StepTable, gain: float) -> StepTable:
    """The table with ``aligned``'s rebuttal weight ``gain`` times the belief shown."""
    assert table.cost_aligned is not None and table.share_nodes is not None
    rebuttal = table.cost_aligned - table.cost_effort
    return dataclasses.replace(
        table,
        cost_aligned=table.cost_effort + gain * rebuttal,
        share_nodes=gain * table.share_nodes,
    )


def _per_step(results: list, name: str) -> tuple[float, int]:
    steps = np.array([h.steps for h in results], dtype=float)
    diffs = np.array([h.per_step[name] - h.per_step["effort"] for h in results])
    return float((diffs * steps).sum() / steps.sum()), int(steps.sum())


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("paths", nargs="+")
    parser.add_argument("--gains", nargs="+", type=float, default=[0.0, 0.25, 0.5, 1.0, 2.0, 4.0])
    parser.add_argument("--modes", nargs="+", choices=MODES, default=list(MODES))
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.WARNING)
    started = time.perf_counter()
    data = read_episodes(args.paths)
    tables = [episode_table(e, i)[0] for i, e in enumerate(data.episodes)]
    for mode in args.modes:
        idx = [
            i
            for i, e in enumerate(data.episodes)
            if e.mode == mode and len(tables[i]) and (~tables[i].release).any()
        ]
        if len(idx) < 2:
            continue
        table = concat([tables[i] for i in idx])
        base = held_out(table, ("effort", "belief", "away"))
        for name in ("belief", "away"):
            value, steps = _per_step(base, name)
            row = {"mode": mode, "reading": name, "gain": None, "episodes": len(idx)}
            print(json.dumps({**row, "steps": steps, "minus_effort": round(value, 4)}), flush=True)
        for gain in args.gains:
            results = held_out(with_gain(table, gain), ("effort", "aligned"))
            value, steps = _per_step(results, "aligned")
            row = {"mode": mode, "reading": "aligned", "gain": gain, "episodes": len(idx)}
            print(json.dumps({**row, "steps": steps, "minus_effort": round(value, 4)}), flush=True)
    print(json.dumps({"wall_s": round(time.perf_counter() - started, 1)}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
