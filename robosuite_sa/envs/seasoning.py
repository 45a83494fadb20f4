"""Seasoning: take the salt or the pepper shaker, hold it above the plate, put it back."""

from __future__ import annotations

from typing import ClassVar

from robosuite_sa.envs.kitchen import KitchenEnv

__all__ = ["Seasoning"]


class Seasoning(KitchenEnv):
    """Take the wanted shaker, bring it above the plate, return it to its base, let go.

    Success: the shaker was above the plate while held, then stands upright within 3 cm of
    its base position, released. ``target="salt"|"pepper"|None`` (``None``: drawn from the
    seed). See :class:`~robosuite_sa.envs.kitchen.KitchenEnv` for the other arguments.
    """

    PHASES: ClassVar[tuple[str, ...]] = ("reach_item", "carry_to_target", "return", "done")
    TARGETS: ClassVar[tuple[str, ...]] = ("salt", "pepper")
    CARRY_PLACE: ClassVar[dict[str, str]] = {"salt": "plate", "pepper": "plate"}
    RETURNS: ClassVar[bool] = True
