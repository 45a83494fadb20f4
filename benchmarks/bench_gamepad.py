"""Gamepad latency and per-step cost, through an SDL virtual pad (no hardware needed).

Prints:
* latency from a virtual stick change to the action ``input2action`` returns (median, p99),
  on the SDL GameController path and on the raw-joystick + profile path;
* the device's cost per control step (``input2action`` with no change, and the gamepad's own
  part of it, ``get_controller_state``), relative to one Lift/Panda ``env.step`` measured in
  the same run.

Run: ``MUJOCO_GL=egl python benchmarks/bench_gamepad.py [--samples 2000]``
"""

from __future__ import annotations

import argparse
import os
import time
from collections.abc import Callable

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")

import numpy as np
import robosuite as suite

from robosuite_sa.devices import Gamepad, VirtualPad


def percentiles_us(samples_ns: list[int]) -> tuple[float, float]:
    values = np.asarray(samples_ns, dtype=np.float64) / 1e3
    return float(np.median(values)), float(np.percentile(values, 99))


def time_calls(function: Callable[[], object], samples: int) -> list[int]:
    durations = []
    for _ in range(samples):
        start = time.perf_counter_ns()
        function()
        durations.append(time.perf_counter_ns() - start)
    return durations


def stick_latency(env: object, layout: str | None, samples: int) -> list[int]:
    """Time from setting a new stick value to input2action returning an action showing it."""
    with VirtualPad(layout) as pad:
        gamepad = Gamepad(env)
        gamepad.start_control()
        gamepad.input2action()
        rng = np.random.default_rng(0)
        durations = []
        for _ in range(samples):
            y = float(rng.uniform(0.3, 1.0))
            start = time.perf_counter_ns()
            pad.set_stick("left", 0.0, y)
            action = gamepad.input2action()
            durations.append(time.perf_counter_ns() - start)
            expected = -(y - 0.1) / 0.9  # default deadzone 0.1; stick up is -x
            assert action is not None and abs(action["right_delta"][0] - expected) < 1e-3
        gamepad.close()
    return durations


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=2000, help="samples per figure")
    parser.add_argument("--env-steps", type=int, default=400, help="env.step calls to time")
    args = parser.parse_args()

    env = suite.make(
        "Lift",
        robots="Panda",
        has_renderer=False,
        has_offscreen_renderer=False,
        use_camera_obs=False,
        ignore_done=True,
        control_freq=20,
    )
    env.reset()

    print(f"gamepad benchmark: {args.samples} samples per figure, Lift/Panda, OSC_POSE")
    if hasattr(os, "getloadavg"):  # p99s are scheduler-bound: say how busy the machine was
        print(f"  cpus {os.cpu_count()}, load average {os.getloadavg()[0]:.2f} at start")
    for layout, label in ((None, "GameController API"), ("f310_xinput", "raw joystick, f310")):
        median, p99 = percentiles_us(stick_latency(env, layout, args.samples))
        verdict = "meets" if p99 < 1000.0 else "MISSES"
        print(
            f"  stick change -> input2action action ({label}): "
            f"median {median:7.1f} us, p99 {p99:7.1f} us ({verdict} the 1 ms target)"
        )

    with VirtualPad() as pad:
        gamepad = Gamepad(env)
        gamepad.start_control()
        pad.set_stick("left", 0.3, 0.5)
        step_action = gamepad.input2action()
        assert step_action is not None
        input2action_ns = time_calls(gamepad.input2action, args.samples)
        state_ns = time_calls(gamepad.get_controller_state, args.samples)
        action = env.robots[0].create_action_vector(
            {**step_action, "right": step_action["right_delta"]}
        )
        env_step_ns = time_calls(lambda: env.step(action * 0.1), args.env_steps)
        gamepad.close()

    step_median, step_p99 = percentiles_us(env_step_ns)
    device_median, device_p99 = percentiles_us(input2action_ns)
    own_median, own_p99 = percentiles_us(state_ns)
    print(
        f"  env.step (Lift/Panda, no cameras): median {step_median:7.1f} us, p99 {step_p99:7.1f} us"
    )
    print(
        f"  input2action per control step:     median {device_median:7.1f} us, p99 "
        f"{device_p99:7.1f} us = {100 * device_median / step_median:4.1f}% of one env.step"
    )
    print(
        f"  of which the gamepad (poll + map): median {own_median:7.1f} us, p99 "
        f"{own_p99:7.1f} us = {100 * own_median / step_median:4.1f}% of one env.step"
    )
    env.close()


if __name__ == "__main__":
    main()
