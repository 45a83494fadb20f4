"""The episode metrics on hand-made traces with known answers."""

from __future__ import annotations

import numpy as np
import pytest

from robosuite_sa.errors import InvalidInput
from robosuite_sa.study import metrics


def test_count_inputs_samples_every_20ms_and_counts_outside_the_deadzone() -> None:
    # 4 steps at 20 Hz = 0.2 s = 10 samples; steps 0 and 2 pressed -> samples 0-2 and 5-7
    human = np.array([[0.5, 0, 0], [0, 0, 0], [0, -0.2, 0], [0.05, 0, 0]])
    assert metrics.count_inputs(human, control_freq=20.0) == 8
    assert metrics.count_inputs(human, control_freq=20.0, deadzone=0.1) == 6


def test_input_magnitude_is_the_sum_of_absolute_stick_values() -> None:
    human = np.array([[0.5, -0.5, 0.0], [0.0, 0.0, 0.0], [-1.0, 0.25, 0.25]])
    assert metrics.input_magnitude(human) == pytest.approx(2.5)
    np.testing.assert_allclose(metrics.input_magnitude_per_step(human), [1.0, 0.0, 1.5])
    assert metrics.input_magnitude(np.zeros((0, 3))) == 0.0


def test_task_time_and_success() -> None:
    assert metrics.task_time(137, control_freq=20.0) == pytest.approx(6.85)
    assert metrics.success([False, False, True])
    assert not metrics.success([True, False])
    assert not metrics.success([])
    with pytest.raises(InvalidInput):
        metrics.task_time(3, control_freq=0.0)


def test_path_length_of_a_3_4_5_path() -> None:
    path = np.array([[0.0, 0.0, 0.0], [0.3, 0.4, 0.0], [0.3, 0.4, 1.2]])
    assert metrics.path_length(path) == pytest.approx(1.7)
    assert metrics.path_length(path[:1]) == 0.0


def test_share_of_time_the_robot_led() -> None:
    alphas = [0.25, 0.25, 0.6, 1.0]
    assert metrics.robot_led_share(alphas) == pytest.approx(0.5)
    assert metrics.robot_led_share(alphas, threshold=0.9) == pytest.approx(0.25)
    assert metrics.mean_alpha(alphas) == pytest.approx(0.525)
    assert metrics.robot_led_share([]) == 0.0


def test_belief_accuracy_is_the_mean_belief_in_the_intended_goal() -> None:
    assert metrics.belief_accuracy([0.2, 0.4, 0.9]) == pytest.approx(0.5)
    assert metrics.top_goal_accuracy([False, True, True, True]) == pytest.approx(0.75)


@pytest.mark.parametrize("bad", [np.zeros(3), np.zeros((2, 2, 2))], ids=["1d", "3d"])
def test_stick_traces_must_be_two_dimensional(bad: np.ndarray) -> None:
    with pytest.raises(InvalidInput):
        metrics.input_magnitude(bad)
