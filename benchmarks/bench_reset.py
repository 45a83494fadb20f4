"""What a reset costs: the compiled-model cache and the carried render context, side by side.

Run: ``python benchmarks/bench_reset.py [--task Seasoning] [--resets 8] [--rounds 2]``
(prints figures; no assertions). Every reset of a robosuite task builds a new sim (robosuite's
``hard_reset``); robosuite-sa compiles a task's XML once per process and copies the compiled
model (``envs/compiled.py``), and a copy of the same model keeps the old sim's offscreen render
context (``render/context.py: carry_render_context``), whose making uploads every mesh and
texture. Each variant runs in a fresh process, alternating round by round so that load on the
machine hits all alike: ``robosuite`` (neither: every reset compiles the scene and the robot's
own model and makes a context, as robosuite does), ``cache`` (both models from the cache, a new
context each reset), ``both`` (today's path). Each process
times ``reset()`` plus one 128x128 frame, with and without the offscreen renderer. Ends with one
JSON line of the medians.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("PYOPENGL_PLATFORM", "egl")

VARIANTS = ("robosuite", "cache", "both")


def child(variant: str, task: str, resets: int, offscreen: bool) -> list[float]:
    import robosuite as suite

    import robosuite_sa  # noqa: F401  (registers the tasks)
    from robosuite_sa.envs import base, compiled
    from robosuite_sa.render.context import render

    if variant in ("robosuite", "cache"):
        base.carry_render_context = lambda old, new: False
    if variant == "robosuite":
        compiled.CACHE_SIZE = compiled.ROBOT_CACHE_SIZE = 0
        os.environ[compiled.DISK_CACHE_ENV] = "off"  # the robot's model compiled every time too
    env = suite.make(
        task,
        robots="Panda",
        has_renderer=False,
        has_offscreen_renderer=offscreen,
        use_camera_obs=False,
    )
    env.reset()
    times = []
    for _ in range(resets):
        start = time.perf_counter()
        env.reset()
        if offscreen:
            render(env.sim, "frontview", 128, 128)
        times.append(time.perf_counter() - start)
    env.close()
    return times


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--task", default="Seasoning")
    parser.add_argument("--resets", type=int, default=8)
    parser.add_argument("--rounds", type=int, default=2)
    parser.add_argument(
        "--child", nargs=2, metavar=("VARIANT", "OFFSCREEN"), help=argparse.SUPPRESS
    )
    args = parser.parse_args()
    if args.child:
        variant, offscreen = args.child
        print(json.dumps(child(variant, args.task, args.resets, offscreen == "1")))
        return
    print(f"CPUs: {os.cpu_count()}, load average: {', '.join(f'{x:.2f}' for x in os.getloadavg())}")
    times: dict[tuple[str, bool], list[float]] = {}
    for _ in range(args.rounds):
        for offscreen in (False, True):
            for variant in VARIANTS:
                cmd = [sys.executable, __file__, "--task", args.task, "--resets", str(args.resets)]
                cmd += ["--child", variant, "1" if offscreen else "0"]
                out = subprocess.run(cmd, capture_output=True, text=True, check=True).stdout
                times.setdefault((variant, offscreen), []).extend(json.loads(out.splitlines()[-1]))
    medians = {
        f"{v}_{'render' if o else 'plain'}": statistics.median(t) for (v, o), t in times.items()
    }
    print(f"\n{args.task}, {args.resets} resets x {args.rounds} rounds per variant, median seconds")
    print("| variant | reset | reset + a frame, offscreen renderer |")
    print("|---|---|---|")
    for v in VARIANTS:
        print(f"| {v} | {medians[f'{v}_plain']:.3f} | {medians[f'{v}_render']:.3f} |")
    for kind in ("plain", "render"):
        ratio = medians[f"robosuite_{kind}"] / medians[f"both_{kind}"]
        print(f"{kind}: robosuite's path / today's = {ratio:.2f}")
    print(json.dumps({"task": args.task, "median_s": medians}))


if __name__ == "__main__":
    main()
