"""Helpers for the env tests: building envs headless and running the oracle."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from helpers import make_env

from robosuite_sa.envs.oracle import Oracle

__all__ = ["Trace", "distinct", "make_env", "run_oracle_trace"]


@dataclass
class Trace:
    """What happened at every step of an oracle run."""

    phases: list[str] = field(default_factory=list)
    intended: list[str] = field(default_factory=list)
    goal_names: list[tuple[str, ...]] = field(default_factory=list)
    success: list[bool] = field(default_factory=list)
    rewards: list[float] = field(default_factory=list)
    done: bool = False


def run_oracle_trace(env: Any) -> Trace:
    """Reset ``env`` and run the oracle to success or the horizon, recording a trace."""
    env.reset()
    oracle = Oracle(env)
    trace = Trace()
    for _ in range(env.horizon):
        _, reward, done, info = env.step(oracle.act())
        goals = env.goals()
        trace.phases.append(env.task_phase)
        trace.intended.append(env.intended_goal)
        trace.goal_names.append(goals.names)
        trace.success.append(bool(info["success"]))
        trace.rewards.append(float(reward))
        if trace.success[-1] or done:
            trace.done = done
            break
    return trace


def distinct(seq: list[str]) -> list[str]:
    """``seq`` with consecutive repeats collapsed."""
    out: list[str] = []
    for s in seq:
        if not out or out[-1] != s:
            out.append(s)
    return out
