"""Simulated people against recorded people: every behaviour metric, real beside simulated.

Run: ``python benchmarks/bench_people.py --logs ../shared/people/paper_study1
[--population NAME] [--participants 6] [--workers 2] [--arm log|sim] [--leave-one-out]
[--figure PATH]`` (prints figures; no assertions).

Reads a log directory (``episodes.json`` and one CSV per episode, docs/people.md), computes
every metric of :mod:`robosuite_sa.fit.people` on the real episodes, and simulates a Study 1
on the logs' layouts (the goals of ``episodes.json`` as ReachCube layouts) in the paper's two
conditions, on the same seeds, on the log's arm (``--arm log``, the default: the simulated
Panda slowed to the log's speed per unit of stick, its robot as fast as the log's at the top,
:func:`robosuite_sa.fit.people_sim.log_arm`) or on the package's own (``--arm sim``), for two
populations:

- ``default``: the package's default draws;
- ``fitted``: ``--population NAME`` (a named population, ``default`` or ``people``, or a
  population file such as ``OUT/population.json`` of ``robosuite-sa-fit``); without it, the
  population fitted to these logs here and now (what ``robosuite-sa-fit DIR`` writes).

Prints one JSON line per metric and condition: ``{"metric", "condition", "real", "default",
"fitted", "compared", "closest"}`` (``compared``: the metric means the same on arms of other
speeds and other pads, :data:`robosuite_sa.fit.people.COMPARED`), then one summary line
(``{"summary": ...}``: how many compared rows each population is closest on, the wall time).
``--leave-one-out`` adds, for each participant, the population fitted on the others against
what the participant did: ``{"left_out", "metric", "condition", "actual", "predicted",
"default"}``.
"""

from __future__ import annotations

import argparse
import json
import logging
import math
import os
import sys
import time
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("PYOPENGL_PLATFORM", "egl")


def _population(name: str | None, logs: list) -> tuple[object, str]:
    from robosuite_sa.fit.people_sim import fit_logs_population
    from robosuite_sa.operators.populations import population_from

    if name is None:
        return fit_logs_population(logs)[0], "fitted to these logs"
    distribution, path = population_from(name)
    return distribution, (
        f"the population file {name}" if path else f"the named population {name!r}"
    )


def _plain(value: object) -> object:
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, float):
        return round(value, 4)
    return value


def _lopo_summary(rows: list[dict]) -> dict[str, dict[str, float]]:
    """Per compared metric and condition: over the left-out participants who show it, how many
    the population fitted on the others predicts closer than the default population does, and
    each one's mean absolute error."""
    from robosuite_sa.fit.people import COMPARED

    out: dict[str, dict[str, float]] = {}
    for row in rows:
        values = (row["actual"], row["predicted"], row["default"])
        if row["metric"] not in COMPARED or not all(math.isfinite(v) for v in values):
            continue
        cell = out.setdefault(
            f"{row['metric']}/{row['condition']}",
            {"participants": 0, "predicted_closer": 0, "mae_predicted": 0.0, "mae_default": 0.0},
        )
        cell["participants"] += 1
        cell["predicted_closer"] += abs(values[1] - values[0]) < abs(values[2] - values[0])
        cell["mae_predicted"] += abs(values[1] - values[0])
        cell["mae_default"] += abs(values[2] - values[0])
    for cell in out.values():
        for key in ("mae_predicted", "mae_default"):
            cell[key] = round(cell[key] / cell["participants"], 4)
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--logs", required=True, help="a log directory (episodes.json + CSVs)")
    parser.add_argument("--population", default=None, help="NAME or population file")
    parser.add_argument("--participants", type=int, default=6, help="simulated participants")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--leave-one-out", action="store_true")
    parser.add_argument("--figure", type=Path, default=None, help="also draw the comparison")
    parser.add_argument(
        "--arm",
        choices=("log", "sim"),
        default="log",
        help="log: the simulated arm at the log's speed and its robot's top speed (default); "
        "sim: robosuite's Panda at its own speed, the robot no faster than the person",
    )
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.WARNING)

    from robosuite_sa.errors import RobosuiteSAError
    from robosuite_sa.fit.logs import read_log_directory
    from robosuite_sa.fit.people_sim import compare, leave_one_participant_out, log_arm
    from robosuite_sa.operators.participant_model import ParticipantDistribution

    started = time.perf_counter()
    try:
        logs, _ = read_log_directory(Path(args.logs))
        fitted, how = _population(args.population, logs)
    except RobosuiteSAError as exc:
        print(f"bench_people: {exc}", file=sys.stderr)
        return 2
    from robosuite_sa.study.runner import Arm

    arm = log_arm(logs) if args.arm == "log" else Arm()
    rows, studies = compare(
        logs,
        {"default": ParticipantDistribution(), "fitted": fitted},
        participants=args.participants,
        seed=args.seed,
        workers=args.workers,
        arm=arm,
    )
    if args.figure is not None:
        from robosuite_sa.fit.people import from_log, plot_comparison

        plot_comparison(
            [from_log(log) for log in logs], {n: s.traces for n, s in studies.items()}, args.figure
        )
    closest = {"default": 0, "fitted": 0, "tie": 0}
    for row in rows:
        print(json.dumps({k: _plain(v) for k, v in row.items()}), flush=True)
        if row.get("closest") in closest:
            closest[row["closest"]] += 1
    if args.leave_one_out:
        lopo = leave_one_participant_out(
            logs, participants=args.participants, seed=args.seed, workers=args.workers, arm=arm
        )
        for row in lopo:
            print(json.dumps({k: _plain(v) for k, v in row.items()}), flush=True)
        print(json.dumps({"leave_one_out_summary": _lopo_summary(lopo)}), flush=True)
    summary = {
        "logs": str(args.logs),
        "episodes": len(logs),
        "fitted": how,
        "simulated_participants": args.participants,
        "arm": {
            "which": args.arm,
            "arm_scale": arm.scale,
            "robot_speed": arm.robot_speed,
            "inference_scale": arm.inference_scale,
        },
        "compared_rows": sum(1 for r in rows if r["compared"]),
        "closest": closest,
        "wall_s": round(time.perf_counter() - started, 1),
    }
    print(json.dumps({"summary": summary}), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
