"""The task's state kept in the MuJoCo state vector, so that a restored state restores it.

The phase (and whatever else a task's :attr:`TaskStateMixin.TASK_STATE` lists) lives in the
MuJoCo state vector, so that restoring a recorded state (robosuite's
``sim.set_state_from_flattened``, robomimic's ``reset_to``) restores the phase, the goals, the
reward and success with it: each value is the position of a slide joint of a body of its own,
with no geoms, outside every kinematic chain, whose axis is horizontal (gravity does no work
on it) and whose velocity is zero, so the physics never changes it and it moves nothing else.
The joints come after every other joint, so the robot's and the objects' ``qpos`` indices are
those of a scene without them.
"""

from __future__ import annotations

from collections.abc import Mapping
from types import MappingProxyType
from typing import Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray
from robosuite.utils.mjcf_utils import new_body, new_inertial, new_joint

__all__ = ["TASK_STATE_PREFIX", "TaskStateMixin", "task_flag"]

TASK_STATE_PREFIX = "robosuite_sa_task_"
"""Prefix of the names of the bodies and joints that hold the task's state."""


class TaskStateMixin:
    """Reads and writes the values of :attr:`TASK_STATE` in ``self.sim`` (see the module).

    The env calls :meth:`_add_task_state_joints` when it builds its model and
    :meth:`_find_task_state` when it sets up its references; it and its tasks read and write
    the values with :meth:`_task_state` and :meth:`_set_task_state`, and ask
    :attr:`task_state_qpos` whether a model is loaded yet.
    """

    sim: Any
    TASK_STATE: ClassVar[dict[str, int]] = {"phase": 1}
    """Names and sizes of the task's values kept in the MuJoCo state vector."""

    def _init_task_state(self) -> None:
        self._task_state_adr: dict[str, slice] = {}  # qpos of each TASK_STATE value
        self._task_state_vel: dict[str, slice] = {}  # and its qvel

    @property
    def task_state_qpos(self) -> Mapping[str, slice]:
        """Where each value of :attr:`TASK_STATE` sits in ``sim.data.qpos`` (read-only); empty
        until the first model is loaded."""
        return MappingProxyType(self._task_state_adr)

    def _add_task_state_joints(self, worldbody: Any) -> None:
        """Append one body with one slide joint per value entry to ``worldbody``."""
        for name, size in self.TASK_STATE.items():
            for k in range(size):
                body = new_body(name=f"{TASK_STATE_PREFIX}{name}{k}", pos=(0.0, 0.0, -5.0))
                body.append(new_inertial(mass=1.0, diaginertia=(1.0, 1.0, 1.0)))
                body.append(
                    new_joint(
                        name=f"{TASK_STATE_PREFIX}{name}{k}",
                        type="slide",
                        axis=(1, 0, 0),
                        limited="false",
                        damping=0.0,
                    )
                )
                worldbody.append(body)

    def _find_task_state(self, model: Any) -> None:
        """Where each value sits in ``qpos`` and ``qvel`` of the loaded ``model``."""
        self._task_state_adr, self._task_state_vel = {}, {}
        for name, size in self.TASK_STATE.items():
            ids = [model.joint_name2id(f"{TASK_STATE_PREFIX}{name}{k}") for k in range(size)]
            qpos, dof = int(model.jnt_qposadr[ids[0]]), int(model.jnt_dofadr[ids[0]])
            # one slide joint per value, one after the other: one slice each
            self._task_state_adr[name] = slice(qpos, qpos + size)
            self._task_state_vel[name] = slice(dof, dof + size)

    def _task_state(self, name: str) -> NDArray[np.float64]:
        """The value ``name`` of :attr:`TASK_STATE`, read from the simulation (a copy)."""
        return np.array(self.sim.data.qpos[self._task_state_adr[name]])

    def _set_task_state(self, name: str, value: ArrayLike) -> None:
        """Write the value ``name`` of :attr:`TASK_STATE` into the simulation state."""
        self.sim.data.qpos[self._task_state_adr[name]] = value
        self.sim.data.qvel[self._task_state_vel[name]] = 0.0

    def _task_choice(self, name: str, choices: tuple[str, ...]) -> str:
        """The value ``name`` of :attr:`TASK_STATE` read as an index into ``choices``."""
        index = round(float(self._task_state(name)[0]))
        return choices[min(max(index, 0), len(choices) - 1)]

    def _task_flag(self, name: str) -> bool:
        """The value ``name`` of :attr:`TASK_STATE` read as a flag."""
        return bool(self._task_state(name)[0] > 0.5)


def task_flag(name: str, doc: str) -> property:
    """A property reading and writing the one-entry value ``name`` of ``TASK_STATE`` as a flag."""

    def get(self: TaskStateMixin) -> bool:
        return self._task_flag(name)

    def set_(self: TaskStateMixin, value: bool) -> None:
        self._set_task_state(name, [float(value)])

    return property(get, set_, doc=doc)
