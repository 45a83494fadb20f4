"""``--device sim``: the simulated study's participant at a virtual pad.

The participant is the simulated study's :class:`~robosuite_sa.operators.SimulatedOperator`
with the parameters and noise seeds the study draws for that participant (the design's
episode specs), but its hands are on an SDL virtual pad
(:class:`~robosuite_sa.devices.VirtualPad`): every action it wants is turned into stick
deflections and button presses, and the session reads them back through the pad's SDL path
(:class:`SimPadSource`), as it reads a person's. Between trials :class:`SimHand` presses
through the screens: Start on an instruction, the d-pad to the answer its
:class:`~robosuite_sa.session.questionnaire.AnswerSheet` gives, then A.

What the pad cannot carry is lost on the way, as it would be for a person: roll and pitch
(they need LB held, which stops translation; the wrapper holds the orientation instead), and
the int16 resolution of SDL's axes (a few 1e-5).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from robosuite_sa.devices.sticks import DEFAULT_DEADZONE
from robosuite_sa.sources import GamepadSource

__all__ = ["SimHand", "SimPadSource", "stick_for"]


def stick_for(
    command: tuple[float, float], deadzone: float = DEFAULT_DEADZONE
) -> tuple[float, float]:
    """The deflection of one stick whose radial deadzone gives ``command``.

    The inverse of :func:`~robosuite_sa.devices.sticks.radial_deadzone`: a command of
    magnitude ``m`` in (0, 1] comes from a deflection of ``deadzone + m (1 - deadzone)`` in the
    same direction; zero from the centre.
    """
    x, y = command
    m = math.hypot(x, y)
    if m < 1e-9:
        return 0.0, 0.0
    scale = (deadzone + min(m, 1.0) * (1.0 - deadzone)) / m
    return max(-1.0, min(1.0, x * scale)), max(-1.0, min(1.0, y * scale))


class SimPadSource(GamepadSource):
    """The simulated operator's actions, put on the virtual pad and read back from the pad.

    Args:
        env: the (unwrapped or recording) env the pad drives.
        gamepad: the session's :class:`~robosuite_sa.session.controls.SessionGamepad`, reading
            ``pad``.
        pad: the virtual pad.
        operator: the simulated operator (``reset()``, ``act(hud)``, ``decisions``).
    """

    operator = "sim"

    def __init__(self, env: Any, gamepad: Any, pad: Any, sim_operator: Any) -> None:
        super().__init__(env, gamepad, back="save")
        self.pad = pad
        self.sim_operator = sim_operator

    def start(self) -> None:
        self.pad.center()
        super().start()
        self.sim_operator.reset()

    def action(self, hud: Any) -> NDArray[np.float64] | None:
        self.push(np.asarray(self.sim_operator.act(hud), dtype=np.float64))
        return super().action(hud)

    def push(self, action: NDArray[np.float64]) -> None:
        """Set the pad so that the Gamepad reads ``action`` (env action: x, y, z, the three
        rotations, the gripper) back: left stick x/y, right stick z and yaw, X or Y held."""
        # map_sticks: translation = (ly, lx, -ry); input2action: action yaw = -rx. SDL's y
        # is down-positive, VirtualPad.set_stick's up-positive.
        lx, ly = stick_for((action[1], action[0]))
        rx, ry = stick_for((-action[5], -action[2]))
        self.pad.set_stick("left", lx, -ly)
        self.pad.set_stick("right", rx, -ry)
        close = action[-1] > 0
        self.pad.set_button("y", not close)
        self.pad.set_button("x", close)


class SimHand:
    """The simulated participant's presses on the screens, one per frame.

    A press is held for one frame and let go at the next, so that the pad's poll in between
    sees it (a person's tap).
    """

    def __init__(self, pad: Any) -> None:
        self.pad = pad
        self._held: str | None = None

    def tap(self, button: str) -> None:
        """Press ``button`` now; it is let go at the next :meth:`tap` or :meth:`rest`."""
        self.rest()
        self.pad.press(button)
        self._held = button

    def rest(self) -> None:
        """Let go of the button pressed at the last frame."""
        if self._held is not None:
            self.pad.release(self._held)
            self._held = None

    def on_screen(self, screen: str, state: dict[str, Any]) -> None:
        """Act on one frame of ``screen``: a message screen gets Start (or A), a "give up?"
        screen B (it goes on), a Likert item the d-pad toward ``state["want"]``, then A."""
        if self._held is not None:
            self.rest()
            return
        if screen == "likert":
            marked, want = state["marked"], state["want"]
            self.tap("a" if marked == want else ("dpright" if want > marked else "dpleft"))
        elif screen == "give_up":
            self.tap("b")
        elif screen == "result":
            self.tap("a")
        else:
            self.tap("start")
