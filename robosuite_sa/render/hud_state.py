"""What the belief HUD shows at one instant: :class:`HudState`, checked when made."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from robosuite_sa.assist.goals import check_goal_names
from robosuite_sa.checks import check_array
from robosuite_sa.errors import InvalidInput, unknown_name
from robosuite_sa.render.modes import check_mode

__all__ = ["HudState"]

_BELIEF_TOLERANCE = 1e-6  # belief entries may exceed 1 by float round-off
_TIE_TOLERANCE = 1e-9  # a lead smaller than this is a tie: nothing is highlighted


@dataclass(frozen=True, eq=False)
class HudState:
    """What the HUD shows at one instant.

    Args:
        goal_names: the candidate goals of the current phase, unique strings.
        belief: ``(G,)`` belief per goal, each in ``[0, 1]`` (normally summing to 1, which is
            not enforced: the HUD shows what it is given). Stored as a read-only copy.
        alpha: the arbitration weight in ``[0, 1]``.
        mode: one of ``teleop``, ``learning``, ``communication``, ``aligned``.
        phase: the task phase, shown as text (empty: not shown).
        intended_goal: the operator's goal, one of ``goal_names`` or ``None``. Drawn only
            with ``OverlayStyle.show_intended_goal``.
        waiting: the robot waits for the operator's first input of the phase (it assists
            only after it; ``AssistConfig.wait_for_input``): the alpha gauge says so.

    Raises:
        InvalidInput: on a belief of the wrong length, with NaN/inf or out of ``[0, 1]``, an
            alpha out of ``[0, 1]``, or goal names that are not unique strings.
        UnknownName: on an unknown mode or an intended goal not among ``goal_names``.
    """

    goal_names: tuple[str, ...]
    belief: NDArray[np.float64]
    alpha: float
    mode: str
    phase: str = ""
    intended_goal: str | None = None
    waiting: bool = False

    def __init__(
        self,
        *,
        goal_names: Sequence[str],
        belief: ArrayLike,
        alpha: float,
        mode: str,
        phase: str = "",
        intended_goal: str | None = None,
        waiting: bool = False,
    ) -> None:
        names = check_goal_names(goal_names, allow_none=True)
        g = len(names)
        # Our own copy, made read-only. The range's top allows round-off; the message, which
        # prints the bounds to 6 digits, says [0, 1].
        b = check_array(
            belief,
            "belief",
            shape=(g,),
            low=0.0,
            high=1.0 + _BELIEF_TOLERANCE,
            copy=True,
            shape_note=f"for {g} goal names",
        )
        b.setflags(write=False)
        try:
            a = float(alpha)
        except (TypeError, ValueError) as exc:
            raise InvalidInput(f"`alpha` must be a number in [0, 1], got {alpha!r}") from exc
        if not (math.isfinite(a) and 0.0 <= a <= 1.0):
            raise InvalidInput(f"`alpha` must be in [0, 1], got {alpha!r}")
        if not isinstance(phase, str):
            raise InvalidInput(f"`phase` must be a string, got {phase!r}")
        if intended_goal is not None and intended_goal not in names:
            raise unknown_name("intended goal", intended_goal, names)
        if not isinstance(waiting, bool | np.bool_):
            raise InvalidInput(f"`waiting` must be True or False, got {waiting!r}")
        set_ = object.__setattr__
        set_(self, "goal_names", names)
        set_(self, "belief", b)
        set_(self, "alpha", a)
        set_(self, "mode", check_mode(mode))
        set_(self, "phase", phase)
        set_(self, "intended_goal", intended_goal)
        set_(self, "waiting", bool(waiting))

    @classmethod
    def from_mapping(
        cls,
        belief: Mapping[str, float],
        *,
        alpha: float,
        mode: str,
        phase: str = "",
        intended_goal: str | None = None,
        waiting: bool = False,
    ) -> HudState:
        """Build from a belief keyed by goal name (e.g. ``info["assist"]["belief"]``).

        Goals keep the mapping's order.
        """
        return cls(
            goal_names=tuple(belief),
            belief=list(belief.values()),
            alpha=alpha,
            mode=mode,
            phase=phase,
            intended_goal=intended_goal,
            waiting=waiting,
        )

    @property
    def most_likely(self) -> int | None:
        """Index of the goal with the highest belief, or ``None`` on a tie or with no goals."""
        if len(self.belief) == 0:
            return None
        top = int(np.argmax(self.belief))
        if len(self.belief) > 1:
            runner_up = np.partition(self.belief, -2)[-2]
            if self.belief[top] - runner_up <= _TIE_TOLERANCE:
                return None
        return top
