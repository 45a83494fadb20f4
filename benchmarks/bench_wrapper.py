"""What the shared-autonomy wrapper, the overlay and the teleop loop cost, measured in one run.

Run: ``python benchmarks/bench_wrapper.py [--steps 400] [--compare DIR] [--only-render]``
(prints figures; asserts nothing). ``--compare DIR`` also times ``render_frame`` of another
checkout (e.g. main), in alternating fresh processes of the same run.
Targets (issue #5): wrapped/raw step time <= 1.03 without rendering; overlay draw <= 1 ms
at 512x512; ``render_frame`` >= 30 frames/s at 256x256; the teleop loop keeps 20 Hz at 256
(issue #21: >= 99 % of its steps on time, the window drawn off the loop).
"""

from __future__ import annotations

import argparse
import os
import time

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
os.environ.setdefault("PYNPUT_BACKEND", "dummy")
os.environ.setdefault("SDL_VIDEODRIVER", "dummy")

import numpy as np
import robosuite as suite
from robosuite.wrappers import Wrapper

import robosuite_sa  # noqa: F401  (registers the tasks)
from robosuite_sa import AssistConfig, SharedAutonomyWrapper
from robosuite_sa.render import BeliefOverlay


def make(offscreen: bool = False):
    return suite.make(
        "Seasoning",
        robots="Panda",
        has_renderer=False,
        has_offscreen_renderer=offscreen,
        use_camera_obs=False,
        ignore_done=True,
        seed=0,
    )


class TimedEnv(Wrapper):
    """Times the env step under the shared-autonomy wrapper, on the same trajectory."""

    def __init__(self, env):
        super().__init__(env)
        self.inner: list[float] = []

    def step(self, action):
        t0 = time.perf_counter()
        out = self.env.step(action)
        self.inner.append(time.perf_counter() - t0)
        return out


def bench_step_ratio(steps: int) -> None:
    """Wrapped step time against the env step it contains, step by step.

    Timing the inner step of the same run (rather than a second, raw env) compares like with
    like: the blended actions change the trajectory and the contacts, and with them the cost
    of the physics, and a drift in machine load hits both figures alike.
    """
    timed = TimedEnv(make())
    wrapped = SharedAutonomyWrapper(timed, AssistConfig.paper("aligned"))
    wrapped.reset()
    rng = np.random.default_rng(0)
    actions = np.concatenate([rng.uniform(-0.5, 0.5, (steps, 6)), -np.ones((steps, 1))], axis=1)
    outer = np.empty(steps)
    for i, a in enumerate(actions):
        t0 = time.perf_counter()
        wrapped.step(a)
        outer[i] = time.perf_counter() - t0
    inner = np.array(timed.inner[-steps:])
    ratio = outer / inner
    print(f"env.step (inside) median   {np.median(inner) * 1e3:7.3f} ms")
    print(f"wrapped step median        {np.median(outer) * 1e3:7.3f} ms")
    print(f"wrapped / raw, median      {np.median(ratio):7.3f}   (target <= 1.03)")
    print(f"wrapper overhead median    {np.median(outer - inner) * 1e6:7.1f} us per step")


def bench_overlay(reps: int = 500) -> None:
    overlay = BeliefOverlay()
    env = SharedAutonomyWrapper(make(), AssistConfig.paper("aligned"))
    env.reset()
    hud = env.hud_state()
    for size in (256, 512):
        frame = np.full((size, size, 3), 90, np.uint8)
        overlay.draw_into(frame.copy(), hud)  # compose the static layer once
        times = np.empty(reps)
        for i in range(reps):
            f = frame.copy()
            t0 = time.perf_counter()
            overlay.draw_into(f, hud)
            times[i] = time.perf_counter() - t0
        target = "   (target <= 1 ms)" if size == 512 else ""
        print(f"overlay draw {size}x{size}     {np.median(times) * 1e3:7.3f} ms median{target}")


def render_fps(frames: int = 60, size: int = 256, settings: str = "cheap") -> dict[str, float]:
    """``render_frame`` frames/s at ``size``, with and without the HUD, on fresh frames only.

    Before each timed frame the scene is set to one of two states (the arm 10 cm apart),
    alternately, so every frame must differ from the one before and equal the one before
    that. A frame that does not is counted as bad: a stale buffer (what a broken context
    returns, fast) or noise; a figure from a run with any is not a frame rate. Only the
    ``render_frame`` call is timed.
    ``settings="default"``: robosuite's own (4x multisampling, reflections), for scale.
    """
    import mujoco

    wrapper = SharedAutonomyWrapper(make(offscreen=True), AssistConfig.paper("aligned"))
    wrapper.reset()
    sim = wrapper.env.sim
    if settings == "default":
        from robosuite_sa.render import EnvCamera, context

        wrapper._camera = EnvCamera(wrapper.env, cheap=False)
        sim.model.vis.quality.offsamples = 4
        context.rebuild_context(sim)
        context.offscreen_context(sim).scn.flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = 1
    state_a = sim.get_state().flatten()
    push = np.zeros(7)
    push[:3] = (0.0, -1.0, 0.6)
    for _ in range(8):
        wrapper.step(push)
    state_b = sim.get_state().flatten()
    wrapper.render_frame("frontview", size, size)  # context set-up, overlay compile
    out: dict[str, float] = {}
    for overlay in (False, True):
        times, bad, seen = np.empty(frames), 0, []
        for i in range(frames):
            sim.set_state_from_flattened(state_a if i % 2 == 0 else state_b)
            sim.forward()
            t0 = time.perf_counter()
            frame = wrapper.render_frame("frontview", size, size, overlay=overlay)
            times[i] = time.perf_counter() - t0
            frame = frame.astype(np.int16)
            if len(seen) == 2 and (
                np.abs(frame - seen[1]).mean() < 1.0 or np.abs(frame - seen[0]).mean() >= 1.0
            ):
                bad += 1
            seen = [*seen[-1:], frame]
        key = "hud" if overlay else "plain"
        out[f"fps_{key}"] = frames / times.sum()
        out[f"bad_{key}"] = bad
    out["frames"] = frames
    return out


def bench_render(compare: str | None, rounds: int = 2) -> None:
    """``render_frame`` at 256x256 in fresh processes: this checkout and, with ``--compare
    DIR``, the checkout in DIR, alternately (``rounds`` each), on the same machine."""
    import json
    import subprocess
    import sys

    here = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    code = {"this": (here, "cheap"), "this, robosuite's settings": (here, "default")}
    if compare:
        code["compare"] = (os.path.abspath(compare), "cheap")
    results: dict[str, list[dict]] = {name: [] for name in code}
    for _ in range(rounds):
        for name, (path, settings) in code.items():
            env = {**os.environ, "PYTHONPATH": path}
            done = subprocess.run(
                [sys.executable, __file__, "--render-json", settings],
                capture_output=True,
                text=True,
                env=env,
            )
            if done.returncode != 0:
                last = (done.stderr.strip().splitlines() or ["?"])[-1]
                print(f"render_frame 256 [{name}: {path}] failed: {last}")
                continue
            results[name].append(json.loads(done.stdout.strip().splitlines()[-1]))
    for name, runs in results.items():
        for run in runs:
            for key, label in (("plain", "no HUD  "), ("hud", "with HUD")):
                bad = int(run[f"bad_{key}"])
                verdict = "" if bad == 0 else f"  INVALID: {bad}/{run['frames'] - 2} stale or noise"
                print(
                    f"render_frame 256 {label} [{name}]  {run[f'fps_{key}']:7.1f} frames/s"
                    f"   (target >= 30){verdict}"
                )
    for other in results:
        if other == "this" or not results["this"] or not results[other]:
            continue
        for key in ("plain", "hud"):
            if any(r[f"bad_{key}"] for r in results["this"] + results[other]):
                continue  # bad frames: no frame rate to compare
            this = np.median([r[f"fps_{key}"] for r in results["this"]])
            that = np.median([r[f"fps_{key}"] for r in results[other]])
            print(f"render_frame 256 {key:5s} fps, this / [{other}]: {this / that:6.2f}")


def bench_teleop_loop(steps: int = 100) -> None:
    """Teleop's own loop at 256x256 with its live window (SDL's dummy driver), paced at the
    control rate: the rate it keeps, its steps on time, the window's frame rate
    (``bench_realtime.py`` measures it at 512 and 256, idle and loaded, with latency)."""
    from robosuite_sa.devices import Gamepad, VirtualPad
    from robosuite_sa.render.live import live_view
    from robosuite_sa.render.window import Window
    from robosuite_sa.scripts.teleop import GamepadInput, run_loop

    wrapper = SharedAutonomyWrapper(make(offscreen=True), AssistConfig.paper("aligned"))
    wrapper.reset()
    window = Window(256, "bench_wrapper")
    with VirtualPad() as pad, live_view(wrapper, window, camera="frontview") as view:
        source = GamepadInput(wrapper.env, Gamepad(wrapper.env))
        pad.set_stick("left", 0.3, 0.5)
        stats = run_loop(wrapper, source, view, max_steps=steps, realtime=True)
    window.close()
    keeps = "yes" if stats.on_time_share >= 0.99 else "NO"
    print(
        f"teleop loop at 256x256     {stats.achieved_hz:5.1f} steps/s of "
        f"{stats.control_freq:.0f} Hz, {100 * stats.on_time_share:.1f} % on time (keeps "
        f"{stats.control_freq:.0f} Hz: {keeps}); busy {stats.mean_busy_s * 1e3:.1f} ms per step; "
        f"window {stats.display.display_fps:.1f} frames/s"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--steps", type=int, default=400, help="steps per timing block")
    parser.add_argument(
        "--compare", default=None, help="also time render_frame of the checkout in this directory"
    )
    parser.add_argument("--only-render", action="store_true", help="only the render_frame figures")
    parser.add_argument("--render-json", default=None, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.render_json:  # one measurement, in the process bench_render started
        import json

        print(json.dumps(render_fps(settings=args.render_json)))
        return
    print(f"cpus {os.cpu_count()}, load average {os.getloadavg()[0]:.2f}")
    if not args.only_render:
        bench_step_ratio(args.steps)
        bench_overlay()
    bench_render(args.compare)
    print(f"load average {os.getloadavg()[0]:.2f}")
    if not args.only_render:
        bench_teleop_loop()


if __name__ == "__main__":
    main()
