"""render_frame shows the scene: the state now, upright, nothing of an earlier frame.

Each flow runs in a fresh process, as a user's script would: what breaks frames (a GL context
freed or made current behind robosuite's back) depends on what the process imported and when
the garbage collector ran, so the flows fix both.
"""

from __future__ import annotations

import json
import os
import pickle
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest
from frame_reference import hud_mask, mad

pytestmark = [pytest.mark.sim, pytest.mark.render]

README_FLOW = """
import json
import numpy as np
import robosuite as suite
import robosuite_sa
from robosuite_sa import AssistConfig, SharedAutonomyWrapper

env = suite.make("Seasoning", robots="Panda", has_renderer=False,
                 has_offscreen_renderer=True, use_camera_obs=False, seed=0)
env = SharedAutonomyWrapper(env, AssistConfig.paper("aligned"))
obs = env.reset()
action = np.zeros(7); action[0] = -0.8
env.step(action)
frames = [env.render_frame("frontview", 128, 128)]
import matplotlib  # noqa: F401  (the first frame's overlay imports it too)
frames += [env.render_frame("frontview", 128, 128) for _ in range(4)]
diffs = [float(np.abs(b.astype(int) - a).mean()) for a, b in zip(frames, frames[1:])]
print(json.dumps({"diffs": diffs, "std": float(frames[0].std())}))
"""


def _run(code: str, tmp_path: Path) -> str:
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)}
    done = subprocess.run(
        [sys.executable, "-c", textwrap.dedent(code)],
        capture_output=True,
        text=True,
        env=env,
        cwd=tmp_path,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr[-3000:]
    return done.stdout.strip().splitlines()[-1]


def test_the_readme_flow_gives_the_same_frame_of_a_still_scene(tmp_path: Path) -> None:
    out = json.loads(_run(README_FLOW, tmp_path))
    assert out["std"] > 20  # a scene, not a blank buffer
    assert max(out["diffs"]) < 0.5, out["diffs"]  # grey levels; noise differs by ~70


# Imports before the env, then the env and its overlay, then more imports and collections.
STRESS_FLOW = """
import gc, json, pickle, sys
{before}
import numpy as np
import robosuite as suite
import robosuite_sa
from robosuite_sa import AssistConfig, SharedAutonomyWrapper
from robosuite_sa.render import BeliefOverlay
sys.path.insert(0, {tests!r})
from frame_reference import snapshot

env = suite.make("Seasoning", robots="Panda", has_renderer=False,
                 has_offscreen_renderer=True, use_camera_obs=False, seed=1)
wrapper = SharedAutonomyWrapper(env, AssistConfig.paper("communication"))
wrapper.overlay = BeliefOverlay()  # built before the first frame
wrapper.reset()
{after}
snaps, states = [], []
push = np.zeros(7)
for k in range({n_states}):
    push[:3] = ((0.0, -0.9, 0.6), (0.9, 0.0, -0.6), (0.0, 0.9, 0.0), (-0.9, 0.0, 0.0))[k % 4]
    for _ in range(8):
        wrapper.step(push)
    snaps.append(snapshot(env.sim))
    states.append((env.sim.get_state().flatten(), wrapper.env.sim.model.geom_rgba.copy(),
                   wrapper.env.sim.model.geom_size.copy(), env.sim.data.mocap_pos.copy()))
gc.collect()
gc.freeze()  # keeps the collections below cheap; what is made from here on is still collected
frames = []
for i in range({n_frames}):
    flat, rgba, size, mocap = states[i % len(states)]
    env.sim.set_state_from_flattened(flat)
    env.sim.model.geom_rgba[:] = rgba
    env.sim.model.geom_size[:] = size
    env.sim.data.mocap_pos[:] = mocap
    env.sim.forward()
    frames.append(wrapper.render_frame("frontview", {size}, {size}))
    if i == 1:
        {late}
    gc.collect()
panel = wrapper.overlay.layout(frames[0].shape, wrapper.hud_state()).panel
with open("subject.pkl", "wb") as f:
    pickle.dump({{"model": env.sim.model._model, "snaps": snaps, "frames": np.stack(frames),
                 "panel": (panel.x, panel.y, panel.width, panel.height)}}, f)
print("ok")
"""

ORDERS = {
    "matplotlib-env-pygame-imageio": ("import matplotlib", "import pygame", "import imageio.v3"),
    "pygame-imageio-env-matplotlib": (
        "import pygame\nimport imageio.v3",
        "pass",
        "import matplotlib.pyplot",
    ),
}


#: Reference renders by the SHA-256 of what they are made from (the pickled model and
#: snapshots): both orders drive the same seeded scene through the same pushes, so when their
#: states agree to the bit the second order is compared with the same reference frames (a
#: render of those states by a fresh process), without starting that process again.
_REFERENCES: dict[bytes, np.ndarray] = {}


def _reference(model: object, snaps: list, size: int, workdir: Path) -> np.ndarray:
    import hashlib

    from frame_reference import reference_frames

    key = hashlib.sha256(pickle.dumps((model, snaps, size))).digest()
    if key not in _REFERENCES:
        _REFERENCES[key] = reference_frames(model, snaps, "frontview", size, workdir)
    return _REFERENCES[key]


@pytest.mark.parametrize("order", list(ORDERS))
def test_every_frame_agrees_with_a_reference_render_of_its_state(
    order: str, tmp_path: Path
) -> None:
    from robosuite_sa.render.overlay import Rect

    before, after, late = ORDERS[order]
    # 60 frames (250 before issue 21), each after a full collection: 12 rounds of the 5 states.
    size, n_states, n_frames = 256, 5, 60
    code = STRESS_FLOW.format(
        before=before,
        after=after,
        late=late,
        n_states=n_states,
        n_frames=n_frames,
        size=size,
        tests=str(Path(__file__).parents[1]),
    )
    assert _run(code, tmp_path) == "ok"
    with open(tmp_path / "subject.pkl", "rb") as f:
        subject = pickle.load(f)

    refs = _reference(subject["model"], subject["snaps"], size, tmp_path)
    keep = hud_mask(refs.shape[1:], Rect(*subject["panel"]))
    # The states differ where the arm is, by more than any frame may differ from its reference.
    assert min(mad(refs[i], refs[i + 1], keep) for i in range(n_states - 1)) > 3.0
    errors = [mad(f, refs[i % n_states], keep) for i, f in enumerate(subject["frames"])]
    assert max(errors) < 1.0, (int(np.argmax(errors)), max(errors))
