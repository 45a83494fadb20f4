"""Make the interface pictures of the README: ``python docs/images/make_interface_pngs.py``.

Seasoning on Panda from the ``operatorview`` camera at 512x512, the demo's simulated operator
(the median participant): ``aligned`` at the start, while the robot waits for the operator's
first input; ``communication`` while it reaches for an item, ``aligned`` while it reaches and
while it carries the shaker to the plate.
"""

from __future__ import annotations

import os
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
os.environ.setdefault("PYNPUT_BACKEND", "dummy")

import numpy as np

from robosuite_sa import AssistConfig, SharedAutonomyWrapper
from robosuite_sa.operators import SimulatedOperator
from robosuite_sa.render import save_png
from robosuite_sa.scripts._common import SessionConfig, make_session_env

HERE = Path(__file__).parent
SIZE = 512


def frame_at(mode: str, phase: str, steps_into_phase: int) -> np.ndarray:
    """The frame ``steps_into_phase`` control steps after the episode enters ``phase``."""
    env = make_session_env(SessionConfig(task="Seasoning", mode=mode))
    config = AssistConfig.paper(mode)
    wrapper = SharedAutonomyWrapper(env, config)
    wrapper.reset()
    operator = SimulatedOperator(env, rng=np.random.default_rng(0), assisted=config.assists)
    operator.reset()
    seen = 0
    try:
        for _ in range(env.horizon):
            wrapper.step(operator.act(wrapper.hud_state()))
            if env.task_phase == phase:
                seen += 1
                if seen > steps_into_phase:
                    return wrapper.render_frame("operatorview", SIZE, SIZE)
    finally:
        env.close()
    raise RuntimeError(f"{mode}: the episode never spent {steps_into_phase} steps in {phase}")


def first_frame(mode: str) -> np.ndarray:
    """The frame at the reset, before the operator has touched the stick."""
    env = make_session_env(SessionConfig(task="Seasoning", mode=mode))
    try:
        wrapper = SharedAutonomyWrapper(env, AssistConfig.paper(mode))
        wrapper.reset()
        return wrapper.render_frame("operatorview", SIZE, SIZE)
    finally:
        env.close()


def main() -> None:
    print(save_png(HERE / "interface_aligned_waiting.png", first_frame("aligned")))
    shots = {
        "interface_communication_reach.png": ("communication", "reach_item", 40),
        "interface_aligned_reach.png": ("aligned", "reach_item", 40),
        "interface_aligned_carry.png": ("aligned", "carry_to_target", 25),
    }
    for name, (mode, phase, steps) in shots.items():
        print(save_png(HERE / name, frame_at(mode, phase, steps)))


if __name__ == "__main__":
    main()
