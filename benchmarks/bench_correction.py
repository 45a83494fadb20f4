"""Correcting the robot between close goals: steps until the right goal leads, per mode.

Run: ``python benchmarks/bench_correction.py [--part core|env|both] [--tasks Seasoning Utensil]
[--priors 0.6 0.8 0.95] [--angles 5 10 20 30 45 90]`` (prints figures; no assertions).

**core**: the assistance core alone (``AssistConfig.preset(preset, mode)``), two goals 0.3 m
from the arm at ``angle`` degrees apart, the belief ``prior`` on the wrong one, a steady full
push straight at the right one, the arm held still: how many 20 Hz steps until the right goal
leads. Every mode and both presets, and ``aligned`` under each of its readings
(``aligned_model``: ``release``, the package's; ``away``, the reading before issue 33, whose
rebuttal is only the part of a push pointing away from a goal; ``paper``, the literal model).
One JSON line per cell: ``{"part": "core", "preset", "mode", "reading", "angle_deg", "prior",
"steps"}`` (``steps`` null: not within 5000).

**env**: the kitchen (robosuite's Panda under the shared-autonomy wrapper, preset ``paper``):
Seasoning's salt and pepper, Utensil's spoon and fork, the same env seed in every mode. Two
starts: ``reach``, a simulated reach toward the wrong item (a steady push of
``--reach-size``, 0.3 by default, at its approach target) until the belief in it reaches the
prior (0.8 by default; at most 200 steps); ``start``, the belief set to the prior on the
wrong item (the rest shared evenly) with the arm at its start pose, where the pair is closest
in angle. Then a steady full push at the right item's target: the steps until the right item
leads, and how far the robot pulled the arm toward the wrong item meanwhile (cm: the largest
displacement off the line to the right item, toward the wrong one). One JSON line per task,
pair, start and mode: ``{"part": "env", "task", "start", "wrong", "right", "mode", "reading",
"reach_steps", "prior_reached", "angle_deg", "steps", "toward_wrong_cm"}`` (``angle_deg``:
between the two items' targets, seen from the arm when the push begins).
"""

from __future__ import annotations

import argparse
import json
import logging
import math
import os
import sys

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("PYOPENGL_PLATFORM", "egl")

import numpy as np

from robosuite_sa.assist import AssistConfig, GoalSet, SharedAutonomy

#: The readings of the core table: (mode, aligned_model) and the label printed.
READINGS = (
    ("teleop", "release", "teleop"),
    ("learning", "release", "learning"),
    ("communication", "release", "communication"),
    ("aligned", "release", "aligned"),
    ("aligned", "away", "aligned (away, before)"),
    ("aligned", "paper", "aligned (paper literal)"),
)
#: The pairs of the env part: task, wrong item, right item.
PAIRS = {
    "Seasoning": (("pepper", "salt"), ("salt", "pepper")),
    "Utensil": (("spoon", "fork"), ("fork", "spoon")),
}
CORE_LIMIT = 5000
ENV_LIMIT = 400
REACH_LIMIT = 200


def core_steps(cfg: AssistConfig, angle_deg: float, prior: float) -> int | None:
    """Steps until the right goal leads (the arm still at the origin)."""
    a = math.radians(angle_deg)
    goals = np.array([[0.3, 0.0, 0.0], [0.3 * math.cos(a), 0.3 * math.sin(a), 0.0]])
    sa = SharedAutonomy(cfg)
    sa.reset(GoalSet(["wrong", "right"], goals), [prior, 1.0 - prior])
    push = goals[1] / np.linalg.norm(goals[1])
    for n in range(1, CORE_LIMIT + 1):
        b = sa.step(np.zeros(3), push).belief
        if b[1] > b[0]:
            return n
    return None


def core_rows(angles: list[float], priors: list[float]) -> list[dict]:
    rows = []
    for preset in ("paper", "reference"):
        for mode, reading, label in READINGS:
            cfg = AssistConfig.preset(preset, mode, aligned_model=reading)
            for prior in priors:
                for angle in angles:
                    rows.append(
                        {
                            "part": "core",
                            "preset": preset,
                            "mode": mode,
                            "reading": label,
                            "angle_deg": angle,
                            "prior": prior,
                            "steps": core_steps(cfg, angle, prior),
                        }
                    )
    return rows


def _push_toward(wrapper, target: np.ndarray, action_dim: int, size: float = 1.0) -> np.ndarray:
    """A push of ``size`` (world frame) at ``target``, as the env's action (the controller's
    frame)."""
    base = wrapper.env
    d = target - base.eef_pos()
    a = np.zeros(action_dim)
    a[:3] = size * wrapper.base_rotation().T @ (d / max(np.linalg.norm(d), 1e-9))
    return a


def _angle_deg(s: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    da, db = a - s, b - s
    c = float(da @ db / (np.linalg.norm(da) * np.linalg.norm(db)))
    return math.degrees(math.acos(max(-1.0, min(1.0, c))))


def env_rows(tasks: list[str], prior: float, seed: int, reach_size: float) -> list[dict]:
    import robosuite as suite

    import robosuite_sa  # noqa: F401  (registers the tasks)
    from robosuite_sa.wrappers import SharedAutonomyWrapper

    rows = []
    for task in tasks:
        for wrong, right in PAIRS[task]:
            for start_from in ("reach", "start"):
                for mode, reading, label in READINGS[:5]:
                    env = suite.make(
                        task,
                        robots="Panda",
                        has_renderer=False,
                        has_offscreen_renderer=False,
                        use_camera_obs=False,
                        control_freq=20,
                        seed=seed,
                    )
                    wrapper = SharedAutonomyWrapper(
                        env, AssistConfig.paper(mode, aligned_model=reading)
                    )
                    wrapper.reset()
                    row = _correct(wrapper, wrong, right, prior, reach_size, start_from)
                    env.close()
                    rows.append(
                        {
                            "part": "env",
                            "task": task,
                            "start": start_from,
                            "wrong": wrong,
                            "right": right,
                            "mode": mode,
                            "reading": label,
                            **row,
                        }
                    )
    return rows


def _correct(wrapper, wrong: str, right: str, prior: float, reach_size: float, start: str) -> dict:
    """One correction in the env (module docstring): ``start`` ``reach`` (a reach toward
    ``wrong`` until its belief reaches ``prior``) or ``start`` (the belief set to ``prior`` on
    ``wrong`` at the start pose, the rest shared evenly, no reach)."""
    env = wrapper.env
    dim = env.action_dim
    names = list(env.assist_targets().names)
    iw, ir = names.index(wrong), names.index(right)
    reach, reached = 0, False
    if start == "start":
        b0 = np.full(len(names), (1.0 - prior) / (len(names) - 1))
        b0[iw] = prior
        wrapper.assist.reset(env.assist_targets(), b0)
        reached = True
    while not reached and reach < REACH_LIMIT:
        target = env.assist_targets().positions[iw]
        _, _, _, info = wrapper.step(_push_toward(wrapper, target, dim, reach_size))
        reach += 1
        reached = info["assist"]["belief"][wrong] >= prior
    s0 = env.eef_pos().copy()
    targets = env.assist_targets().positions
    to_w = (targets[iw] - s0) / np.linalg.norm(targets[iw] - s0)
    to_r = (targets[ir] - s0) / np.linalg.norm(targets[ir] - s0)
    side = to_w - (to_w @ to_r) * to_r  # off the line to the right item, toward the wrong one
    side /= max(np.linalg.norm(side), 1e-12)
    pulled, steps = 0.0, None
    for n in range(1, ENV_LIMIT + 1):
        target = env.assist_targets().positions[ir]
        _, _, _, info = wrapper.step(_push_toward(wrapper, target, dim))
        pulled = max(pulled, float((env.eef_pos() - s0) @ side))
        b = info["assist"]["belief"]
        if max(b, key=b.__getitem__) == right:
            steps = n
            break
    return {
        "reach_steps": reach,
        "prior_reached": reached,
        "angle_deg": round(_angle_deg(s0, targets[iw], targets[ir]), 1),
        "steps": steps,
        "toward_wrong_cm": round(100.0 * pulled, 2),
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--part", choices=("core", "env", "both"), default="both")
    parser.add_argument("--tasks", nargs="+", default=list(PAIRS), choices=list(PAIRS))
    parser.add_argument("--angles", nargs="+", type=float, default=[5, 10, 20, 30, 45, 90])
    parser.add_argument("--priors", nargs="+", type=float, default=[0.6, 0.8, 0.95])
    parser.add_argument("--env-prior", type=float, default=0.8)
    parser.add_argument("--reach-size", type=float, default=0.3)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.WARNING)
    rows = []
    if args.part in ("core", "both"):
        rows += core_rows(args.angles, args.priors)
    if args.part in ("env", "both"):
        rows += env_rows(args.tasks, args.env_prior, args.seed, args.reach_size)
    for row in rows:
        print(json.dumps(row), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
