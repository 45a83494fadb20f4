"""Where the operator's actions come from: one small protocol, and its four implementations.

Every app and the study drive an episode through :func:`robosuite_sa.loop.run`, which asks
an :class:`ActionSource` for the operator's env action before every step:

- :class:`GamepadSource`: a :class:`~robosuite_sa.devices.Gamepad`. What Back means is a
  parameter: collection saves the episode (``back="save"``), teleop quits (``back="quit"``);
  Start discards the episode in both.
- the keyboard, :class:`~robosuite_sa.devices.KeyboardInput` (R discards, Esc quits; with
  ``enter_saves``, as :func:`keyboard_source` makes it for collection, Enter saves).
- :class:`SimSource`: a simulated operator (:func:`make_sim_operator`); it never ends an
  episode itself.
- :class:`ReplaySource`: the actions of a recorded episode or demo, in order; it ends the
  episode with ``save`` when they run out.

``robosuite_sa.devices`` imports pygame and prepares SDL's environment: only the pad and the
keyboard import it, when one is made, so that the simulated and replayed sources (the study's
worker processes) never load pygame.
"""

from __future__ import annotations

from typing import Any, Literal, Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from robosuite_sa.checks import check_array
from robosuite_sa.errors import InvalidConfig
from robosuite_sa.operators import SimulatedOperator

__all__ = [
    "ActionSource",
    "EndReason",
    "GamepadSource",
    "ReplaySource",
    "SimSource",
    "keyboard_source",
    "make_sim_operator",
]

EndReason = Literal["save", "discard", "quit"]
"""How an operator ended an episode: keep it, throw it away, or end the session too."""


@runtime_checkable
class ActionSource(Protocol):
    """Where the operator's actions come from (a pad, the keyboard, a simulated operator, a
    replay)."""

    operator: str
    """``gamepad``, ``keyboard``, ``sim`` or ``replay`` (a demo's ``operator`` attribute)."""

    def start(self) -> None:
        """Start an episode (after the env's reset): clear the last episode's end signals."""

    def action(self, hud: Any) -> NDArray[np.float64] | None:
        """The operator's env action now, or None when the operator ends the episode
        (:meth:`end_reason` then says how).

        Args:
            hud: what the interface shows (a :class:`~robosuite_sa.render.HudState`) in the
                modes that show the belief; None in the others.
        """

    def end_reason(self) -> EndReason:
        """After :meth:`action` returned None: save, discard or quit."""


def make_sim_operator(env: Any, *, seed: int = 0, assisted: bool = True) -> SimulatedOperator:
    """The simulated operator of ``--device sim`` for the (unwrapped) env.

    A :class:`~robosuite_sa.operators.SimulatedOperator` with the default (median) participant
    parameters and its noise seeded by ``seed``; ``assisted`` is False in `teleop`.
    """
    return SimulatedOperator(env, rng=np.random.default_rng(seed), assisted=assisted)


class SimSource:
    """A simulated operator as an :class:`ActionSource`; it never ends an episode itself.

    Args:
        sim_operator: anything with ``reset()`` and ``act(hud)``, normally a
            :class:`~robosuite_sa.operators.SimulatedOperator`.
    """

    operator = "sim"

    def __init__(self, sim_operator: Any) -> None:
        self.sim_operator = sim_operator

    def start(self) -> None:
        self.sim_operator.reset()

    def action(self, hud: Any) -> NDArray[np.float64] | None:
        return np.asarray(self.sim_operator.act(hud), dtype=np.float64)

    def end_reason(self) -> EndReason:
        return "save"


class GamepadSource:
    """A :class:`~robosuite_sa.devices.Gamepad`: Back ends the episode as ``back`` says,
    Start discards it.

    Args:
        env: the robosuite env (its robot turns the pad's action dict into the flat action).
        gamepad: the pad.
        back: what Back means: ``save`` (collection: stop and save) or ``quit`` (teleop: leave
            the app).
    """

    operator = "gamepad"

    def __init__(self, env: Any, gamepad: Any, *, back: EndReason = "save") -> None:
        from robosuite_sa.devices import device_action_vector  # pygame: see the module doc

        if back not in ("save", "quit"):
            raise InvalidConfig(f"`back` must be save or quit, got {back!r}")
        self.env = env
        self.gamepad = gamepad
        self.back: EndReason = back
        self._to_vector = device_action_vector
        self._ended: EndReason | None = None

    def start(self) -> None:
        self._ended = None
        self.gamepad.start_control()

    def action(self, hud: Any) -> NDArray[np.float64] | None:
        action_dict = self.gamepad.input2action()
        if action_dict is None:
            self._ended = self.back if self.gamepad.episode_end_requested else "discard"
            return None
        return self._to_vector(self.env, action_dict)

    def end_reason(self) -> EndReason:
        if self._ended is not None:
            return self._ended
        return self.back if self.gamepad.episode_end_requested else "discard"

    @property
    def quit_requested(self) -> bool:
        """True once Back asked to leave (with ``back="quit"``)."""
        return self._ended == "quit"


def keyboard_source(action_dim: int, *, speed: float = 0.8) -> Any:
    """The keyboard in the pygame window as collection reads it: teleop's keys, plus Enter to
    stop and save.

    R discards the episode and restarts it; Esc (or closing the window) ends the session,
    discarding the episode in progress. Returns a
    :class:`~robosuite_sa.devices.KeyboardInput` with ``enter_saves=True``.
    """
    from robosuite_sa.devices import KeyboardInput  # pygame: see the module doc

    return KeyboardInput(action_dim, speed=speed, enter_saves=True)


class ReplaySource:
    """The actions of a recorded episode (or demo), played back in order.

    It ends the episode with ``save`` when the actions run out. Replayed in an env reseeded
    (or restored) as the recording was, through the same mode, they give the same episode:
    the assistance is deterministic given the states.

    Args:
        actions: ``(T, A)`` operator actions, e.g. a demo's ``human_actions`` (replayed
            through the shared-autonomy wrapper of the demo's mode) or its ``actions`` (the
            executed ones, replayed through ``teleop``).
        operator: the ``operator`` name to report (default ``replay``).

    Raises:
        InvalidInput: for actions that are not a non-empty 2-D array of finite numbers.
    """

    def __init__(self, actions: ArrayLike, *, operator: str = "replay") -> None:
        # Our own copy: a recording the caller changes later does not change the replay.
        self.actions = check_array(actions, "actions", shape=("T", "A"), nonempty=True, copy=True)
        self.operator = operator
        self.position = 0
        """Index of the next action to play."""

    def start(self) -> None:
        self.position = 0

    def action(self, hud: Any) -> NDArray[np.float64] | None:
        if self.position >= len(self.actions):
            return None
        self.position += 1
        return self.actions[self.position - 1].copy()

    def end_reason(self) -> EndReason:
        return "save"
