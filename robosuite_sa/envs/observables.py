"""The task observables every robosuite-sa env adds to robosuite's: goals, phase, objects.

They are robosuite observables of the ``object`` modality, so robosuite concatenates them, in
the order :func:`task_observables` gives, into ``object-state``; robomimic's env wrapper hands
a policy that concatenation (and nothing else of the task) as its ``object`` key, at
collection, export and rollout alike. :func:`object_state_layout` says where each lies in it
and :func:`state_names` names every element, for exports that keep them apart.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
from numpy.typing import NDArray
from robosuite.utils.observables import Observable, sensor

__all__ = ["OBJECT_MODALITY", "object_state_layout", "state_names", "task_observables"]

OBJECT_MODALITY = "object"
"""The robosuite modality of the task observables: robosuite concatenates it into
``object-state``, robomimic's ``object``."""


def task_observables(env: Any) -> list[Observable]:
    """``goal_pos``, ``phase_index`` and ``object_pos`` of a robosuite-sa ``env``.

    ``goal_pos`` is ``MAX_GOALS`` positions (zeros past the current goals), ``phase_index``
    the phase's index, ``object_pos`` the positions of the bodies ``env.observed_body_ids`` (the
    objects ``env.object_names``), all world frame, in metres.
    """

    @sensor(modality=OBJECT_MODALITY)
    def goal_pos(obs_cache: dict[str, Any]) -> NDArray[np.float64]:
        out = np.zeros((env.MAX_GOALS, 3))
        pos = env.goals().positions
        out[: len(pos)] = pos
        return out.ravel()

    @sensor(modality=OBJECT_MODALITY)
    def phase_index(obs_cache: dict[str, Any]) -> NDArray[np.float64]:
        return np.array([float(env.phase_index)])

    @sensor(modality=OBJECT_MODALITY)
    def object_pos(obs_cache: dict[str, Any]) -> NDArray[np.float64]:
        return np.array(env.sim.data.body_xpos[env.observed_body_ids]).ravel()

    # One observable for all objects: robosuite updates every observable at every physics
    # substep, so one per object would cost more than the sensors themselves.
    return [
        Observable(name=s.__name__, sensor=s, sampling_rate=env.control_freq)
        for s in (goal_pos, phase_index, object_pos)
    ]


def _modality_parts(env: Any, modality: str, raw: Mapping[str, Any]) -> list[tuple[str, int]]:
    """``(name, size)`` of the active observables of ``modality``, in robosuite's order of
    concatenation (``env._get_observations`` walks ``env._observables`` in order)."""
    return [
        (name, int(np.size(raw[name])))
        for name, observable in env._observables.items()
        if observable.modality == modality
        and observable.is_enabled()
        and observable.is_active()
        and name in raw
    ]


def object_state_layout(env: Any, raw: Mapping[str, Any]) -> dict[str, tuple[int, int]]:
    """Where each observable of the ``object`` modality lies in ``object-state``.

    Args:
        env: a robosuite env.
        raw: its observation dict (``env._get_observations()``), for the sizes.

    Returns:
        ``{name: (start, stop)}``, in order: ``object-state[start:stop]`` is ``raw[name]``.
    """
    layout: dict[str, tuple[int, int]] = {}
    start = 0
    for name, size in _modality_parts(env, OBJECT_MODALITY, raw):
        layout[name] = (start, start + size)
        start += size
    return layout


_AXES = ("x", "y", "z")
_QUAT = ("qx", "qy", "qz", "qw")  # robosuite's quaternions are (x, y, z, w)


def _element_names(env: Any, name: str, size: int) -> list[str]:
    """One name per element of observable ``name``: axes for positions, the components of
    quaternions, goal and object names where the task knows them, else indices."""
    if name == "goal_pos":
        return [f"goal_pos.{i}.{a}" for i in range(size // 3) for a in _AXES]
    if name == "object_pos":
        objects = tuple(getattr(env, "object_names", ()))
        if len(objects) * 3 == size:
            return [f"object_pos.{o}.{a}" for o in objects for a in _AXES]
    if name == "phase_index" and size == 1:
        return ["phase_index"]
    if "quat" in name and size == 4:
        return [f"{name}.{q}" for q in _QUAT]
    if name.endswith("_pos") and size == 3:
        return [f"{name}.{a}" for a in _AXES]
    return [f"{name}.{i}" for i in range(size)]


def state_names(env: Any, raw: Mapping[str, Any], modalities: tuple[str, ...]) -> list[str]:
    """A name for every element of the concatenated ``<modality>-state`` vectors of
    ``modalities`` (e.g. ``("robot0_proprio", "object")``), in the order robosuite
    concatenates them; :func:`_element_names` gives the names."""
    names: list[str] = []
    for modality in modalities:
        for name, size in _modality_parts(env, modality, raw):
            names += _element_names(env, name, size)
    return names
