"""The cost of keeping the task's state exact: one position-stage forward per control step.

``SharedAutonomyEnv._post_action`` recomputes positions and contacts (``mj_fwdPosition``) so
that the phase, goals, reward and success of a live step equal those of the same state
restored. This script times Seasoning/Panda steps (process CPU time, seeded random actions)
with it and with it replaced by a no-op, alternating, and prints the best of each and their
ratio, with the load average.

Usage:
    MUJOCO_GL=egl python benchmarks/bench_task_state.py [--steps 150] [--rounds 4]
"""

from __future__ import annotations

import argparse
import os
import time

os.environ.setdefault("MUJOCO_GL", "egl")

import mujoco
import numpy as np
import robosuite as suite

import robosuite_sa  # noqa: F401  (registers the tasks)
import robosuite_sa.envs.base as base


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=150)
    parser.add_argument("--rounds", type=int, default=4)
    args = parser.parse_args()
    env = suite.make(
        "Seasoning",
        robots="Panda",
        has_renderer=False,
        has_offscreen_renderer=False,
        use_camera_obs=False,
        seed=0,
    )
    actions = np.random.default_rng(0).uniform(-1, 1, (args.steps, env.action_dim))
    real = mujoco.mj_fwdPosition

    def run() -> float:
        env.reset()
        started = time.process_time()
        for action in actions:
            env.step(action)
        return time.process_time() - started

    times: dict[str, list[float]] = {"with": [], "without": []}
    try:
        for _ in range(args.rounds):
            base.mujoco.mj_fwdPosition = real
            times["with"].append(run())
            base.mujoco.mj_fwdPosition = lambda m, d: None
            times["without"].append(run())
    finally:
        base.mujoco.mj_fwdPosition = real
    best = {k: min(v) for k, v in times.items()}
    print(f"load average {os.getloadavg()[0]:.2f}")
    print(
        f"{args.steps} steps: with mj_fwdPosition {best['with']:.3f} s, without "
        f"{best['without']:.3f} s, ratio {best['with'] / best['without']:.3f}"
    )


if __name__ == "__main__":
    main()
