"""Nobody touches the stick: does the arm set off, does the belief move? (issue 25)

Each task on Panda (default Seasoning), ``AssistConfig.paper(mode)``, the wrapper stepped with
a zero action for 400 steps (20 s) from reset, as at the start of every trial while a person
reads the screen.
Prints per mode the step at which the arm had moved 5 cm, alpha reached 0.9 and one goal 0.9,
and the state after 400 steps; then, with the core alone, how much belief a zero input moves
per step in `learning` and `communication` under the per-goal normaliser the model used
before (``-log Z_i(w = 1, D_i)``), for the kitchen's goal geometries along the approach to
each item, against what the model reads now.

    python benchmarks/idle_start.py [--tasks Seasoning Drink Utensil] [--steps 400] [--literal]

``--literal`` runs the paper's literal arbitration rule (``wait_for_input=False``). It ends
with one JSON line of the figures, keyed by task.
"""

from __future__ import annotations

import argparse
import json
import os

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("PYNPUT_BACKEND", "dummy")

import numpy as np

from robosuite_sa import AssistConfig, SharedAutonomyWrapper
from robosuite_sa.assist import SharedAutonomy, model
from robosuite_sa.scripts._common import SessionConfig, make_session_env

MODES = ("learning", "communication", "aligned")


def first(values: list[float], threshold: float) -> int | None:
    return next((i + 1 for i, v in enumerate(values) if v >= threshold), None)


def idle_episode(env, mode: str, steps: int, literal: bool) -> dict:
    extra = {"wait_for_input": False} if literal else {}
    if literal and "wait_for_input" not in AssistConfig.__dataclass_fields__:
        extra = {}  # a checkout from before the rule: the literal rule is all there is
    wrapper = SharedAutonomyWrapper(env, AssistConfig.paper(mode, **extra))
    env.reseed(0) if hasattr(env, "reseed") else None
    wrapper.reset()
    start = env.eef_pos().copy()
    prior = wrapper.assist.belief
    moved, alphas, tops = [], [], []
    action = np.zeros(env.action_dim)
    action[-1] = -1.0  # the gripper button is not pressed: open
    for _ in range(steps):
        _, _, _, info = wrapper.step(action)
        moved.append(float(np.linalg.norm(env.eef_pos() - start)))
        alphas.append(float(info["assist"]["alpha"]))
        tops.append(max(info["assist"]["belief"].values()))
    belief = info["assist"]["belief"]
    top = max(belief, key=belief.get)
    return {
        "mode": mode,
        "moved_5cm_step": first(moved, 0.05),
        "alpha_0.9_step": first(alphas, 0.9),
        "goal_0.9_step": first(tops, 0.9),
        "top_goal": top,
        "top_belief": round(belief[top], 3),
        "belief_change": float(np.abs(np.array(list(belief.values())) - prior).max()),
        "alpha": round(alphas[-1], 3),
        "moved_m": round(moved[-1], 5),
    }


def zero_input_drift(env) -> dict:
    """Per-step belief change of a zero input along the approach to each item (core alone)."""
    cfg = AssistConfig.paper("learning")
    env.reseed(0)
    env.reset()
    targets = env.assist_targets()
    start = env.eef_pos().copy()
    old_max, new_max = 0.0, 0.0
    for goal in targets.positions:
        for frac in np.linspace(0.0, 0.97, 30):  # from the start to just short of the item
            s = start + frac * (goal - start)
            off = model.goal_offsets(s, targets.positions)
            uniform = np.full(len(targets), 1.0 / len(targets))
            old = model.log_likelihood(off, np.zeros(3), np.ones(len(targets)), cfg.beta, cfg.k)
            old_post = model.update_belief(uniform, old, cfg.max_belief)
            old_max = max(old_max, float(np.abs(old_post - uniform).max()))
            sa = SharedAutonomy(cfg)
            sa.reset(targets)
            new_max = max(new_max, float(np.abs(sa.step(s, np.zeros(3)).belief - uniform).max()))
    return {"per_goal_normaliser_max_db_per_step": old_max, "model_max_db_per_step": new_max}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--steps", type=int, default=400)
    parser.add_argument("--literal", action="store_true", help="wait_for_input=False")
    parser.add_argument("--tasks", nargs="+", default=["Seasoning"], help="kitchen tasks")
    args = parser.parse_args()
    figures = {}
    for task in args.tasks:
        figures[task] = idle_task(task, args.steps, args.literal)
    print(json.dumps(figures))


def idle_task(task: str, steps: int, literal: bool) -> dict:
    env = make_session_env(SessionConfig(task=task, mode="aligned"), ignore_done=True)
    rows = [idle_episode(env, mode, steps, literal) for mode in MODES]
    print(
        f"{task}/Panda, zero action for {steps} steps from reset"
        f"{' (literal rule)' if literal else ''}:"
    )
    print("| mode | arm moved 5 cm | alpha >= 0.9 | one goal >= 0.9 | after the last step |")
    print("|---|---|---|---|---|")
    for r in rows:

        def step(key: str, r: dict = r) -> str:
            return "never" if r[key] is None else f"step {r[key]}"

        print(
            f"| {r['mode']} | {step('moved_5cm_step')} | {step('alpha_0.9_step')} | "
            f"{step('goal_0.9_step')} | {r['top_goal']} {r['top_belief']}, alpha {r['alpha']}, "
            f"arm moved {1000 * r['moved_m']:.1f} mm, belief changed by "
            f"{r['belief_change']:.2g} |"
        )
    drift = zero_input_drift(env)
    print(
        "zero input, core alone, along the approach to each item: the per-goal normaliser "
        f"moved the belief by up to {drift['per_goal_normaliser_max_db_per_step']:.4f} per step "
        f"in learning/communication; the model now: {drift['model_max_db_per_step']:.2g}"
    )
    env.close()
    return {"idle": rows, "zero_input": drift}


if __name__ == "__main__":
    main()
