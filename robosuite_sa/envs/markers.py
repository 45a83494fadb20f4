"""How a belief over candidate goals looks in the scene: one disc on the table per goal.

Each goal gets a thin translucent disc lying on the table, centred under the goal and wider
than the item or place it marks (its *footprint*), so it shows as a coloured ring around the
item and never hides it. A pure function maps the belief to the discs' colours and to how far
each ring reaches beyond its footprint, so the mapping can be tested without a simulator.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from robosuite_sa.checks import check_belief

__all__ = [
    "MARKER_HALF_HEIGHT",
    "MARKER_LIFT",
    "MARKER_RADIUS_MAX",
    "MARKER_RADIUS_MIN",
    "marker_style",
]

MARKER_RADIUS_MIN = 0.006  # m of ring beyond the footprint: a goal at belief 0 stays visible
MARKER_RADIUS_MAX = 0.02  # m of ring beyond the footprint at the largest belief
MARKER_HALF_HEIGHT = 0.001  # m: a disc, not a puck
MARKER_LIFT = 0.0015  # m between the table and the disc's centre (no z-fighting)
_LOW = np.array([0.15, 0.35, 1.0])  # blue for belief 0
_HIGH = np.array([1.0, 0.85, 0.0])  # yellow for belief 1


def marker_style(belief: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Colours and ring widths of the goal markers for a belief.

    With ``b`` the belief scaled so that its largest entry is 1 (``b_i / max_j b_j``), goal
    ``i`` gets the colour ``(1 - b_i) * blue + b_i * yellow``, opacity ``0.45 + 0.45 * b_i`` and
    a ring ``r_min + (r_max - r_min) * b_i`` wide beyond its footprint: the goal the robot
    believes in most always has the widest, most opaque ring.

    Args:
        belief: ``(G,)`` non-negative, finite, with a positive sum (it need not be normalised).

    Returns:
        ``(rgba, ring)``: ``(G, 4)`` colours in ``[0, 1]`` and ``(G,)`` ring widths in metres
        (the disc's radius is the goal's footprint plus its ring).

    Raises:
        InvalidInput: if the belief is not a non-empty 1-D finite non-negative vector with a
            positive sum.
    """
    b = check_belief(belief, "belief", normalised=False)
    rel = b / b.max()
    rgba = np.empty((b.size, 4))
    rgba[:, :3] = (1.0 - rel)[:, None] * _LOW + rel[:, None] * _HIGH
    rgba[:, 3] = 0.45 + 0.45 * rel
    radius = MARKER_RADIUS_MIN + (MARKER_RADIUS_MAX - MARKER_RADIUS_MIN) * rel
    return rgba, radius
