"""When the pad rumbles: a pure tracker of the belief's most likely goal over time.

:meth:`RumbleTracker.update` takes the belief of each control step and says whether to pulse
and how strongly; :meth:`robosuite_sa.devices.Gamepad.notify_belief` sends the pulse to the pad.
No SDL here, so the rule is tested directly.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from robosuite_sa.checks import check_array
from robosuite_sa.errors import InvalidInput

__all__ = ["RumblePulse", "RumbleTracker", "check_belief"]


@dataclass(frozen=True)
class RumblePulse:
    """One rumble pulse: the two motors' intensities in [0, 1] and its length.

    Attributes:
        low: Low-frequency (heavy) motor.
        high: High-frequency (light) motor.
        duration_ms: Length of the pulse in milliseconds.
    """

    low: float
    high: float
    duration_ms: int


def check_belief(belief: Sequence[float] | NDArray[np.floating]) -> NDArray[np.float64]:
    """``belief`` as a float array, or InvalidInput unless it is non-empty, 1-D and finite.

    It need not be normalised (the tracker compares entries only), so this is
    :func:`robosuite_sa.checks.check_array`, not the stricter
    :func:`robosuite_sa.checks.check_belief`.
    """
    try:
        return check_array(belief, "belief", shape=("n",), nonempty=True)
    except InvalidInput as exc:
        # Every refusal starts alike, whatever was wrong; the detail follows.
        raise InvalidInput(f"`belief` must be a non-empty 1-D finite array; {exc}") from exc


class RumbleTracker:
    """Says when the belief's most likely goal changes or first becomes confident.

    A goal is the most likely one (the *leader*) when its belief leads the runner-up's by more
    than ``margin``; a change of leader gives a low-motor pulse ("I changed my mind"). The top
    belief reaching ``threshold`` gives a pulse on both motors ("I am sure"), re-armed once it
    drops below. A change of the number of goals (a new task phase) restarts tracking without
    a pulse.

    Args:
        threshold: Belief at which the top goal counts as confident, in (0, 1].
        margin: Lead over the runner-up a goal needs to count as the leader, in [0, 1).
        strength: Motor intensity of a pulse, in [0, 1].
        duration_ms: Length of a pulse in milliseconds.

    The arguments are those of ``GamepadConfig`` (``rumble_threshold``, ``rumble_margin``,
    ``rumble_strength``, ``rumble_duration_ms``), which checks their ranges.
    """

    def __init__(
        self, *, threshold: float, margin: float, strength: float, duration_ms: int
    ) -> None:
        self.threshold = threshold
        self.margin = margin
        self.strength = strength
        self.duration_ms = duration_ms
        self._leader: int | None = None
        self._was_confident = False
        self._size = 0

    @property
    def leader(self) -> int | None:
        """Index of the goal last seen leading by more than the margin (None: none yet)."""
        return self._leader

    def update(self, belief: Sequence[float] | NDArray[np.floating]) -> RumblePulse | None:
        """Take this step's belief; return the pulse to send now, or None.

        Args:
            belief: The belief over the current goals, shape (n,), n >= 1.

        Raises:
            InvalidInput: if ``belief`` is not a non-empty 1-D array of finite values.
        """
        values = check_belief(belief)
        if values.size != self._size:
            self._size = values.size
            self._leader, self._was_confident = None, False
        order = np.argsort(values)[::-1]
        top = float(values[order[0]])
        runner_up = float(values[order[1]]) if values.size > 1 else 0.0
        pulse: RumblePulse | None = None
        if top - runner_up > self.margin:
            leader = int(order[0])
            if self._leader is not None and leader != self._leader:
                pulse = RumblePulse(self.strength, 0.0, self.duration_ms)
            self._leader = leader
        confident = top >= self.threshold
        if confident and not self._was_confident:
            pulse = RumblePulse(self.strength, self.strength, self.duration_ms)
        self._was_confident = confident
        return pulse
