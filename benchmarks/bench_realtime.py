"""Real time at the pad: teleop's control steps, the window's frame rate, input-to-photon.

Run: ``python benchmarks/bench_realtime.py [--seconds 60] [--sizes 512 256]
[--loads idle busy] [--code DIR] [--mode teleop]`` (prints figures; asserts nothing).

Each case (window size x load) runs teleop's own loop (``robosuite_sa.scripts.teleop.run_loop``,
paced at the control rate, the pad read through SDL) in a fresh process, on Seasoning/Panda
from the ``operatorview`` camera, for ``--seconds`` of control, while a thread plays an input
script on the SDL virtual pad as a hand would: the left stick pushed (0.6) for about 0.8 s in
one of four directions, then let go for about 0.7 s, the times jittered so that the changes
fall anywhere in a control period. Load ``busy`` keeps one core busy with a competing process
(a Python spin loop) that the script starts before the case and stops after it.

Figures per case:

- ``on_time_share``: the share of control steps that started within 5 ms of their deadline,
  one control period after the step before (measured outside the loop, at the wrapper's
  ``step``, the same way for any checkout);
- ``period_p50_ms`` / ``period_p99_ms``: the time between two step starts;
- ``display_fps``: frames shown in the window per second;
- ``latency_p50_ms`` / ``latency_p95_ms``: from a stick change on the virtual pad (the push
  after a rest) to the first frame shown in which the end effector has moved at least 1 mm
  from where it was at the change.

The window is a real X window when a display is set, or on an Xvfb the script starts when
Xvfb is installed; else SDL's dummy driver (said in the output). ``--code DIR`` measures the
checkout in DIR the same way (e.g. ``--code ../main``: the loop that renders in every step).
The mode is ``teleop`` by default: with assistance the arm moves by itself while the operator
lets go, and "moved by 1 mm" would no longer time the operator's push.

Targets (issue #21), with one core busy: on_time_share >= 0.99, display_fps >= 15 at 512,
latency median <= 150 ms and p95 <= 250 ms. The last line is one JSON object of the figures,
keyed by size and load.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import threading
import time
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve().parent.parent
ON_TIME_S = 0.005
MOVED_M = 0.001
PUSH = 0.6
DIRECTIONS = ((1.0, 0.0), (0.0, 1.0), (-1.0, 0.0), (0.0, -1.0))  # back where it started
WARMUP_S = 2.0  # the first frames and steps (caches, the overlay's layer) are not counted


# ------------------------------------------------------------------ one case, in its process
def run_case(size: int, seconds: float, mode: str, task: str) -> dict[str, Any]:
    """One teleop run of ``seconds`` of control at ``size``; its raw timings."""
    import numpy as np
    import pygame
    import robosuite as suite

    import robosuite_sa  # registers the tasks
    from robosuite_sa import AssistConfig, SharedAutonomyWrapper
    from robosuite_sa.devices import Gamepad, VirtualPad
    from robosuite_sa.render import live
    from robosuite_sa.render.window import Window
    from robosuite_sa.scripts import teleop

    if hasattr(live, "leave_a_core_to_control"):  # as teleop's main does (a checkout since #21)
        live.leave_a_core_to_control()
    env = suite.make(
        task,
        robots="Panda",
        has_renderer=False,
        has_offscreen_renderer=True,
        use_camera_obs=False,
        ignore_done=True,
        seed=0,
    )
    wrapper = SharedAutonomyWrapper(env, AssistConfig.paper(mode))
    wrapper.reset()
    control_freq = float(env.control_freq)
    steps = round(seconds * control_freq)

    step_starts: list[float] = []
    eef_at: dict[float, Any] = {round(float(env.sim.data.time), 9): env.eef_pos()}
    shown: list[tuple[float, float]] = []  # (shown at, sim time of the state shown)
    real_step = wrapper.step

    def timed_step(action: Any) -> Any:
        step_starts.append(time.perf_counter())
        out = real_step(action)
        eef_at[round(float(env.sim.data.time), 9)] = env.eef_pos()
        return out

    wrapper.step = timed_step  # type: ignore[method-assign]
    window = Window(size, f"bench_realtime {size}")
    driver = pygame.display.get_driver()
    try:
        from robosuite_sa.render.live import live_view
    except ImportError:  # a checkout whose loop renders and shows in every step
        live_view = None  # type: ignore[assignment]
        real_flip = pygame.display.flip

        def timed_flip() -> None:
            real_flip()
            shown.append((time.perf_counter(), float(env.sim.data.time)))

        pygame.display.flip = timed_flip

    changes: list[tuple[float, float]] = []  # (wall time of a push, sim time then)
    stop = threading.Event()
    with VirtualPad() as pad:
        source = teleop.GamepadInput(env, Gamepad(env))

        def play() -> None:
            rng = np.random.default_rng(0)
            turn = 0
            stop.wait(WARMUP_S)
            while not stop.is_set():
                x, y = DIRECTIONS[turn % len(DIRECTIONS)]
                pad.set_stick("left", PUSH * x, PUSH * y)
                changes.append((time.perf_counter(), float(env.sim.data.time)))
                if stop.wait(rng.uniform(0.7, 0.9)):
                    break
                pad.set_stick("left", 0.0, 0.0)
                stop.wait(rng.uniform(0.6, 0.8))
                turn += 1

        player = threading.Thread(target=play, daemon=True)
        started = time.perf_counter()
        player.start()
        if live_view is not None:
            on_present = lambda f: shown.append((f.shown_at, f.sim_time))  # noqa: E731
            view = live_view(wrapper, window, camera="operatorview", on_present=on_present)
            try:
                teleop.run_loop(wrapper, source, view, max_steps=steps, realtime=True)
            finally:
                view.close()
        else:
            teleop.run_loop(
                wrapper,
                source,
                window.surface,
                camera="operatorview",
                size=size,
                max_steps=steps,
                realtime=True,
            )
        stop.set()
        player.join()
    window.close()
    env.close()
    return {
        "started": started,
        "control_freq": control_freq,
        "step_starts": step_starts,
        "shown": shown,
        "changes": changes,
        "eef_at": {str(k): list(map(float, v)) for k, v in eef_at.items()},
        "tree": str(Path(robosuite_sa.__file__).resolve().parent.parent),
        "driver": driver,
    }


def figures(raw: dict[str, Any]) -> dict[str, float]:
    """The case's figures from its raw timings (see the module docstring)."""
    import numpy as np

    period = 1.0 / raw["control_freq"]
    since = raw["started"] + WARMUP_S
    starts = np.array(raw["step_starts"])
    deltas = np.diff(starts)[starts[1:] > since]
    shown = [(at, t) for at, t in raw["shown"] if at > since]
    eef_at = {float(k): np.array(v) for k, v in raw["eef_at"].items()}
    times = np.array(sorted(eef_at))
    latencies = []
    for at, sim_time in raw["changes"]:
        # Where the end effector was at the change: the last step's state before it.
        before = times[times <= sim_time + 1e-9]
        origin = eef_at[float(before[-1])]
        for shown_at, shown_time in shown:
            if shown_at <= at:
                continue
            eef = eef_at.get(round(shown_time, 9))
            if eef is not None and np.linalg.norm(eef - origin) >= MOVED_M:
                latencies.append(shown_at - at)
                break
    span = shown[-1][0] - shown[0][0] if len(shown) > 1 else 0.0
    return {
        "steps": int(len(deltas) + 1),
        "on_time_share": float(np.mean(deltas <= period + ON_TIME_S)) if len(deltas) else 0.0,
        "period_p50_ms": float(np.percentile(deltas, 50) * 1e3),
        "period_p99_ms": float(np.percentile(deltas, 99) * 1e3),
        "display_fps": float((len(shown) - 1) / span) if span > 0 else 0.0,
        "latency_p50_ms": float(np.percentile(latencies, 50) * 1e3) if latencies else float("nan"),
        "latency_p95_ms": float(np.percentile(latencies, 95) * 1e3) if latencies else float("nan"),
        "latency_samples": len(latencies),
        "pushes": len(raw["changes"]),
    }


# ------------------------------------------------------------------ the parent
def case_in_process(code: Path, size: int, args: argparse.Namespace, env: dict[str, str]) -> Any:
    cmd = [sys.executable, __file__, "--case", str(size), "--seconds", str(args.seconds)]
    cmd += ["--mode", args.mode, "--task", args.task]
    child_env = {**env, "PYTHONPATH": str(code)}
    done = subprocess.run(cmd, capture_output=True, text=True, env=child_env)
    if done.returncode != 0:
        tail = "\n".join(done.stderr.strip().splitlines()[-5:])
        raise RuntimeError(f"case {size} failed:\n{tail}")
    return json.loads(done.stdout.strip().splitlines()[-1])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--seconds", type=float, default=60.0, help="seconds of control per case")
    parser.add_argument("--sizes", type=int, nargs="+", default=[512, 256])
    parser.add_argument("--loads", nargs="+", default=["idle", "busy"], choices=["idle", "busy"])
    parser.add_argument("--code", type=Path, default=HERE, help="the checkout to measure")
    parser.add_argument("--mode", default="teleop")
    parser.add_argument("--task", default="Seasoning")
    parser.add_argument("--case", type=int, default=None, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.case is not None:  # in the child: one run, its raw timings as JSON
        print(json.dumps(run_case(args.case, args.seconds, args.mode, args.task)))
        return

    env = {k: v for k, v in os.environ.items() if k != "SDL_VIDEODRIVER"}
    env.setdefault("MUJOCO_GL", "egl")
    env.setdefault("PYOPENGL_PLATFORM", "egl")
    env.setdefault("PYNPUT_BACKEND", "dummy")
    env.setdefault("SDL_AUDIODRIVER", "dummy")
    env["PYGAME_HIDE_SUPPORT_PROMPT"] = "1"
    # The fix of issue #21, set here too so that a checkout without it opens its window on X.
    env["SDL_FRAMEBUFFER_ACCELERATION"] = "0"
    server = None
    if not env.get("DISPLAY"):
        from robosuite_sa.render.xvfb import VirtualDisplay, XvfbError

        server = VirtualDisplay()
        try:
            env["DISPLAY"] = server.start()
        except XvfbError:
            env["SDL_VIDEODRIVER"] = "dummy"
    if env.get("DISPLAY"):  # SDL would fall back to its offscreen driver without a word
        env["SDL_VIDEODRIVER"] = "x11"
    window = f"X display {env['DISPLAY']}" if env.get("DISPLAY") else "SDL's dummy driver"
    print(
        f"cpus {os.cpu_count()}, load average {os.getloadavg()[0]:.2f}; code {args.code.resolve()};"
        f" {args.task}, mode {args.mode}, {args.seconds:.0f} s of control per case; window on "
        f"{window}"
    )
    results: dict[str, dict[str, dict[str, float]]] = {}
    try:
        for size in args.sizes:
            for load in args.loads:
                spinner = None
                if load == "busy":  # one core kept busy for the whole case
                    spinner = subprocess.Popen([sys.executable, "-c", "while True: pass"])
                try:
                    raw = case_in_process(args.code, size, args, env)
                finally:
                    if spinner is not None:
                        spinner.terminate()
                        spinner.wait()
                if Path(raw["tree"]) != args.code.resolve():
                    raise RuntimeError(f"measured {raw['tree']}, not {args.code.resolve()}")
                fig = figures(raw)
                results.setdefault(str(size), {})[load] = fig
                print(
                    f"{size:4d} {load:4s}  on time {100 * fig['on_time_share']:5.1f} %  "
                    f"period p50 {fig['period_p50_ms']:5.1f} p99 {fig['period_p99_ms']:6.1f} ms  "
                    f"display {fig['display_fps']:5.1f} frames/s  latency p50 "
                    f"{fig['latency_p50_ms']:5.0f} p95 {fig['latency_p95_ms']:5.0f} ms "
                    f"({fig['latency_samples']}/{fig['pushes']} pushes)  load average "
                    f"{os.getloadavg()[0]:.2f}  SDL {raw['driver']}",
                    flush=True,
                )
    finally:
        if server is not None:
            server.stop()
    keys = ("on_time_share", "period_p50_ms", "period_p99_ms", "display_fps")
    keys += ("latency_p50_ms", "latency_p95_ms")
    print(
        json.dumps(
            {
                size: {load: {k: round(fig[k], 4) for k in keys} for load, fig in loads.items()}
                for size, loads in results.items()
            }
        )
    )


if __name__ == "__main__":
    main()
