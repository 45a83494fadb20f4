"""The scripted oracle on every task and single-arm robot: success, steps, CPU seconds.

Each robot is built headless with the gripper the tasks give it when ``gripper_types`` is
left default (``robosuite_sa.envs.RECOMMENDED_GRIPPERS``), or with ``--gripper NAME`` for
all; every task is run once (seed 7, robosuite's default horizon of 1000 steps). Printed per
run: success, the steps to success, the last phase, and the CPU time (``time.process_time``,
less disturbed by other processes than wall time), with the load average.

Usage:
    MUJOCO_GL=egl python benchmarks/bench_robots.py [--robots Panda UR5e ...] [--tasks ...]
        [--gripper default|Robotiq140Gripper|...]
"""

from __future__ import annotations

import argparse
import logging
import os
import time

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("PYOPENGL_PLATFORM", "egl")

import robosuite as suite

import robosuite_sa  # noqa: F401  (registers the tasks)
from robosuite_sa.envs import TASKS
from robosuite_sa.envs.oracle import run_oracle

ROBOTS = ("Panda", "UR5e", "Sawyer", "Kinova3", "IIWA", "Jaco", "XArm7")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robots", nargs="+", default=list(ROBOTS))
    parser.add_argument("--tasks", nargs="+", default=list(TASKS))
    parser.add_argument("--gripper", default=None, help="gripper_types for every robot")
    args = parser.parse_args()
    logging.getLogger("robosuite_logs").setLevel(logging.WARNING)
    print(f"load average {os.getloadavg()[0]:.2f}")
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
