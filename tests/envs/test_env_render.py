"""Belief markers show in offscreen camera images, and vanish when hidden."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
from robosuite.utils.camera_utils import (
    get_camera_transform_matrix,
    project_points_from_world_to_camera,
)

from robosuite_sa.envs.markers import MARKER_RADIUS_MAX

from ._helpers import make_env

pytestmark = [pytest.mark.sim, pytest.mark.render]

CAMERA, SIZE = "operatorview", 128  # the tasks' own view: no item hides another


@pytest.fixture(scope="module", params=["ReachCube", "Seasoning"])
def cam_env(request: pytest.FixtureRequest) -> Any:
    kwargs = {"layout": 0} if request.param == "ReachCube" else {"target": "salt"}
    env = make_env(
        request.param,
        seed=2,
        has_offscreen_renderer=True,
        use_camera_obs=True,
        camera_names=CAMERA,
        camera_heights=SIZE,
        camera_widths=SIZE,
        **kwargs,
    )
    env.reset()
    yield env
    env.close()


def _frame(env: Any) -> np.ndarray:
    # robosuite's camera observation (OpenGL convention: bottom row first)
    return env._get_observations(force_update=True)[f"{CAMERA}_image"][::-1].astype(int)


def _pixel(env: Any, goal: str) -> tuple[int, int]:
    w2c = get_camera_transform_matrix(env.sim, CAMERA, SIZE, SIZE)
    row, col = project_points_from_world_to_camera(
        np.asarray(env.goals().position(goal))[None], w2c, SIZE, SIZE
    )[0]
    return int(row), int(col)


def test_camera_image_is_not_blank(cam_env: Any) -> None:
    img = _frame(cam_env)
    assert img.shape == (SIZE, SIZE, 3)
    assert img.std() > 5


def _project(env: Any, points: Any, size: int = SIZE) -> np.ndarray:
    w2c = get_camera_transform_matrix(env.sim, CAMERA, size, size)
    pts = np.atleast_2d(np.asarray(points, dtype=float))
    return project_points_from_world_to_camera(pts, w2c, size, size).astype(int)


def test_a_shown_marker_rings_its_item_without_hiding_it(cam_env: Any) -> None:
    env = cam_env
    env.set_goal_markers(None)
    hidden = _frame(env)
    goals = env.goals()
    name = goals.names[0]
    belief = np.full(len(goals), 0.02)
    belief[0] = 1.0
    env.set_goal_markers(belief)
    shown = _frame(env)
    # The item itself (its goal point) looks the same: the marker lies under and around it.
    r, c = _pixel(env, name)
    item = (slice(r - 1, r + 2), slice(c - 1, c + 2))
    assert np.abs(shown[item] - hidden[item]).sum(axis=-1).mean() < 6
    # On the table, between the item's footprint and the ring's edge, on the camera's side.
    ring = env.MARKER_FOOTPRINT.get(name, env.DEFAULT_FOOTPRINT) + 0.8 * MARKER_RADIUS_MAX
    goal = np.asarray(goals.position(name))
    cam_xy = env.sim.data.cam_xpos[env.sim.model.camera_name2id(CAMERA)][:2]
    toward = (cam_xy - goal[:2]) / np.linalg.norm(cam_xy - goal[:2])
    spot = np.array([*(goal[:2] + ring * toward), env.TABLE_TOP_Z])
    ((rr, rc),) = _project(env, spot)
    patch = (slice(rr - 1, rr + 2), slice(rc - 1, rc + 2))
    assert np.abs(shown[patch] - hidden[patch]).sum(axis=-1).mean() > 40
    assert np.array_equal(shown[:4, :4], hidden[:4, :4])  # far from every goal
    env.set_goal_markers(None)
    again = _frame(env)
    assert np.array_equal(again[patch], hidden[patch])


@pytest.mark.parametrize("size", [256, 512])
def test_the_operator_view_shows_every_goal_apart_and_clear_of_the_hud(
    cam_env: Any, size: int
) -> None:
    """Every item and place of the kitchen (both phases' goals) projects inside the frame,
    outside the HUD panel, and the items at least 12 px apart at 256 (no item behind
    another, as salt and pepper stand from frontview)."""
    from robosuite_sa.render import BeliefOverlay, HudState

    env = cam_env
    if not hasattr(env, "PLACES"):
        names, points = list(env.goals().names), list(env.goals().positions)
    else:
        names = list(env.ITEMS) + list(env.PLACES)
        points = [env.grasp_point(n) for n in env.ITEMS]
        points += [env.place_surface(p) for p in env.PLACES]
    pix = _project(env, points, size)
    shown = names[:5]
    hud = HudState(
        goal_names=shown, belief=np.full(len(shown), 1 / len(shown)), alpha=0.3,
        mode="aligned", phase="reach_item",
    )  # fmt: skip
    panel = BeliefOverlay().layout((size, size, 3), hud).panel
    margin = size // 32
    for name, (r, c) in zip(names, pix, strict=True):
        assert margin <= r < size - margin and margin <= c < size - margin, name
        inside = (
            panel.x - margin <= c < panel.right + margin
            and panel.y - margin <= r < panel.bottom + margin
        )
        assert not inside, f"{name} at {(r, c)} is under the HUD panel {panel}"
    items = pix[: len(env.ITEMS)] if hasattr(env, "ITEMS") else pix
    gaps = np.linalg.norm(items[:, None] - items[None], axis=-1) + np.eye(len(items)) * 1e9
    assert gaps.min() >= 12 * size / 256


def test_camera_observations_stay_right_with_a_second_env() -> None:
    """robosuite renders into whatever GL context is current: after a second env is made (its
    context current), the first env's camera image must still be of the first env's scene."""

    def make(name: str, **kw: Any) -> Any:
        return make_env(
            name,
            has_offscreen_renderer=True,
            use_camera_obs=True,
            camera_names="frontview",
            camera_heights=64,
            camera_widths=64,
            **kw,
        )

    first = make("ReachCube", seed=0, layout=0)
    before = first.reset()["frontview_image"].astype(int)
    second = make("Seasoning", seed=1, target="salt")
    second.reset()
    after = first._get_observations(force_update=True)["frontview_image"].astype(int)
    assert np.abs(after - before).mean() < 0.5  # the same still scene: the same image
    second.close()
    first.close()
