"""Utensil: put the spoon or the fork on its side of the plate."""

from __future__ import annotations

from typing import ClassVar

import numpy as np

from robosuite_sa.envs.kitchen import KitchenEnv

__all__ = ["Utensil"]


class Utensil(KitchenEnv):
    """Take the wanted utensil and lay it on its side of the plate, let go.

    The fork goes left of the plate (``plate_left``, +y, the robot's left) and the spoon right
    (``plate_right``, -y). Success: the utensil lies on the table on its side of the plate
    (its centre 9 to 25 cm sideways from the plate's centre, within 10 cm along x), released.
    ``target="spoon"|"fork"|None`` (``None``: drawn from the seed). See
    :class:`~robosuite_sa.envs.kitchen.KitchenEnv` for the other arguments.
    """

    PHASES: ClassVar[tuple[str, ...]] = ("reach_item", "carry_to_target", "done")
    TARGETS: ClassVar[tuple[str, ...]] = ("spoon", "fork")
    CARRY_PLACE: ClassVar[dict[str, str]] = {"spoon": "plate_right", "fork": "plate_left"}
    SIDE_RANGE: ClassVar[tuple[float, float]] = (0.09, 0.25)  # m sideways from the plate centre

    def _check_success(self) -> bool:
        """The utensil lies on the table on its side of the plate and is released."""
        if self._held:
            return False
        pos = self._body_pos(self.items[self.target].obj)
        plate = self._body_pos(self.items["plate"].obj)
        side = 1.0 if self.CARRY_PLACE[self.target] == "plate_left" else -1.0
        sideways = side * (pos[1] - plate[1])
        on_side = (
            self.SIDE_RANGE[0] < sideways < self.SIDE_RANGE[1] and abs(pos[0] - plate[0]) < 0.1
        )
        on_table = self._bottom_z(self.target) < self.table_offset[2] + 0.01
        return bool(on_side and on_table and np.isfinite(pos).all())
