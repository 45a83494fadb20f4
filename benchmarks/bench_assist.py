"""How long one SharedAutonomy.step takes, against one robosuite Lift/Panda env.step.

Run: ``python benchmarks/bench_assist.py`` (prints a table; no assertions).
Targets (issue #2): at most 30 us for 9 goals, and at most 1% of an env step.
"""

from __future__ import annotations

import os
import time

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("PYNPUT_BACKEND", "dummy")

import numpy as np

from robosuite_sa.assist import AssistConfig, GoalSet, SharedAutonomy


def median_step_seconds(n_goals: int, mode: str, normalizer: str, reps: int = 5000) -> float:
    rng = np.random.default_rng(0)
    goals = GoalSet([f"g{i}" for i in range(n_goals)], rng.uniform(-0.5, 0.5, (n_goals, 3)))
    sa = SharedAutonomy(AssistConfig.paper(mode, normalizer=normalizer))
    sa.reset(goals)
    eefs = rng.uniform(-0.5, 0.5, (reps, 3))
    acts = rng.uniform(-1, 1, (reps, 3))
    times = np.empty(reps)
    for i in range(reps):
        t0 = time.perf_counter()
        sa.step(eefs[i], acts[i])
        times[i] = time.perf_counter() - t0
    return float(np.median(times))


def median_env_step_seconds(steps: int = 300) -> float:
    import robosuite as suite

    env = suite.make(
        "Lift",
        robots="Panda",
        has_renderer=False,
        has_offscreen_renderer=False,
        use_camera_obs=False,
        horizon=steps + 10,
    )
    env.reset()
    action = np.zeros(env.action_dim)
    times = np.empty(steps)
    for i in range(steps):
        t0 = time.perf_counter()
        env.step(action)
        times[i] = time.perf_counter() - t0
    env.close()
    return float(np.median(times))


def main() -> None:
    env_step = median_env_step_seconds()
    print(f"Lift/Panda env.step median: {env_step * 1e3:.2f} ms")
    print(f"{'goals':>5} {'mode':>9} {'normaliser':>10} {'step us':>8} {'of env.step':>11}")
    for g in (2, 5, 9, 20):
        for mode, norm in (("aligned", "exact"), ("learning", "exact"), ("aligned", "none")):
            t = median_step_seconds(g, mode, norm)
            print(f"{g:>5} {mode:>9} {norm:>10} {t * 1e6:>8.1f} {t / env_step:>10.2%}")


if __name__ == "__main__":
    main()
