"""Headless demo of the assistance core alone: belief and alpha, step by step, in every mode.

A point "end effector" starts 0.4 m from three goals (two of them 0.06 m apart, the
ambiguous pair of the paper's kitchen) and moves by ``k`` metres per unit of blended action
each step. A simple operator pushes toward the goal it wants, with some aiming noise; where
the mode shows the belief, it lets go once the displayed most likely goal is its own and
above 60%, as the paper's first study found people do.

Run: ``robosuite-sa-core-demo [--goal salt] [--steps 80] [--seed 0]``.
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from robosuite_sa.assist import MODES, AssistConfig, GoalSet, SharedAutonomy
from robosuite_sa.checks import check_seed
from robosuite_sa.errors import InvalidConfig, unknown_name

GOALS = GoalSet(
    ["salt", "pepper", "mug"],
    [[0.40, 0.03, 0.0], [0.40, -0.03, 0.0], [0.30, 0.25, 0.0]],
)


@dataclass(frozen=True)
class Episode:
    """One simulated approach: per-step belief in the wanted goal and alpha."""

    mode: str
    belief: np.ndarray
    alpha: np.ndarray
    inputs: int
    reached_at: int | None


def run(mode: str, goal: str, steps: int, seed: int, let_go_at: float = 0.6) -> Episode:
    """Simulate one approach to ``goal`` in ``mode``."""
    rng = np.random.default_rng(seed)
    sa = SharedAutonomy(AssistConfig.paper(mode))
    sa.reset(GOALS)
    k = sa.config.k
    target = GOALS.position(goal)
    s = np.zeros(3)
    belief, alpha, inputs, reached = [], [], 0, None
    for t in range(steps):
        shown = sa.belief if sa.config.shows_belief else None
        lets_go = shown is not None and GOALS.names[int(np.argmax(shown))] == goal
        lets_go = lets_go and float(shown.max()) >= let_go_at
        to_goal = target - s
        dist = float(np.linalg.norm(to_goal))
        if lets_go or dist < 0.01:
            a_h = np.zeros(3)
        else:
            a_h = to_goal / dist + rng.normal(0.0, 0.25, 3) * np.array([1.0, 1.0, 0.0])
            a_h = a_h / max(1.0, float(np.linalg.norm(a_h)))
            inputs += 1
        out = sa.step(s, a_h)
        s = s + k * out.blended_action
        belief.append(out.belief[GOALS.index(goal)])
        alpha.append(out.alpha)
        if reached is None and float(np.linalg.norm(target - s)) < 0.01:
            reached = t + 1
    return Episode(mode, np.array(belief), np.array(alpha), inputs, reached)


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="robosuite-sa-core-demo", description=__doc__.split("\n")[0]
    )
    parser.add_argument("--goal", default="salt", help=f"one of {', '.join(GOALS.names)}")
    parser.add_argument("--steps", type=int, default=80, help="control steps (20 Hz)")
    parser.add_argument("--seed", type=int, default=0, help="the simulated operator's seed")
    args = parser.parse_args(argv)
    if args.goal not in GOALS.names:
        parser.error(str(unknown_name("goal", args.goal, GOALS.names)))
    if args.steps < 1:
        parser.error("--steps must be at least 1")
    try:
        check_seed(args.seed, "--seed")
    except InvalidConfig as exc:
        parser.error(str(exc))

    episodes = [run(mode, args.goal, args.steps, args.seed) for mode in MODES]
    print(f"Approach to {args.goal!r}; goals: {', '.join(GOALS.names)} (paper preset)")
    header = "step " + " ".join(f"{m:>22}" for m in MODES)
    print(header)
    print("     " + " ".join(f"{'b(goal)':>11}{'alpha':>11}" for _ in MODES))
    for t in range(0, args.steps, 5):
        row = " ".join(f"{e.belief[t]:>11.3f}{e.alpha[t]:>11.2f}" for e in episodes)
        print(f"{t + 1:>4} {row}")
    print()
    for e in episodes:
        reached = f"reached in {e.reached_at} steps" if e.reached_at else "not reached"
        print(f"{e.mode:>13}: {e.inputs:>3} operator inputs, {reached}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
