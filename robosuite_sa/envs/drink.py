"""Drink: take the soda can, hold it above the mug, put it back."""

from __future__ import annotations

from typing import ClassVar

from robosuite_sa.envs.kitchen import KitchenEnv

__all__ = ["Drink"]


class Drink(KitchenEnv):
    """Take the can, bring it above the mug, return it to its base position, let go.

    Success: the can was above the mug while held, then stands upright within 3 cm of its
    base position, released. ``target`` may only be ``"can"`` or ``None``. See
    :class:`~robosuite_sa.envs.kitchen.KitchenEnv` for the other arguments.
    """

    PHASES: ClassVar[tuple[str, ...]] = ("reach_item", "carry_to_target", "return", "done")
    TARGETS: ClassVar[tuple[str, ...]] = ("can",)
    CARRY_PLACE: ClassVar[dict[str, str]] = {"can": "mug"}
    RETURNS: ClassVar[bool] = True
