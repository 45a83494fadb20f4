"""Study throughput: simulated episodes per minute with 1 and with 2 worker processes.

Run: ``python benchmarks/bench_study.py [--participants 4] [--horizon 300]`` (prints a
table; no assertions). Both runs are the same small study (Utensil, three modes) measured
in this one process, so the ratio is meaningful even on a shared machine; the parallel
efficiency is ``(rate with 2 workers) / (2 x rate with 1 worker)``. Episodes end at success
or the horizon, so the rate depends on the operator as much as on the simulator.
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
    print(f"load average after: {os.getloadavg()}")


if __name__ == "__main__":
    main()
