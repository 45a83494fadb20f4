"""The simulated operator's thumb and aim, fitted back from the stick it produced."""

from __future__ import annotations

import types

import numpy as np
import pytest

from robosuite_sa.devices.sticks import DEFAULT_DEADZONE, saturate, scaled_deadzone
from robosuite_sa.fit.operator import fit_rationality, fit_thumb, thumb_from_stick
from robosuite_sa.operators.participant_model import sample_direction, thumb_to_stick

FREQ = 20.0


def _stick(rng, *, effort, smoothing_s, kappa, compensation, steps=400):
    """The operator's chain (intended push, compensation, thumb lag, gate, pad deadzone)
    travelling toward a direction that turns slowly, with some letting go."""
    lam = 1.0 - np.exp(-1.0 / FREQ / smoothing_s)
    thumb = np.zeros(3)
    out = []
    for t in range(steps):
        if t % 80 >= 70:  # lets go for 10 steps now and then
            thumb[:] = 0.0
            out.append(np.zeros(3))
            continue
        mean = np.array([np.cos(t / 60), np.sin(t / 60), 0.3])
        intended = effort * sample_direction(mean, kappa, rng)
        raw = thumb_to_stick(intended, DEFAULT_DEADZONE, compensation)
        thumb += lam * (raw - thumb)
        out.append(scaled_deadzone(saturate(thumb), DEFAULT_DEADZONE))
    return np.array(out)


def test_the_thumb_is_the_stick_inverted_through_the_pad() -> None:
    rng = np.random.default_rng(0)
    thumb = rng.normal(size=(200, 3)) * 0.4
    stick = np.array([scaled_deadzone(saturate(x), DEFAULT_DEADZONE) for x in thumb])
    back, known = thumb_from_stick(stick)
    inside = (np.linalg.norm(thumb, axis=1) > DEFAULT_DEADZONE) & (
        np.linalg.norm(thumb, axis=1) < 1
    )
    assert known[inside].all() and not known[~inside].any()
    np.testing.assert_allclose(back[inside], thumb[inside], atol=1e-9)


@pytest.mark.parametrize(("effort", "smoothing_s", "kappa"), [(0.6, 0.12, 20.0), (0.8, 0.3, 8.0)])
def test_lag_effort_and_rationality_are_recovered(effort, smoothing_s, kappa) -> None:
    rng = np.random.default_rng(1)
    episodes = [
        types.SimpleNamespace(
            human=_stick(
                rng, effort=effort, smoothing_s=smoothing_s, kappa=kappa, compensation=0.8
            ),
            control_freq=FREQ,
        )
        for _ in range(2)
    ]
    thumb = fit_thumb(episodes)
    assert thumb["smoothing_s"] == pytest.approx(smoothing_s, rel=0.03)
    assert thumb["steady_push"] - 0.8 * DEFAULT_DEADZONE == pytest.approx(effort, abs=0.01)
    aim = fit_rationality(episodes, thumb["lambda"], thumb["steady_push"])
    assert aim["kappa"] == pytest.approx(kappa, rel=0.2)
