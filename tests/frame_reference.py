"""Reference frames for the render tests, made by MuJoCo's own renderer in a fresh process.

The tests ask whether a frame shows the scene; the answer is another render of the same
simulation state, made where nothing of robosuite or robosuite-sa touches the GL state:
``mujoco.Renderer`` on a copy of the model, in a separate process, with the settings the
frames are made with (no multisampling, no reflections, collision geoms hidden as robosuite
hides them).

In the test process: :func:`snapshot` the scene at each frame, then :func:`reference_frames`.
"""

from __future__ import annotations

import os
import pickle
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["Snapshot", "hud_mask", "mad", "reference_frames", "snapshot"]

Snapshot = dict[str, np.ndarray]


def snapshot(sim: Any) -> Snapshot:
    """What a frame of ``sim`` depends on: the state, the mocap bodies and the geom looks."""
    m, d = sim.model._model, sim.data._data
    return {
        "qpos": d.qpos.copy(),
        "mocap_pos": d.mocap_pos.copy(),
        "mocap_quat": d.mocap_quat.copy(),
        "geom_rgba": m.geom_rgba.copy(),
        "geom_size": m.geom_size.copy(),
    }


def reference_frames(
    model: Any, snaps: list[Snapshot], camera: str, size: int, workdir: Path
) -> np.ndarray:
    """``(N, size, size, 3)`` upright frames of ``snaps``, rendered in a fresh process.

    Args:
        model: the ``mujoco.MjModel`` (a copy: ``copy.copy(sim.model._model)``).
    """
    src, out = workdir / "reference_in.pkl", workdir / "reference_out.npy"
    with open(src, "wb") as f:
        pickle.dump({"model": model, "snaps": snaps, "camera": camera, "size": size}, f)
    env = {**os.environ, "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")}
    subprocess.run([sys.executable, __file__, str(src), str(out)], check=True, env=env, timeout=300)
    return np.load(out)


def hud_mask(shape: tuple[int, ...], panel: Any, margin: int = 2) -> np.ndarray:
    """True outside the HUD panel (with a margin), where the frame is only the scene."""
    keep = np.ones(shape[:2], bool)
    keep[
        max(panel.y - margin, 0) : panel.bottom + margin,
        max(panel.x - margin, 0) : panel.right + margin,
    ] = False
    return keep


def mad(a: np.ndarray, b: np.ndarray, keep: np.ndarray | None = None) -> float:
    """Mean absolute difference in grey levels (0-255), over ``keep`` if given."""
    diff = np.abs(a.astype(np.int16) - b.astype(np.int16)).mean(axis=-1)
    return float(diff[keep].mean() if keep is not None else diff.mean())


def hud_panel_errors(
    video: Any, refs: Any, huds: Any, keep: Any, overlay: Any
) -> tuple[np.ndarray, float, int]:
    """How far each frame's HUD panel is from ``overlay`` drawing that step's HUD on the
    reference render; with, for the step whose belief is farthest from the first, how far its
    panel is from the first HUD (what a frozen or stale HUD would show).

    Returns:
        (per-frame errors inside the panel, the stale-HUD error, that step's index).
    """
    inside = [~k for k in keep]
    shown = np.array(
        [
            mad(v, overlay.draw(r, h), m)
            for v, r, h, m in zip(video, refs, huds, inside, strict=True)
        ]
    )
    far = int(np.argmax([np.abs(h.belief - huds[0].belief).max() for h in huds]))
    wrong = mad(video[far], overlay.draw(refs[far], huds[0]), inside[far])
    return shown, wrong, far


def _main(src: str, out: str) -> None:
    import mujoco

    with open(src, "rb") as f:
        job = pickle.load(f)
    model = job["model"]
    model.vis.quality.offsamples = 0
    size = int(job["size"])
    model.vis.global_.offwidth = max(model.vis.global_.offwidth, size)
    model.vis.global_.offheight = max(model.vis.global_.offheight, size)
    data = mujoco.MjData(model)
    option = mujoco.MjvOption()
    option.geomgroup[0] = 0  # robosuite hides collision geoms (render_collision_mesh=False)
    frames = []
    with mujoco.Renderer(model, size, size) as renderer:
        for snap in job["snaps"]:
            model.geom_rgba[:] = snap["geom_rgba"]
            model.geom_size[:] = snap["geom_size"]
            data.qpos[:] = snap["qpos"]
            data.mocap_pos[:] = snap["mocap_pos"]
            data.mocap_quat[:] = snap["mocap_quat"]
            mujoco.mj_forward(model, data)
            renderer.update_scene(data, camera=job["camera"], scene_option=option)
            renderer.scene.flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = 0
            frames.append(renderer.render().copy())
    np.save(out, np.stack(frames))


if __name__ == "__main__":
    _main(sys.argv[1], sys.argv[2])
