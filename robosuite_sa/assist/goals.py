"""Candidate goals: the discrete set the robot infers the operator's intent over."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..checks import check_array
from ..errors import InvalidInput

__all__ = ["MAX_POSITION_M", "GoalSet", "check_goal_names", "check_position_range"]

MAX_POSITION_M = 1000.0
"""Largest coordinate (m, world frame) of a goal or the end effector the core accepts. A robot
works within metres of its base; beyond a kilometre a coordinate is a unit or sensor error,
and squared distances of 1e155 m overflow to inf and NaN beliefs."""


def check_position_range(values: NDArray[np.float64], name: str) -> None:
    """Raise InvalidInput unless every coordinate of ``values`` is within +-MAX_POSITION_M."""
    largest = float(np.max(np.abs(values))) if values.size else 0.0
    if largest > MAX_POSITION_M:
        raise InvalidInput(
            f"`{name}` must be positions in metres within +-{MAX_POSITION_M:g} m of the world "
            f"origin, got a coordinate of {largest:.3g} m"
        )


def check_goal_names(names: Sequence[str], *, allow_none: bool = False) -> tuple[str, ...]:
    """``names`` as a tuple, checked: each a non-empty string, all unique, at least one name
    (unless ``allow_none``: a HUD may show a phase without goals).

    Raises:
        InvalidInput: naming the offending name (or the repeated ones).
    """
    if isinstance(names, str):
        raise InvalidInput(f"`goal_names` must be a sequence of names, got the string {names!r}")
    names_t = tuple(names)
    if len(names_t) < 1 and not allow_none:
        raise InvalidInput("`names` must hold at least one goal name")
    for n in names_t:
        if not isinstance(n, str) or not n:
            raise InvalidInput(f"goal names must be strings, each non-empty; got {n!r}")
    if len(set(names_t)) != len(names_t):
        dup = sorted({n for n in names_t if names_t.count(n) > 1})
        raise InvalidInput(f"goal names must be unique; repeated: {', '.join(dup)}")
    return names_t


@dataclass(frozen=True)
class GoalSet:
    """Named goal positions, in metres in the world frame.

    Args:
        names: one unique, non-empty name per goal (e.g. ``("salt", "pepper")``).
        positions: ``(G, 3)`` finite positions, row ``i`` belongs to ``names[i]``.

    Raises:
        InvalidInput: on empty, duplicate or non-string names, or positions that are not a
            finite ``(G, 3)`` array with ``G == len(names) >= 1``.
    """

    names: tuple[str, ...]
    positions: NDArray[np.float64] = field(repr=False)

    def __init__(self, names: Sequence[str], positions: ArrayLike) -> None:
        names_t = check_goal_names(names)
        g = len(names_t)
        # Our own copy: it is made read-only below, whoever else holds `positions`.
        pos = check_array(
            positions, "positions", shape=(g, 3), copy=True, shape_note=f"for {g} names"
        )
        check_position_range(pos, "positions")
        pos.setflags(write=False)
        object.__setattr__(self, "names", names_t)
        object.__setattr__(self, "positions", pos)

    def __len__(self) -> int:
        return len(self.names)

    def index(self, name: str) -> int:
        """Index of the goal called ``name``.

        Raises:
            KeyError: naming the goals there are.
        """
        try:
            return self.names.index(name)
        except ValueError:
            raise KeyError(f"no goal {name!r}; goals: {', '.join(self.names)}") from None

    def position(self, name: str) -> NDArray[np.float64]:
        """Position of the goal called ``name`` (a read-only ``(3,)`` view)."""
        return self.positions[self.index(name)]

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, GoalSet):
            return NotImplemented
        return self.names == other.names and bool(np.array_equal(self.positions, other.positions))

    def __hash__(self) -> int:
        return hash((self.names, self.positions.tobytes()))

    def same_names(self, other: GoalSet | None) -> bool:
        """True when ``other`` has the same goal names in the same order."""
        return other is not None and self.names == other.names
