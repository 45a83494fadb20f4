"""The one episode loop that the demo, teleop, collection and the study all run.

:func:`run` steps a :class:`~robosuite_sa.wrappers.SharedAutonomyWrapper` with the actions of
an :class:`~robosuite_sa.sources.ActionSource` until the episode ends, and hands every step to
the caller's ``on_step`` (the demo records video frames, the study its trace, collection its
streams and window, teleop its window); each app keeps only what it does with a step::

    result = loop.run(wrapper, SimSource(operator), horizon=500, seed=3, on_step=record)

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

Pacing (``rate_hz``, the interactive apps): every step has a deadline, one period after the
one before, and starts there; the time until it is the loop's own, and ``idle(deadline)`` is
called in it when given (the live window, :class:`~robosuite_sa.render.live.LiveView`, shows
frames there) instead of a sleep. A step that starts more than a period late does not make
the next ones hurry: the schedule restarts from it. While steps start late the loop logs a
warning, at most every few seconds.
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

__all__ = ["ON_TIME_S", "Ended", "EpisodeResult", "StepRecord", "run"]

logger = logging.getLogger(__name__)

ON_TIME_S = 0.005
"""A paced step is on time when it starts at most this many seconds after its deadline."""
WARN_EVERY_S = 5.0
"""Seconds between two warnings that the paced loop is falling behind."""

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
    step_late_s: tuple[float, ...] = ()
    """Per step, how many seconds after its deadline it started (0 unpaced)."""
    elapsed_s: float = 0.0
    """Seconds from the first step's start to the last step's end."""

    @property
    def on_time_steps(self) -> int:
        """Steps that started at most :data:`ON_TIME_S` after their deadline."""
        return sum(late <= ON_TIME_S for late in self.step_late_s)


def _check_parts(wrapper: Any, source: Any) -> None:
    """A clear error for a wrapper or a source that is not one (before any step)."""
    needs = ("reset", "step", "hud_state")  # what a SharedAutonomyWrapper has, a raw env not
    if not all(callable(getattr(wrapper, m, None)) for m in needs) or not hasattr(
        wrapper, "config"
    ):
        raise InvalidConfig(
            f"loop.run needs a SharedAutonomyWrapper around a task env, got "
            f"{type(wrapper).__name__}; wrap it: SharedAutonomyWrapper(env, AssistConfig.paper())"
        )
    missing = [m for m in ("start", "action") if not callable(getattr(source, m, None))]
    if missing:
        raise InvalidConfig(
            f"loop.run needs an action source (with start() and action(hud)), got "
            f"{type(source).__name__} without {', '.join(missing)}; see robosuite_sa.sources"
        )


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
    idle: Callable[[float], None] | None = None,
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
        idle: called before every step with its deadline (a ``time.perf_counter()`` time;
            now when unpaced), in place of the pacing's sleep; it returns by the deadline
            (the live window publishes the state and shows frames there).

    Raises:
        InvalidConfig: for a horizon below 1, a negative ``success_hold``, a rate not above 0,
            a ``seed`` without ``reset``, or an env whose step info lacks ``success``.
    """
    _check_arguments(horizon, seed, reset, success_hold, rate_hz)
    _check_parts(wrapper, source)
    if reset:
        if seed is not None:
            wrapper.reseed(seed)
        wrapper.reset()
    source.start()
    shows_belief = bool(wrapper.config.shows_belief)
    pacer = _Pacer(rate_hz, idle)
    success, busy = _Success(success_hold), list[float]()
    ended: Ended = "horizon"
    first = time.perf_counter()
    while horizon is None or len(busy) < horizon:
        started = pacer.wait()
        action = source.action(wrapper.hud_state() if shows_belief else None)
        if action is None:
            pacer.late.pop()  # no step started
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
    elapsed = time.perf_counter() - first
    return EpisodeResult(
        len(busy), success.seen, ended, tuple(busy), tuple(pacer.late), elapsed if busy else 0.0
    )


class _Pacer:
    """Starts each step at its deadline (the first at once, then one period after the one
    before), spending the time until it in ``idle``; warns while steps start late."""

    def __init__(self, rate_hz: float | None, idle: Callable[[float], None] | None) -> None:
        self.period = 1.0 / rate_hz if rate_hz else 0.0
        self.idle = idle
        self.late: list[float] = []
        self._deadline: float | None = None
        self._window_start = 1  # index of the first step the next warning counts
        self._warned_at = 0.0  # the start of the step before that one

    def wait(self) -> float:
        """Wait for the next step's deadline; returns the time the step starts."""
        now = time.perf_counter()
        if self._deadline is None or not self.period:
            self._deadline = now
        deadline = self._deadline
        if self.idle is not None:
            self.idle(deadline)
        else:
            left = deadline - time.perf_counter()
            if left > 0:
                time.sleep(left)
        started = time.perf_counter()
        late = max(started - deadline, 0.0)
        self.late.append(late)
        # Late by more than a period: restart the schedule here rather than hurry.
        self._deadline = (started if late > self.period else deadline) + self.period
        if len(self.late) == 1:
            self._warned_at = started
        elif self.period:
            self._warn_if_behind(started)
        return started

    def _warn_if_behind(self, now: float) -> None:
        if now - self._warned_at < WARN_EVERY_S:
            return
        window = self.late[self._window_start :]
        behind = sum(late > ON_TIME_S for late in window)
        if behind:
            logger.warning(
                "the control loop is falling behind: %d of the last %d steps started more "
                "than %.0f ms late (%.1f steps/s of %.0f)",
                behind,
                len(window),
                ON_TIME_S * 1e3,
                len(window) / (now - self._warned_at),
                1.0 / self.period,
            )
        self._warned_at, self._window_start = now, len(self.late)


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
