"""The scripted oracle on every task and single-arm robot: success, steps, CPU seconds.

Each robot is built headless with the gripper the tasks give it when ``gripper_types`` is
left default (``robosuite_sa.envs.RECOMMENDED_GRIPPERS``), or with ``--gripper NAME`` for
all; every task is run once (seed 7, robosuite's default horizon of 1000 steps). Printed per
run: success, the steps to success, the last phase, and the CPU time (``time.process_time``,
less disturbed by other processes than wall time), with the load average.

With ``--k`` it instead measures each robot's ``k`` (``AssistConfig.k``, metres of
end-effector travel per unit of OSC_POSE position action per control step): from a reset of
ReachCube at 20 Hz, a steady unit push along +x, -y and +z in turn, the mean travel per
step over the last ``--k-steps`` of ``2 * --k-steps`` steps (the arm has reached its steady
speed by then). Panda's is ``PANDA_K_20HZ``.

Usage:
    MUJOCO_GL=egl python benchmarks/bench_robots.py [--robots Panda UR5e ...] [--tasks ...]
        [--gripper default|Robotiq140Gripper|...] [--k [--k-steps 10]]
"""

from __future__ import annotations

import argparse
import logging
import os
import time

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("PYOPENGL_PLATFORM", "egl")

import numpy as np
import robosuite as suite

import robosuite_sa  # noqa: F401  (registers the tasks)
from robosuite_sa.assist.config import PANDA_K_20HZ
from robosuite_sa.envs import TASKS
from robosuite_sa.envs.oracle import run_oracle

ROBOTS = ("Panda", "UR5e", "Sawyer", "Kinova3", "IIWA", "Jaco", "XArm7")


def measure_k(robot: str, steps: int) -> list[float]:
    """Steady metres per step per unit action of ``robot``, along +x, -y and +z (see above)."""
    env = suite.make(
        "ReachCube",
        robots=robot,
        has_renderer=False,
        has_offscreen_renderer=False,
        use_camera_obs=False,
        control_freq=20,
        seed=0,
    )
    ks = []
    for axis, sign in ((0, 1.0), (1, -1.0), (2, 1.0)):
        env.reset()
        action = np.zeros(env.action_dim)
        action[axis] = sign
        trail = []
        for _ in range(2 * steps):
            env.step(action)
            trail.append(env.eef_pos())
        ks.append(float(np.linalg.norm(trail[-1] - trail[-steps - 1]) / steps))
    env.close()
    return ks


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robots", nargs="+", default=list(ROBOTS))
    parser.add_argument("--tasks", nargs="+", default=list(TASKS))
    parser.add_argument("--gripper", default=None, help="gripper_types for every robot")
    parser.add_argument("--k", action="store_true", help="measure each robot's k instead")
    parser.add_argument("--k-steps", type=int, default=10, help="steps averaged for --k")
    args = parser.parse_args()
    logging.getLogger("robosuite_logs").setLevel(logging.WARNING)
    print(f"load average {os.getloadavg()[0]:.2f}")
    if args.k:
        print(f"{'robot':8} {'k +x':>7} {'k -y':>7} {'k +z':>7} {'mean':>7}  (m/step, 20 Hz)")
        for robot in args.robots:
            ks = measure_k(robot, args.k_steps)
            print(f"{robot:8} " + " ".join(f"{k:7.4f}" for k in ks) + f" {np.mean(ks):7.4f}")
        print(f"PANDA_K_20HZ = {PANDA_K_20HZ}")
        return
    print(f"{'robot':8} {'task':10} {'gripper':26} {'success':7} {'steps':>5} {'phase':16} cpu_s")
    for robot in args.robots:
        for task in args.tasks:
            options = {} if args.gripper is None else {"gripper_types": args.gripper}
            started = time.process_time()
            env = suite.make(
                task,
                robots=robot,
                has_renderer=False,
                has_offscreen_renderer=False,
                use_camera_obs=False,
                seed=7,
                **options,
            )
            phases = run_oracle(env)
            success = env.succeeded
            gripper = type(env.robots[0].gripper["right"]).__name__
            env.close()
            cpu = time.process_time() - started
            print(
                f"{robot:8} {task:10} {gripper:26} {success!s:7} {len(phases):5d} "
                f"{phases[-1]:16} {cpu:.1f}"
            )
    print(f"load average {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
