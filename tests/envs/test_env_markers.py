"""The belief-to-marker mapping, without a simulator."""

from __future__ import annotations

import numpy as np
import pytest

from robosuite_sa.envs.markers import MARKER_RADIUS_MAX, MARKER_RADIUS_MIN, marker_style
from robosuite_sa.errors import InvalidInput


def test_the_most_believed_goal_is_largest_and_most_opaque() -> None:
    rgba, radius = marker_style([0.1, 0.6, 0.3])
    assert rgba.shape == (3, 4) and radius.shape == (3,)
    assert int(np.argmax(radius)) == 1 and int(np.argmax(rgba[:, 3])) == 1
    assert radius[1] == pytest.approx(MARKER_RADIUS_MAX)
    assert np.all(np.diff(radius[[0, 2, 1]]) > 0)
    assert np.all((rgba >= 0) & (rgba <= 1))


def test_a_uniform_belief_gives_equal_markers() -> None:
    rgba, radius = marker_style(np.full(5, 0.2))
    assert np.allclose(radius, radius[0]) and np.allclose(rgba, rgba[0])


def test_radii_stay_within_bounds() -> None:
    _, radius = marker_style([0.0, 1.0])
    assert radius[0] == pytest.approx(MARKER_RADIUS_MIN)
    assert radius[1] == pytest.approx(MARKER_RADIUS_MAX)


@pytest.mark.parametrize(
    "belief",
    [
        pytest.param([], id="empty"),
        pytest.param([[0.5, 0.5]], id="2d"),
        pytest.param([0.5, np.nan], id="nan"),
        pytest.param([0.5, -0.1], id="negative"),
        pytest.param([0.0, 0.0], id="zero-sum"),
    ],
)
def test_invalid_beliefs_are_rejected(belief: list) -> None:
    with pytest.raises(InvalidInput):
        marker_style(belief)
