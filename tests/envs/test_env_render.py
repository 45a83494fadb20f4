"""Belief markers show in offscreen camera images, and vanish when hidden."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
from robosuite.utils.camera_utils import (
    get_camera_transform_matrix,
    project_points_from_world_to_camera,
)

from ._helpers import make_env

pytestmark = [pytest.mark.sim, pytest.mark.render]

CAMERA, SIZE = "birdview", 128  # from above: no item hides another item's marker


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


def test_a_shown_marker_changes_its_pixel_and_hiding_restores_it(cam_env: Any) -> None:
    env = cam_env
    env.set_goal_markers(None)
    hidden = _frame(env)
    goals = env.goals()
    belief = np.full(len(goals), 0.02)
    belief[0] = 1.0
    env.set_goal_markers(belief)
    shown = _frame(env)
    r, c = _pixel(env, goals.names[0])
    patch = (slice(max(r - 1, 0), r + 2), slice(max(c - 1, 0), c + 2))
    assert np.abs(shown[patch] - hidden[patch]).sum(axis=-1).mean() > 40
    # A corner of the image, far from every goal, is untouched.
    assert np.array_equal(shown[:4, :4], hidden[:4, :4])
    env.set_goal_markers(None)
    again = _frame(env)
    assert np.array_equal(again[patch], hidden[patch])
