"""What the shared-autonomy wrapper, the overlay and the teleop loop cost, measured in one run.

Run: ``python benchmarks/bench_wrapper.py [--steps 400]`` (prints figures; asserts nothing).
Targets (issue #5): wrapped/raw step time <= 1.03 without rendering; overlay draw <= 1 ms
at 512x512; ``render_frame`` >= 30 frames/s at 256x256; the teleop loop keeps 20 Hz at 256.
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


def bench_render(frames: int = 60) -> None:
    wrapper = SharedAutonomyWrapper(make(offscreen=True), AssistConfig.paper("aligned"))
    wrapper.reset()
    wrapper.render_frame("frontview", 256, 256)  # context creation
    for overlay in (False, True):
        t0 = time.perf_counter()
        for _ in range(frames):
            wrapper.render_frame("frontview", 256, 256, overlay=overlay)
        fps = frames / (time.perf_counter() - t0)
        label = "with HUD" if overlay else "no HUD  "
        print(f"render_frame 256 {label}   {fps:7.1f} frames/s   (target >= 30)")


def bench_teleop_loop(steps: int = 60) -> None:
    import pygame

    from robosuite_sa.devices import Gamepad, VirtualPad
    from robosuite_sa.scripts.teleop import GamepadInput, run_loop

    wrapper = SharedAutonomyWrapper(make(offscreen=True), AssistConfig.paper("aligned"))
    wrapper.reset()
    pygame.display.init()
    surface = pygame.display.set_mode((256, 256))
    with VirtualPad() as pad:
        source = GamepadInput(wrapper.env, Gamepad(wrapper.env))
        pad.set_stick("left", 0.3, 0.5)
        stats = run_loop(
            wrapper, source, surface, camera="frontview", size=256, max_steps=steps, realtime=False
        )
    pygame.quit()
    keeps = "yes" if stats.max_rate_hz >= stats.control_freq else "NO"
    print(
        f"teleop loop at 256x256     {stats.mean_busy_s * 1e3:7.1f} ms busy per step -> "
        f"{stats.max_rate_hz:.0f} Hz possible; keeps {stats.control_freq:.0f} Hz: {keeps} "
        f"({stats.late_steps}/{stats.steps} steps over the period)"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--steps", type=int, default=400, help="steps per timing block")
    args = parser.parse_args()
    print(f"cpus {os.cpu_count()}, load average {os.getloadavg()[0]:.2f}")
    bench_step_ratio(args.steps)
    bench_overlay()
    bench_render()
    bench_teleop_loop()


if __name__ == "__main__":
    main()
