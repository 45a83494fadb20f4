"""Episode metrics as plain functions of recorded traces."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from robosuite_sa.errors import InvalidInput

__all__ = ["PAPER_SAMPLE_PERIOD_S", "count_inputs"]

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
    a = np.asarray(human_actions, dtype=np.float64)
    if a.ndim != 2:
        raise InvalidInput(f"`human_actions` must be a (T, D) array, got shape {a.shape}")
    if control_freq <= 0 or sample_period <= 0:
        raise InvalidInput("`control_freq` and `sample_period` must be positive")
    if a.shape[0] == 0:
        return 0
    pressed = np.abs(a).max(axis=1) > deadzone
    n_samples = math.floor(a.shape[0] / control_freq / sample_period + 1e-9)
    steps = np.floor(np.arange(n_samples) * sample_period * control_freq + 1e-9).astype(int)
    return int(pressed[np.minimum(steps, a.shape[0] - 1)].sum())
