"""Env steps per second of the tasks against robosuite's Lift/Panda, and reset times.

Every env is built headless without cameras (Panda, default OSC_POSE controller) and driven
with the same seeded random actions. Envs are measured in interleaved rounds, so that load
from other processes hits all of them alike; the figure per env is its best round. The
ratio column is the task's steps/s over Lift's, measured in this same run (target >= 0.8).

Usage:
    MUJOCO_GL=egl python benchmarks/bench_envs.py [--steps 300] [--rounds 3] [--resets 5]
"""

from __future__ import annotations

import argparse
import os
import time
from typing import Any

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("PYOPENGL_PLATFORM", "egl")

import numpy as np
import robosuite as suite

import robosuite_sa  # noqa: F401  (registers the tasks)

ENVS: tuple[tuple[str, dict[str, Any]], ...] = (
    ("Lift", {}),
    ("Seasoning", {"target": "salt"}),
    ("Drink", {}),
    ("Utensil", {"target": "spoon"}),
    ("ReachCube", {"layout": 0}),
)


def make(name: str, options: dict[str, Any]) -> Any:
    return suite.make(
        name,
        robots="Panda",
        has_renderer=False,
        has_offscreen_renderer=False,
        use_camera_obs=False,
        ignore_done=True,
        seed=0,
        **options,
    )


def steps_per_second(env: Any, actions: np.ndarray, markers: bool = False) -> float:
    env.reset()
    belief = None
    if markers:
        n = len(env.goals())
        belief = np.full(n, 1.0 / n)
    start = time.process_time()
    for a in actions:
        env.step(a)
        if markers:
            env.set_goal_markers(belief)
    return len(actions) / (time.process_time() - start)


def reset_seconds(env: Any, n: int) -> float:
    times = []
    for _ in range(n):
        start = time.process_time()
        env.reset()
        times.append(time.process_time() - start)
    return float(np.median(times))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=150, help="env steps per measurement")
    parser.add_argument("--rounds", type=int, default=4, help="rounds per task")
    parser.add_argument("--resets", type=int, default=5, help="resets timed per env")
    args = parser.parse_args()

    rng = np.random.default_rng(0)
    actions = rng.uniform(-1.0, 1.0, size=(args.steps, 7)) * np.array([0.3] * 6 + [1.0])
    envs = {name: make(name, opts) for name, opts in ENVS}
    lift_env = envs["Lift"]
    sps: dict[str, list[float]] = {name: [] for name in envs}
    ratio: dict[str, list[float]] = {name: [] for name in envs}
    ratio_markers: dict[str, list[float]] = {name: [] for name in envs}
    for _ in range(args.rounds):
        for name, env in envs.items():
            if name == "Lift":
                continue
            lift = steps_per_second(lift_env, actions)
            task = steps_per_second(env, actions)
            with_markers = steps_per_second(env, actions, markers=True)
            sps["Lift"].append(lift)
            sps[name].append(task)
            ratio[name].append(task / lift)
            ratio_markers[name].append(with_markers / lift)
    resets = {name: reset_seconds(env, args.resets) for name, env in envs.items()}
    goal_us = {}
    for name, env in envs.items():
        if name == "Lift":
            continue
        env.reset()
        start = time.process_time()
        for _ in range(2000):
            env.goals()
        goal_us[name] = (time.process_time() - start) / 2000 * 1e6

    print(f"cpu count {os.cpu_count()}, load average {os.getloadavg()[0]:.2f}")
    print(
        f"{args.steps} steps, {args.rounds} rounds (medians), {args.resets} resets (median), "
        "CPU seconds"
    )
    print(
        f"{'env':<10} {'steps/s':>8} {'vs Lift':>8} {'markers':>8} {'reset s':>8} "
        f"{'goals() us':>10}"
    )
    med = {name: float(np.median(v)) if v else 1.0 for name, v in ratio.items()}
    med_m = {name: float(np.median(v)) if v else float("nan") for name, v in ratio_markers.items()}
    for name in envs:
        markers = "-" if name == "Lift" else f"{med_m[name]:.2f}"
        goals = "-" if name == "Lift" else f"{goal_us[name]:.1f}"
        print(
            f"{name:<10} {np.median(sps[name]):8.1f} {med[name]:8.2f} {markers:>8} "
            f"{resets[name]:8.2f} {goals:>10}"
        )
    print("vs Lift: task steps/s over Lift's; markers: the same with set_goal_markers every step")
    for env in envs.values():
        env.close()


if __name__ == "__main__":
    main()
