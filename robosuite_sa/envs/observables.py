"""The task observables every robosuite-sa env adds to robosuite's: goals, phase, objects."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray
from robosuite.utils.observables import Observable, sensor

__all__ = ["task_observables"]


def task_observables(env: Any) -> list[Observable]:
    """``goal_pos``, ``phase_index`` and ``object_pos`` of a robosuite-sa ``env``.

    ``goal_pos`` is ``MAX_GOALS`` positions (zeros past the current goals), ``phase_index``
    the phase's index, ``object_pos`` the positions of ``env._observed_objects()`` (through the
    body ids ``env._observed_body_ids``), all world frame, in metres.
    """
    modality = "object"

    @sensor(modality=modality)
    def goal_pos(obs_cache: dict[str, Any]) -> NDArray[np.float64]:
        out = np.zeros((env.MAX_GOALS, 3))
        pos = env.goals().positions
        out[: len(pos)] = pos
        return out.ravel()

    @sensor(modality=modality)
    def phase_index(obs_cache: dict[str, Any]) -> NDArray[np.float64]:
        return np.array([float(env.phase_index)])

    @sensor(modality=modality)
    def object_pos(obs_cache: dict[str, Any]) -> NDArray[np.float64]:
        return np.array(env.sim.data.body_xpos[env._observed_body_ids]).ravel()

    # One observable for all objects: robosuite updates every observable at every physics
    # substep, so one per object would cost more than the sensors themselves.
    return [
        Observable(name=s.__name__, sensor=s, sampling_rate=env.control_freq)
        for s in (goal_pos, phase_index, object_pos)
    ]
