"""The one episode loop that the demo, teleop, collection and the study all run.

:func:`run` steps a :class:`~robosuite_sa.wrappers.SharedAutonomyWrapper` with the actions of
an :class:`~robosuite_sa.sources.ActionSource` until the episode ends, and hands every step to
the caller's ``on_step`` (the demo records video frames, the study its trace, collection its
streams and window, teleop its window); each app keeps only what it does with a step::

    result = episode.run(wrapper, SimSource(operator), horizon=500, seed=3, on_step=record)

An episode ends, checked after every step in this order:

1. at success, read from the step's ``info["success"]`` (every robosuite-sa task puts it
   there), after ``success_hold`` more steps (collection records robosuite's 10; the demo and
   the study stop at once; teleop, with None, never stops at success);
2. when the env says ``done`` (its horizon, unless made with ``ignore_done``);
3. at ``horizon`` steps of the loop;

or before a step, when the source returns None: its ``end_reason()`` (save, discard, quit) is
then the result's ``ended``.

Seeding and reset: with ``reset=True`` (the default) the loop reseeds the env with
``env.reseed(seed)`` when a seed is given, resets the wrapper, then starts the source. With
``reset=False`` the caller has reset the wrapper itself (to look at the first state: the
demo's first frame, the study's first position); the loop only starts the source.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from robosuite_sa.checks import check_number
from robosuite_sa.errors import InvalidConfig
from robosuite_sa.sources import ActionSource

__all__ = ["Ended", "EpisodeResult", "StepRecord", "run"]

logger = logging.getLogger(__name__)

Ended = Literal["success", "done", "horizon", "save", "discard", "quit"]
"""Why an episode ended: the first three by the loop, the others by the source."""


@dataclass(frozen=True)
class StepRecord:
    """One control step, as :func:`run` hands it to ``on_step``."""

    index: int
    """0 for the episode's first step."""
    action: NDArray[np.float64]
    """The operator's action (the source's), before any blending."""
    reward: float
    done: bool
    info: Mapping[str, Any]
    """The step's info: ``info["success"]``, and the assistance's ``info["assist"]``."""
    phase: str
    """The task phase before the step."""
    intended_goal: str
    """The task's intended goal before the step."""


@dataclass(frozen=True)
class EpisodeResult:
    """What one :func:`run` did."""

    steps: int
    success: bool
    """Whether the task succeeded at some step (also when the episode went on after it)."""
    ended: Ended
    step_busy_s: tuple[float, ...] = ()
    """Per step, the seconds spent asking the source, stepping and in ``on_step``, without
    the wait of the pacing (teleop reports what rate the loop could keep)."""


def run(
    wrapper: Any,
    source: ActionSource,
    *,
    horizon: int | None,
    seed: int | None = None,
    reset: bool = True,
    success_hold: int | None = 0,
    rate_hz: float | None = None,
    on_step: Callable[[StepRecord], None] | None = None,
) -> EpisodeResult:
    """Run one episode; see the module docstring for when it ends.

    Args:
        wrapper: a :class:`~robosuite_sa.wrappers.SharedAutonomyWrapper` (reset already when
            ``reset`` is False).
        source: where the operator's actions come from. It receives the wrapper's
            ``hud_state()`` only in the modes whose interface shows the belief
            (``wrapper.config.shows_belief``), None in the others.
        horizon: steps at most (None: no limit of the loop's own).
        seed: reseed the env with ``env.reseed(seed)`` before the reset (only with ``reset``).
        reset: reset the wrapper first (False: the caller just did).
        success_hold: steps run after the first success before the episode ends; None: success
            does not end the episode.
        rate_hz: pace the loop to this many steps per second (None: as fast as it goes).
        on_step: called after every step with its :class:`StepRecord`.

    Raises:
        InvalidConfig: for a horizon below 1, a negative ``success_hold``, a rate not above 0,
            a ``seed`` without ``reset``, or an env whose step info lacks ``success``.
    """
    _check_arguments(horizon, seed, reset, success_hold, rate_hz)
    if reset:
        if seed is not None:
            wrapper.reseed(seed)
        wrapper.reset()
    source.start()
    shows_belief = bool(wrapper.config.shows_belief)
    period = 1.0 / rate_hz if rate_hz else 0.0
    success, busy = _Success(success_hold), list[float]()
    ended: Ended = "horizon"
    while horizon is None or len(busy) < horizon:
        started = time.perf_counter()
        action = source.action(wrapper.hud_state() if shows_belief else None)
        if action is None:
            ended = source.end_reason()
            break
        phase, intended = wrapper.task_phase, wrapper.intended_goal
        _, reward, done, info = wrapper.step(action)
        if on_step is not None:
            on_step(StepRecord(len(busy), action, reward, bool(done), info, phase, intended))
        held = success.update(info)
        busy.append(time.perf_counter() - started)
        if held or done:
            ended = "success" if held else "done"
            break
        if period > busy[-1]:
            time.sleep(period - busy[-1])
    return EpisodeResult(len(busy), success.seen, ended, tuple(busy))


class _Success:
    """Whether the task has succeeded, and whether the hold after the first success is over."""

    def __init__(self, hold: int | None) -> None:
        self.hold = hold
        self.seen = False
        self._left: int | None = None  # steps still to run after the first success

    def update(self, info: Mapping[str, Any]) -> bool:
        """Read one step's info; True when the episode ends at this step."""
        if not self.seen and _succeeded(info):
            self.seen = True
            self._left = self.hold
        elif self._left:
            self._left -= 1
        return self._left == 0


def _succeeded(info: Mapping[str, Any]) -> bool:
    try:
        return bool(info["success"])
    except KeyError:
        raise InvalidConfig(
            "the env's step info has no `success`; the episode loop runs robosuite-sa tasks "
            "(Seasoning, Drink, Utensil, ReachCube), which report it every step"
        ) from None


def _check_arguments(
    horizon: int | None,
    seed: int | None,
    reset: bool,
    success_hold: int | None,
    rate_hz: float | None,
) -> None:
    for name, value, least in (("horizon", horizon, 1), ("success_hold", success_hold, 0)):
        if value is not None and (
            not isinstance(value, int | np.integer) or isinstance(value, bool) or value < least
        ):
            raise InvalidConfig(f"`{name}` must be None or an integer >= {least}, got {value!r}")
    if rate_hz is not None:
        check_number("rate_hz", rate_hz, 0.0, 1e6, lo_open=True, unit=" steps/s")
    if seed is not None and not reset:
        raise InvalidConfig("`seed` takes effect at a reset: pass it with reset=True")
