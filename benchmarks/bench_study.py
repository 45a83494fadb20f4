"""Study throughput: simulated episodes per minute with 1 and with 2 worker processes, and
the full Study 2's wall time.

Run: ``python benchmarks/bench_study.py [--participants 4] [--horizon 300] [--no-full]``
(prints a table; no assertions). Both small runs are the same study (Utensil, the four
default modes) measured in this one process, so the ratio is meaningful even on a shared
machine; the parallel efficiency is ``(rate with 2 workers) / (2 x rate with 1 worker)``.
Then, unless ``--no-full``, the full default Study 2 (12 participants x 3 tasks x 4 modes,
teleop included, horizon 1000) with 2 workers: the target is at most 5 minutes on an idle
2-core machine. Episodes end at success or the horizon, so the time depends on the operator
and the assistance as much as on the simulator.
"""

from __future__ import annotations

import argparse
import os
import time

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
os.environ.setdefault("PYNPUT_BACKEND", "dummy")

from robosuite_sa.study.runner import run_study, study_preset


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--participants", type=int, default=4)
    parser.add_argument("--horizon", type=int, default=300)
    parser.add_argument("--task", default="Utensil")
    parser.add_argument("--no-full", action="store_true", help="skip the full Study 2 run")
    args = parser.parse_args()
    print(f"CPUs: {os.cpu_count()}, load average: {os.getloadavg()}")
    rates: dict[int, float] = {}
    for workers in (1, 2):
        spec = study_preset(
            "study2", participants=args.participants, tasks=[args.task], horizon=args.horizon
        )
        started = time.perf_counter()
        result = run_study(spec, workers=workers, progress=False)
        wall = time.perf_counter() - started
        steps = sum(r["steps"] for r in result.rows)
        rates[workers] = len(result.rows) / wall * 60.0
        print(
            f"workers={workers}: {len(result.rows)} episodes, {steps} control steps in "
            f"{wall:.1f} s -> {rates[workers]:.1f} episodes/min, {steps / wall:.0f} steps/s"
        )
    efficiency = rates[2] / (2.0 * rates[1])
    print(f"parallel efficiency (2 workers): {efficiency:.0%}")
    if not args.no_full:
        spec = study_preset("study2")
        print(f"load average before the full Study 2: {os.getloadavg()}")
        started = time.perf_counter()
        result = run_study(spec, workers=2, progress=False)
        wall = time.perf_counter() - started
        steps = sum(r["steps"] for r in result.rows)
        print(
            f"full Study 2 ({spec.participants} participants x {len(spec.conditions)} tasks x "
            f"{len(spec.modes)} modes = {len(result.rows)} episodes, {steps} steps), 2 workers: "
            f"{wall / 60:.2f} min (target <= 5 min idle)"
        )
    print(f"load average after: {os.getloadavg()}")


if __name__ == "__main__":
    main()
