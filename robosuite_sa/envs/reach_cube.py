"""ReachCube, the paper's first study: three coloured cubes, reach the green one."""

from __future__ import annotations

import numbers
from typing import Any, ClassVar

import numpy as np
from robosuite.models.objects import BoxObject, MujocoObject
from robosuite.utils.placement_samplers import UniformRandomSampler

from robosuite_sa.assist.goals import GoalSet
from robosuite_sa.envs.base import SharedAutonomyEnv
from robosuite_sa.errors import unknown_name

__all__ = ["ReachCube"]

_RGBA = {
    "red": (0.85, 0.1, 0.1, 1.0),
    "blue": (0.1, 0.25, 0.9, 1.0),
    "green": (0.1, 0.75, 0.2, 1.0),
}


class ReachCube(SharedAutonomyEnv):
    """Reach the green cube among a red, a blue and a green one.

    Success: the gripper (grip site) within 3 cm of the green cube's centre. The goals are the
    three cube centres in every phase; the intended goal is always ``"green"``.

    Args:
        robots: robosuite robot name(s); one single-arm robot.
        layout: ``0``, ``1`` or ``2`` for a fixed layout of :attr:`LAYOUTS`; ``None`` places
            the cubes at random (from the env's seed) at every (non-deterministic) reset.
        **kwargs: see :class:`~robosuite_sa.envs.base.SharedAutonomyEnv`.

    Raises:
        UnknownName: for a ``layout`` that is not 0, 1, 2 or ``None``.
    """

    PHASES: ClassVar[tuple[str, ...]] = ("reach", "done")
    CUBES: ClassVar[tuple[str, ...]] = ("red", "blue", "green")
    MAX_GOALS: ClassVar[int] = 3
    LAYOUTS: ClassVar[tuple[dict[str, tuple[float, float]], ...]] = (
        # cube centres (x, y) in metres from the table centre
        {"red": (0.05, 0.2), "blue": (0.05, -0.2), "green": (0.08, 0.0)},  # green in the middle
        {"red": (0.08, 0.0), "blue": (0.05, -0.2), "green": (0.05, 0.2)},  # green on the left
        {"red": (-0.05, 0.18), "blue": (0.12, 0.0), "green": (-0.02, -0.2)},  # green near right
    )
    SUCCESS_DISTANCE: ClassVar[float] = 0.03  # m
    HALF_SIZE: ClassVar[float] = 0.02  # m, cube half edge
    DEFAULT_FOOTPRINT: ClassVar[float] = 0.03  # m, a marker disc reaches past the corners

    def __init__(
        self, robots: str | list[str], *, layout: int | None = None, **kwargs: Any
    ) -> None:
        valid = isinstance(layout, numbers.Integral) and not isinstance(layout, bool)
        if layout is not None and not (valid and 0 <= layout < len(self.LAYOUTS)):
            raise unknown_name("layout", layout, [*range(len(self.LAYOUTS)), None])
        self.layout = None if layout is None else int(layout)  # np.int64(1) is layout 1
        self.cubes: dict[str, BoxObject] = {}
        super().__init__(robots, **kwargs)

    def _scene_objects(self) -> list[MujocoObject]:
        h = self.HALF_SIZE
        self.cubes = {
            c: BoxObject(name=f"{c}_cube", size=[h, h, h], rgba=list(_RGBA[c])) for c in self.CUBES
        }
        self._sampler = UniformRandomSampler(
            name="cube_sampler",
            mujoco_objects=list(self.cubes.values()),
            x_range=[-0.12, 0.12],
            y_range=[-0.25, 0.25],
            rotation=0.0,
            ensure_object_boundary_in_range=False,
            ensure_valid_placement=True,
            reference_pos=self.table_offset,
            z_offset=0.002,
            rng=self.rng,
        )
        return list(self.cubes.values())

    def _placement_samplers(self) -> list[Any]:
        sampler = getattr(self, "_sampler", None)
        return [] if sampler is None else [sampler]

    def _sample_placements(self) -> None:
        if self.layout is None:
            for pos, quat, obj in self._sampler.sample().values():
                self._set_free_pose(obj, pos, quat)
        else:
            z = self.table_offset[2] + self.HALF_SIZE + 0.002
            for c, (x, y) in self.LAYOUTS[self.layout].items():
                self._set_free_pose(self.cubes[c], (x, y, z), (1.0, 0.0, 0.0, 0.0))

    def _draw_intent(self) -> None:
        """The intent is fixed: the green cube."""

    def _observed_objects(self) -> dict[str, MujocoObject]:
        return dict(self.cubes)

    def _current_goals(self) -> GoalSet:
        """The three cube centres."""
        return GoalSet(self.CUBES, [self._body_pos(self.cubes[c]) for c in self.CUBES])

    @property
    def intended_goal(self) -> str:
        """Always ``"green"``."""
        return "green"

    def _phase_from_state(self) -> str:
        return "done" if self._check_success() else "reach"

    def _check_success(self) -> bool:
        """The grip site is within :attr:`SUCCESS_DISTANCE` of the green cube's centre."""
        d = np.linalg.norm(self.eef_pos() - self._body_pos(self.cubes["green"]))
        return bool(d < self.SUCCESS_DISTANCE)
