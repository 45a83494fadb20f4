"""Kitchen objects built from robosuite's own object classes.

Sizes are chosen for a parallel gripper that opens to about 8 cm (Panda): every graspable
item is at most 5 cm across where it is grasped. Items are light and grippy. The plate and
the mug are fixtures (no joint, placed by moving their body in the model): nothing in the
tasks moves them, and twelve fewer degrees of freedom and their table contacts make the
scene's physics about 10 % cheaper per step.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray
from robosuite.models.objects import (
    CanObject,
    CompositeObject,
    CylinderObject,
    HollowCylinderObject,
    MujocoObject,
)

__all__ = [
    "KitchenItem",
    "make_can",
    "make_mug",
    "make_plate",
    "make_shaker",
    "make_utensil",
]

_GRIP_FRICTION = (1.5, 0.01, 0.001)  # enough for a light item held by two finger pads


@dataclass(frozen=True)
class KitchenItem:
    """An object of the kitchen scene and the facts the task needs about it.

    Args:
        obj: the robosuite object.
        grasp_offset: where the gripper should close, in the object's body frame (m).
        grasp_height: height of that point above the object's bottom when it stands (m).
        top_height: height of the object's top above its bottom (m).
        base_height: height of the body origin above the object's bottom (m); robosuite's
            ``bottom_offset`` is wrong for the can mesh, so it is measured here.
    """

    obj: MujocoObject
    grasp_offset: NDArray[np.float64] = field(repr=False)
    grasp_height: float
    top_height: float
    base_height: float


def make_shaker(name: str, rgba: tuple[float, float, float, float]) -> KitchenItem:
    """A salt or pepper shaker: a cylinder 4 cm across and 9 cm tall."""
    obj = CylinderObject(
        name=name,
        size=[0.02, 0.045],
        rgba=list(rgba),
        density=400.0,
        friction=list(_GRIP_FRICTION),
        solref=[0.01, 1.0],
    )
    return KitchenItem(obj, np.zeros(3), grasp_height=0.045, top_height=0.09, base_height=0.045)


def make_can(name: str = "can") -> KitchenItem:
    """robosuite's soda can (mesh, 5 cm across, 8 cm tall, 16 g)."""
    obj = CanObject(name=name)
    return KitchenItem(obj, np.zeros(3), grasp_height=0.04, top_height=0.08, base_height=0.04)


def make_plate(name: str = "plate") -> KitchenItem:
    """A plate 17 cm across with food on it (a steak and some peas); a fixture."""
    obj = CompositeObject(
        name=name,
        total_size=[0.085, 0.085, 0.02],
        geom_types=["cylinder", "cylinder", "box", "box", "box"],
        geom_sizes=[
            (0.085, 0.005),
            (0.07, 0.003),
            (0.035, 0.025, 0.009),
            (0.012, 0.012, 0.008),
            (0.01, 0.014, 0.008),
        ],
        geom_locations=[
            (0.0, 0.0, -0.015),
            (0.0, 0.0, -0.008),
            (-0.01, 0.015, -0.002),
            (0.025, -0.035, -0.003),
            (-0.03, -0.03, -0.003),
        ],
        geom_names=["dish", "rim", "steak", "pea0", "pea1"],
        # Only the dish collides: fewer contacts, and nothing needs to touch the food.
        obj_types=["all", "visual", "visual", "visual", "visual"],
        geom_rgbas=[
            (0.95, 0.95, 0.92, 1.0),
            (0.85, 0.85, 0.82, 1.0),
            (0.45, 0.22, 0.12, 1.0),
            (0.25, 0.65, 0.2, 1.0),
            (0.3, 0.7, 0.25, 1.0),
        ],
        density=3000.0,
        locations_relative_to_center=True,
        solref=(0.01, 1.0),
        joints=None,
    )
    return KitchenItem(obj, np.zeros(3), grasp_height=0.0, top_height=0.03, base_height=0.02)


def make_mug(name: str = "mug") -> KitchenItem:
    """A mug 9 cm across and 10 cm tall, with a handle; a fixture.

    It looks like robosuite's :class:`HollowCylinderObject` (a ring of boxes) but collides as
    one solid cylinder: nothing goes into it in these tasks, and a ring of 12 boxes resting on
    the table costs 48 contacts.
    """
    ring = HollowCylinderObject(
        name=f"{name}_ring", outer_radius=0.045, inner_radius=0.038, height=0.05, ngeoms=12
    )
    n = len(ring.geom_types)
    rgba = (0.2, 0.45, 0.75, 1.0)
    obj = CompositeObject(
        name=name,
        total_size=[0.045, 0.045, 0.05],
        geom_types=[*ring.geom_types, "cylinder", "cylinder", "box"],
        geom_sizes=[*ring.geom_sizes, (0.045, 0.05), (0.04, 0.004), (0.008, 0.02, 0.03)],
        geom_locations=[
            *[tuple(loc) for loc in ring.geom_locations],
            (0.0, 0.0, 0.0),
            (0.0, 0.0, -0.045),
            (0.0, -0.055, 0.005),
        ],
        geom_quats=[*ring.geom_quats, None, None, None],
        geom_names=[*(f"ring{i}" for i in range(n)), "body", "bottom", "handle"],
        geom_rgbas=[rgba] * (n + 3),
        obj_types=["visual"] * n + ["collision", "visual", "visual"],
        density=3000.0,
        locations_relative_to_center=True,
        solref=(0.01, 1.0),
        joints=None,
    )
    return KitchenItem(obj, np.zeros(3), grasp_height=0.05, top_height=0.1, base_height=0.05)


def make_utensil(name: str, kind: str, rgba: tuple[float, float, float, float]) -> KitchenItem:
    """A spoon or a fork lying along the body's x axis, head at +x.

    The handle is 1.4 cm wide and 2.4 cm tall, so the finger pads can close on it above the
    table; the grasp point is the middle of the handle.
    """
    handle = ("box", (0.055, 0.007, 0.012), (-0.02, 0.0, 0.0))
    if kind == "spoon":
        head = [("cylinder", (0.022, 0.006), (0.057, 0.0, -0.006))]
    elif kind == "fork":
        head = [("box", (0.012, 0.016, 0.006), (0.045, 0.0, -0.006))] + [
            ("box", (0.012, 0.003, 0.005), (0.069, y, -0.007))
            for y in (-0.013, -0.0045, 0.0045, 0.013)
        ]
    else:
        raise ValueError(f"unknown utensil kind {kind!r}; allowed: spoon, fork")
    parts = [handle, *head]
    # The tines are for show: four more boxes on the table would cost 16 contacts.
    kinds = ["all", "all"] + ["visual"] * (len(parts) - 2)
    obj = CompositeObject(
        name=name,
        total_size=[0.08, 0.022, 0.012],
        geom_types=[p[0] for p in parts],
        geom_sizes=[p[1] for p in parts],
        geom_locations=[p[2] for p in parts],
        geom_names=[f"part{i}" for i in range(len(parts))],
        geom_rgbas=[rgba] * len(parts),
        geom_frictions=[_GRIP_FRICTION] * len(parts),
        obj_types=kinds,
        density=500.0,
        locations_relative_to_center=True,
        solref=(0.01, 1.0),
    )
    return KitchenItem(
        obj, np.array([-0.02, 0.0, 0.0]), grasp_height=0.012, top_height=0.024, base_height=0.012
    )
