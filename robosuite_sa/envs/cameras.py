"""The operator's camera: a fixed view from which every item and place is distinct.

robosuite's table cameras were not made for this scene: from ``frontview`` the salt and
pepper shakers stand one behind the other along the camera's axis. ``operatorview`` looks
down at the table diagonally, from the front and to the robot's right, high enough that no
item hides another.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from robosuite.utils.transform_utils import convert_quat, mat2quat

__all__ = ["OPERATOR_VIEW", "add_camera", "look_at_quat"]

#: The name of the camera the apps use by default.
OPERATOR_VIEW = "operatorview"


def look_at_quat(pos: ArrayLike, target: ArrayLike) -> NDArray[np.float64]:
    """MuJoCo ``(w, x, y, z)`` quaternion of a camera at ``pos`` looking at ``target``.

    A MuJoCo camera looks along its -z axis with +y up in the image; the image's horizontal
    stays level (its x axis is horizontal in the world).
    """
    p, t = np.asarray(pos, dtype=np.float64), np.asarray(target, dtype=np.float64)
    back = (p - t) / np.linalg.norm(p - t)  # the camera's +z
    right = np.cross([0.0, 0.0, 1.0], back)
    right /= np.linalg.norm(right)
    up = np.cross(back, right)
    rot = np.stack([right, up, back], axis=1)
    return convert_quat(mat2quat(rot), to="wxyz")


def add_camera(arena: Any, name: str, pos: ArrayLike, target: ArrayLike, fovy: float) -> None:
    """Add (or move) the fixed camera ``name`` of ``arena``, at ``pos`` looking at ``target``."""
    arena.set_camera(
        camera_name=name,
        pos=np.asarray(pos, dtype=np.float64),
        quat=look_at_quat(pos, target),
        camera_attribs={"fovy": f"{fovy:g}", "mode": "fixed"},
    )
