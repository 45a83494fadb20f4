"""Episode metrics as plain functions of recorded traces."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from robosuite_sa.checks import check_array
from robosuite_sa.errors import InvalidInput

__all__ = [
    "PAPER_SAMPLE_PERIOD_S",
    "belief_accuracy",
    "count_inputs",
    "input_magnitude",
    "input_magnitude_per_step",
    "mean_alpha",
    "path_length",
    "robot_led_share",
    "success",
    "task_time",
    "top_goal_accuracy",
]

#: The paper counted inputs by checking the joystick every 0.02 s.
PAPER_SAMPLE_PERIOD_S = 0.02


def count_inputs(
    human_actions: ArrayLike,
    *,
    control_freq: float,
    sample_period: float = PAPER_SAMPLE_PERIOD_S,
    deadzone: float = 0.0,
) -> int:
    """Total user inputs as the paper counts them.

    The stick is sampled every ``sample_period`` seconds over the episode; a sample counts when
    any stick axis is outside the deadzone. Control step ``i`` holds its command for
    ``1 / control_freq`` seconds, so sample ``j`` (at ``t_j = j * sample_period``) reads step
    ``floor(t_j * control_freq)``.

    Args:
        human_actions: ``(T, D)`` the operator's stick values per control step (after the
            pad's own deadzone, so zero means released).
        control_freq: control steps per second.
        sample_period: seconds between samples.
        deadzone: absolute values at or below this count as released.
    """
    a = check_array(human_actions, "human_actions", shape=("T", "D"), finite=False)
    if control_freq <= 0 or sample_period <= 0:
        raise InvalidInput("`control_freq` and `sample_period` must be positive")
    if a.shape[0] == 0:
        return 0
    pressed = np.abs(a).max(axis=1) > deadzone
    n_samples = math.floor(a.shape[0] / control_freq / sample_period + 1e-9)
    steps = np.floor(np.arange(n_samples) * sample_period * control_freq + 1e-9).astype(int)
    return int(pressed[np.minimum(steps, a.shape[0] - 1)].sum())


def _as_2d(values: ArrayLike, name: str) -> np.ndarray:
    a = check_array(values, name, finite=False)
    if a.ndim == 1 and a.size == 0:  # an empty trace, recorded as []
        return a.reshape(0, 1)
    return check_array(a, name, shape=("T", "D"), finite=False)


def _as_1d(values: ArrayLike, name: str) -> np.ndarray:
    return check_array(values, name, shape=("T",), finite=False)


def input_magnitude(human_actions: ArrayLike) -> float:
    """The paper's reference code's effort: the sum over steps of the absolute stick values.

    ``E = sum_t sum_j |a_H[t, j]|`` over the ``(T, D)`` stick values per control step.
    """
    a = _as_2d(human_actions, "human_actions")
    return float(np.abs(a).sum())


def input_magnitude_per_step(human_actions: ArrayLike) -> np.ndarray:
    """``(T,)`` the sum of absolute stick values at every step (the curve of the paper's Fig. 3)."""
    a = _as_2d(human_actions, "human_actions")
    return np.abs(a).sum(axis=1)


def task_time(steps: int, *, control_freq: float) -> float:
    """Seconds the episode took: ``steps / control_freq``."""
    if control_freq <= 0:
        raise InvalidInput("`control_freq` must be positive")
    if steps < 0:
        raise InvalidInput("`steps` must be non-negative")
    return steps / control_freq


def success(successes: ArrayLike) -> bool:
    """Whether the task succeeded: the per-step success flag is true at the last step."""
    s = np.asarray(successes, dtype=bool)
    return bool(s.size and s[-1])


def path_length(positions: ArrayLike) -> float:
    """Length (m) of the end effector's path: ``sum_t |s[t+1] - s[t]|`` over ``(T, 3)``."""
    p = _as_2d(positions, "positions")
    if p.shape[0] < 2:
        return 0.0
    return float(np.linalg.norm(np.diff(p, axis=0), axis=1).sum())


def mean_alpha(alphas: ArrayLike) -> float:
    """The mean arbitration weight over the episode (0 for an empty one)."""
    a = _as_1d(alphas, "alphas")
    return float(a.mean()) if a.size else 0.0


def robot_led_share(alphas: ArrayLike, *, threshold: float = 0.5) -> float:
    """Share of steps in which the robot led: ``alpha > threshold`` (its action weighs more)."""
    a = _as_1d(alphas, "alphas")
    return float((a > threshold).mean()) if a.size else 0.0


def belief_accuracy(belief_in_intended: ArrayLike) -> float:
    """Mean over time of the belief in the intended goal, ``(1 / T) sum_t b_t(theta*)``."""
    b = _as_1d(belief_in_intended, "belief_in_intended")
    return float(b.mean()) if b.size else 0.0


def top_goal_accuracy(top_is_intended: ArrayLike) -> float:
    """Share of steps whose most likely goal was the intended one."""
    t = np.asarray(top_is_intended, dtype=bool)
    if t.ndim != 1:
        raise InvalidInput(f"`top_is_intended` must be a (T,) array, got shape {t.shape}")
    return float(t.mean()) if t.size else 0.0
