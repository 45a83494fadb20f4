"""Env steps per second of the tasks against robosuite's Lift/Panda, and reset times.

Every env is built headless without cameras (Panda, default OSC_POSE controller) and driven
with the same seeded random actions. Time is the process's CPU time (``time.process_time``),
so that other processes sharing the CPU slow the figures less than wall time would. Envs are
measured in rounds; in each round Lift is measured right before every task. Printed per env:
the best round (like ``timeit``: the least disturbed by other processes) and its ratio to
Lift's best round; as a check on drift, the median over rounds of the ratio of adjacent
Lift/task measurements; the ratio with ``set_goal_markers`` called every step; the median
reset time; and the cost of one ``goals()`` call. Target: ratio >= 0.8. Last, the kitchen's
grasp check (run every control step) against the ``np.isin`` version it replaced, on the same
contacts.

Usage:
    MUJOCO_GL=egl python benchmarks/bench_envs.py [--steps 150] [--rounds 5] [--resets 5]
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
    """CPU-time steps/s over ``actions`` from a fresh reset, optionally showing markers."""
    env.reset()
    belief = None
    if markers:
        n = len(env.goals())
        belief = np.full(n, 1.0 / n)
    start = time.process_time()
    for a in actions:
        env.step(a)
        if belief is not None:
            env.set_goal_markers(belief)
    return len(actions) / (time.process_time() - start)


def reset_seconds(env: Any, n: int) -> float:
    """Median CPU seconds of ``env.reset()`` (a hard reset: the model is rebuilt)."""
    times = []
    for _ in range(n):
        start = time.process_time()
        env.reset()
        times.append(time.process_time() - start)
    return float(np.median(times))


def goals_microseconds(env: Any, n: int = 2000) -> float:
    env.reset()
    start = time.process_time()
    for _ in range(n):
        env.goals()
    return (time.process_time() - start) / n * 1e6


def grasp_check_microseconds(env: Any, actions: np.ndarray, n: int = 2000) -> tuple[float, float]:
    """CPU microseconds of ``env._grasped`` and of the ``np.isin`` check it replaced, alternating,
    on the contacts after ``actions`` (the ``np.isin`` version's ids looked up untimed)."""
    env.reset()
    for a in actions:
        env.step(a)
    name, d, m = env.target, env.sim.data, env.sim.model
    gripper = env.robots[0].gripper[env.robots[0].arms[0]]
    item = np.array([m.geom_name2id(g) for g in env.items[name].obj.contact_geoms])
    pads = [
        np.array([m.geom_name2id(g) for g in gripper.important_geoms[k]])
        for k in ("left_fingerpad", "right_fingerpad")
    ]

    def isin() -> bool:
        if d.ncon == 0:
            return False
        g1, g2 = d.contact.geom1[: d.ncon], d.contact.geom2[: d.ncon]
        for pad in pads:
            hit = (np.isin(g1, pad) & np.isin(g2, item)) | (np.isin(g2, pad) & np.isin(g1, item))
            if not hit.any():
                return False
        return True

    assert env._grasped(name) == isin()
    times: dict[str, list[float]] = {"masks": [], "isin": []}
    for _ in range(5):
        for label, check in (("masks", lambda: env._grasped(name)), ("isin", isin)):
            start = time.process_time()
            for _ in range(n // 5):
                check()
            times[label].append((time.process_time() - start) / (n // 5) * 1e6)
    return min(times["masks"]), min(times["isin"])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=150, help="env steps per measurement")
    parser.add_argument("--rounds", type=int, default=5, help="rounds per task")
    parser.add_argument("--resets", type=int, default=5, help="resets timed per env")
    args = parser.parse_args()

    rng = np.random.default_rng(0)
    actions = rng.uniform(-1.0, 1.0, size=(args.steps, 7)) * np.array([0.3] * 6 + [1.0])
    envs = {name: make(name, opts) for name, opts in ENVS}
    tasks = [name for name in envs if name != "Lift"]
    sps: dict[str, list[float]] = {name: [] for name in envs}
    sps_markers: dict[str, list[float]] = {name: [] for name in tasks}
    paired: dict[str, list[float]] = {name: [] for name in tasks}
    for _ in range(args.rounds):
        for name in tasks:
            lift = steps_per_second(envs["Lift"], actions)
            task = steps_per_second(envs[name], actions)
            sps["Lift"].append(lift)
            sps[name].append(task)
            paired[name].append(task / lift)
            sps_markers[name].append(steps_per_second(envs[name], actions, markers=True))
    resets = {name: reset_seconds(env, args.resets) for name, env in envs.items()}
    goal_us = {name: goals_microseconds(envs[name]) for name in tasks}

    best = {name: max(v) for name, v in sps.items()}
    print(f"cpu count {os.cpu_count()}, load average {os.getloadavg()[0]:.2f}")
    print(f"{args.steps} steps per measurement, {args.rounds} rounds, CPU seconds")
    print(
        f"{'env':<10} {'steps/s':>8} {'vs Lift':>8} {'paired':>7} {'markers':>8} "
        f"{'reset s':>8} {'goals() us':>10}"
    )
    for name in envs:
        is_task = name != "Lift"
        pair = f"{np.median(paired[name]):.2f}" if is_task else "-"
        markers = f"{max(sps_markers[name]) / best['Lift']:.2f}" if is_task else "-"
        goals = f"{goal_us[name]:.1f}" if is_task else "-"
        print(
            f"{name:<10} {best[name]:8.1f} {best[name] / best['Lift']:8.2f} {pair:>7} "
            f"{markers:>8} {resets[name]:8.2f} {goals:>10}"
        )
    masks, isin = grasp_check_microseconds(envs["Seasoning"], actions[:30])
    ncon = envs["Seasoning"].sim.data.ncon
    print(
        f"grasp check (Seasoning, {ncon} contacts): masks {masks:.1f} us, np.isin {isin:.1f} us,"
        f" ratio {isin / masks:.1f}"
    )
    for env in envs.values():
        env.close()


if __name__ == "__main__":
    main()
