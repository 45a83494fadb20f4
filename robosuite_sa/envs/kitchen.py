"""The kitchen scene shared by Seasoning, Drink and Utensil, and their common task logic.

Layout (world frame, x away from the robot, y to the robot's left, table top at z = 0.8 m;
nominal spots in :attr:`KitchenEnv.NOMINAL_XY`): the plate of food in the middle; on the
robot's left the salt and pepper shakers, one behind the other 8 cm apart (ambiguous goals
on purpose, lined up along x because the fingers open along y); nearest the robot the fork
(left) and the spoon (right), lying along x; on the right the soda can and, farther out,
the mug. The plate and the mug are fixtures. Each object is jittered by up to ``jitter``
metres from its nominal spot by robosuite's
:class:`~robosuite.utils.placement_samplers.UniformRandomSampler` with the env's
``self.rng``.

Goals (where the gripper should go):

* empty-handed (phase ``reach_item``): the graspable items :attr:`KitchenEnv.ITEMS`, at
  their grasp points;
* carrying (every other phase): the places :attr:`KitchenEnv.PLACES` the task's item can go,
  as release points ``CLEARANCE`` above each place's surface with the item hanging from the
  gripper: ``plate``, ``mug``, ``plate_left`` and ``plate_right`` (on the table either side of
  the plate, ``SIDE_OFFSET`` from its centre) and ``base`` (where the item stood at reset).
"""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np
from numpy.typing import NDArray
from robosuite.models.objects import MujocoObject
from robosuite.utils.placement_samplers import UniformRandomSampler

from robosuite_sa.assist.goals import GoalSet
from robosuite_sa.checks import check_number
from robosuite_sa.envs import objects as kobj
from robosuite_sa.envs.base import SharedAutonomyEnv
from robosuite_sa.envs.task_state import task_flag
from robosuite_sa.errors import unknown_name

__all__ = ["KitchenEnv"]

_UPRIGHT_COS = float(np.cos(np.deg2rad(20.0)))
_RELEASE_STEPS = 3  # control steps without a grasp contact before the item counts as released


def _geom_mask(model: Any, geom_names: Any) -> NDArray[np.bool_]:
    """``(ngeom,)`` booleans of ``model``, True exactly for the geoms named ``geom_names``."""
    mask = np.zeros(model.ngeom, dtype=bool)
    mask[[model.geom_name2id(g) for g in geom_names]] = True
    return mask


class KitchenEnv(SharedAutonomyEnv):
    """The kitchen scene and the logic common to its tasks.

    A task sets :attr:`TARGETS` (the items it may want), :attr:`CARRY_PLACE` (where each goes
    first) and :attr:`RETURNS` (whether it must then go back to its base position).

    On UR5e, Kinova3 and Jaco the env uses another gripper unless ``gripper_types`` is given
    (:data:`~robosuite_sa.envs.robots.RECOMMENDED_GRIPPERS`): robosuite 1.5.2's default
    Robotiq85 stalls about 6 cm open (its finger links collide with its knuckles), too wide
    to hold the 4-5 cm items, and Jaco's three-finger gripper does not hold them either.

    Args:
        robots: robosuite robot name(s); one single-arm robot.
        target: the item the task wants, one of :attr:`TARGETS`; ``None`` draws it from the
            env's seed at every (non-deterministic) reset.
        jitter: half-width (m) of the square each object is placed in around its nominal spot.
        **kwargs: see :class:`~robosuite_sa.envs.base.SharedAutonomyEnv`.

    Raises:
        UnknownName: for a ``target`` not in :attr:`TARGETS`.
        InvalidConfig: for a ``jitter`` outside ``[0, MAX_JITTER]``.
    """

    _abstract = True

    ITEMS: ClassVar[tuple[str, ...]] = ("salt", "pepper", "can", "spoon", "fork")
    """The graspable items: the candidate goals while empty-handed."""
    PLACES: ClassVar[tuple[str, ...]] = ("plate", "mug", "plate_left", "plate_right", "base")
    """The places a carried item can go: the candidate goals while carrying."""
    MAX_GOALS: ClassVar[int] = 5
    TARGETS: ClassVar[tuple[str, ...]] = ()
    CARRY_PLACE: ClassVar[dict[str, str]] = {}
    RETURNS: ClassVar[bool] = False

    NOMINAL_XY: ClassVar[dict[str, tuple[float, float]]] = {
        "plate": (0.06, 0.0),
        "mug": (0.15, -0.27),
        "salt": (-0.08, 0.22),
        "pepper": (0.0, 0.22),
        "can": (-0.05, -0.24),
        "spoon": (-0.12, -0.08),
        "fork": (-0.12, 0.08),
    }
    MARKER_FOOTPRINT: ClassVar[dict[str, float]] = {
        "salt": 0.02, "pepper": 0.02, "can": 0.033, "spoon": 0.022, "fork": 0.022,
        "plate": 0.085, "mug": 0.045, "plate_left": 0.02, "plate_right": 0.02, "base": 0.025,
    }  # fmt: skip
    CLEARANCE: ClassVar[float] = 0.04  # m between a carried item's bottom and the place below
    SIDE_OFFSET: ClassVar[float] = 0.15  # m from the plate's centre to plate_left/plate_right
    ABOVE_RADIUS: ClassVar[dict[str, float]] = {"plate": 0.07, "mug": 0.05}
    RETURN_TOLERANCE: ClassVar[float] = 0.03  # m, "within 3 cm of its base position"
    # Approach targets (assist_targets; REACH_LIFT and OVER_RADIUS in the base).
    CARRY_CLEARANCE: ClassVar[float] = 0.03  # m a carried item's bottom clears the tallest item
    MAX_JITTER: ClassVar[float] = 0.03  # m; more and neighbouring items could overlap
    TASK_STATE: ClassVar[dict[str, int]] = {
        "phase": 1,
        "held": 1,  # the gripper holds the task's item (after the release hysteresis)
        "misses": 1,  # control steps without a grasp contact, up to _RELEASE_STEPS
        "visited": 1,  # the held item has been above its carry place (returning tasks)
        "target": 1,  # index of the task's item in TARGETS
        "target_base": 3,  # where the task's item stood at reset (world, m)
    }

    def __init__(
        self,
        robots: str | list[str],
        *,
        target: str | None = None,
        jitter: float = 0.015,
        **kwargs: Any,
    ) -> None:
        if target is not None and target not in self.TARGETS:
            raise unknown_name("target", target, self.TARGETS)
        jitter = check_number("jitter", jitter, 0.0, self.MAX_JITTER, unit=" m")
        self._fixed_target = target
        # What was drawn at the last reset; the live value is in the simulation state.
        self._drawn_target = target if target is not None else self.TARGETS[0]
        self.jitter = float(jitter)
        self.items: dict[str, kobj.KitchenItem] = {}
        self.base_pos: dict[str, NDArray[np.float64]] = {}
        super().__init__(robots, **kwargs)

    # ----------------------------------------------------------------- task state
    @property
    def target(self) -> str:
        """The item the task wants this episode, one of :attr:`TARGETS` (simulation state)."""
        if not self.task_state_qpos:  # before the first model is loaded
            return self._drawn_target
        return self._task_choice("target", self.TARGETS)

    @target.setter
    def target(self, name: str) -> None:
        self._drawn_target = name
        if self.task_state_qpos:
            self._set_task_state("target", [self.TARGETS.index(name)])

    _held = task_flag("held", "The gripper holds the task's item (after the release hysteresis).")

    @property
    def _misses(self) -> int:
        return round(float(self._task_state("misses")[0]))

    @_misses.setter
    def _misses(self, value: int) -> None:
        self._set_task_state("misses", [float(min(value, _RELEASE_STEPS))])

    _visited = task_flag("visited", "The held item has been above its carry place.")

    def _target_base(self) -> NDArray[np.float64]:
        """Where the task's item stood at reset (world, m), from the simulation state."""
        return self._task_state("target_base")

    # ----------------------------------------------------------------- scene
    def _scene_objects(self) -> list[MujocoObject]:
        self.items = {
            "plate": kobj.make_plate(),
            "mug": kobj.make_mug(),
            "salt": kobj.make_shaker("salt", (0.95, 0.95, 0.95, 1.0)),
            "pepper": kobj.make_shaker("pepper", (0.15, 0.15, 0.15, 1.0)),
            "can": kobj.make_can(),
            "spoon": kobj.make_utensil("spoon", "spoon", (0.75, 0.75, 0.8, 1.0)),
            "fork": kobj.make_utensil("fork", "fork", (0.6, 0.6, 0.68, 1.0)),
        }
        self._samplers = [
            UniformRandomSampler(
                name=f"{name}_sampler",
                mujoco_objects=item.obj,
                x_range=[-self.jitter, self.jitter],
                y_range=[-self.jitter, self.jitter],
                rotation=0.0,
                ensure_object_boundary_in_range=False,
                ensure_valid_placement=False,  # nominal spots are apart; long utensils would fail
                reference_pos=self.table_offset + np.array([*self.NOMINAL_XY[name], 0.0]),
                z_offset=0.002,
                rng=self.rng,
            )
            for name, item in self.items.items()
        ]
        return [item.obj for item in self.items.values()]

    def _placement_samplers(self) -> list[Any]:
        return list(getattr(self, "_samplers", []))

    def _sample_placements(self) -> None:
        by_obj = {item.obj.name: item for item in self.items.values()}
        for sampler in self._samplers:
            for pos, quat, obj in sampler.sample().values():
                # robosuite's bottom_offset is off for the can mesh: rest each item 1 mm above
                # the table from its measured base height, so the base pose is where it settles.
                z = self.table_offset[2] + by_obj[obj.name].base_height + 0.001
                if obj.joints:
                    self._set_free_pose(obj, (pos[0], pos[1], z), quat)
                else:  # a fixture: move its body in the model (saved with the model's XML)
                    bid = self.sim.model.body_name2id(obj.root_body)
                    self.sim.model.body_pos[bid] = (pos[0], pos[1], z - 0.001)
                    self.sim.model.body_quat[bid] = quat
        self.sim.forward()
        self.base_pos = {name: self._body_pos(self.items[name].obj) for name in self.ITEMS}

    def _draw_intent(self) -> None:
        if self._fixed_target is None:
            self.target = str(self.TARGETS[int(self.rng.integers(len(self.TARGETS)))])
        else:
            self.target = self._fixed_target

    def _episode_meta(self) -> dict[str, Any]:
        return {
            "target": self.target,
            "base_pos": {k: [float(x) for x in v] for k, v in self.base_pos.items()},
        }

    def _restore_episode(self, meta: dict[str, Any]) -> None:
        task = meta.get("robosuite_sa") if isinstance(meta, dict) else None
        if not task:
            return  # same episode reloaded: keep what was drawn
        if task.get("target") in self.TARGETS:
            self.target = task["target"]
        if "base_pos" in task:
            self.base_pos = {k: np.asarray(v, dtype=float) for k, v in task["base_pos"].items()}

    def _reset_task_state(self) -> None:
        self.target = self._drawn_target  # a reloaded model starts from a zero state
        self._set_task_state("target_base", self.base_pos[self.target])
        self._held = False
        self._misses = 0
        self._visited = False

    def _observed_objects(self) -> dict[str, MujocoObject]:
        return {name: item.obj for name, item in self.items.items()}

    # ----------------------------------------------------------------- geometry
    def grasp_point(self, name: str) -> NDArray[np.float64]:
        """World position where the gripper should close on item ``name`` (m)."""
        item = self.items[name]
        return self._body_pos(item.obj) + self._body_mat(item.obj) @ item.grasp_offset

    def _bottom_z(self, name: str) -> float:
        return float(self._body_pos(self.items[name].obj)[2] - self.items[name].base_height)

    def place_surface(self, place: str) -> NDArray[np.float64]:
        """World point on the surface of ``place`` (one of :attr:`PLACES`) an item goes to."""
        table_z = self.table_offset[2]
        if place in ("plate", "mug"):
            p = self._body_pos(self.items[place].obj)
            return np.array([p[0], p[1], self._bottom_z(place) + self.items[place].top_height])
        if place in ("plate_left", "plate_right"):
            p = self._body_pos(self.items["plate"].obj)
            side = 1.0 if place == "plate_left" else -1.0
            return np.array([p[0], p[1] + side * self.SIDE_OFFSET, table_z])
        if place == "base":
            b = self._target_base()
            return np.array([b[0], b[1], table_z])
        raise unknown_name("place", place, self.PLACES)

    def release_point(self, place: str) -> NDArray[np.float64]:
        """Where the gripper holding the task's item should be to hold it above ``place``."""
        return self.place_surface(place) + np.array(
            [0.0, 0.0, self.items[self.target].grasp_height + self.CLEARANCE]
        )

    def clearance_above(self, place: str) -> float:
        """Height (m) of the task item's bottom above the surface of ``place``."""
        return self._bottom_z(self.target) - float(self.place_surface(place)[2])

    def _above(self, name: str, place: str) -> bool:
        s = self.place_surface(place)
        p = self._body_pos(self.items[name].obj)
        near = np.linalg.norm(p[:2] - s[:2]) < self.ABOVE_RADIUS.get(place, 0.05)
        return bool(near and self._bottom_z(name) > s[2] + 0.005)

    def _settling(self, name: str) -> bool:
        """Whether item ``name`` still moves (faster than 1 cm/s or 0.2 rad/s)."""
        qvel = self.sim.data.get_joint_qvel(self.items[name].obj.joints[0])
        return bool(np.linalg.norm(qvel[:3]) > 0.01 or np.linalg.norm(qvel[3:]) > 0.2)

    def _upright(self, name: str) -> bool:
        return bool(self._body_mat(self.items[name].obj)[2, 2] > _UPRIGHT_COS)

    # ----------------------------------------------------------------- phases and goals
    def _grasped(self, name: str) -> bool:
        """Both finger pads touch item ``name`` (robosuite's ``_check_grasp``, on geom ids).

        robosuite's check compares geom names contact by contact in Python; this looks the
        contacts' geom ids up in per-geom boolean masks (about 10 us a step, against some 150 us
        with ``np.isin``), which matters when it runs every control step.
        """
        d = self.sim.data
        n = d.ncon
        if n == 0:
            return False
        g1, g2 = d.contact.geom1[:n], d.contact.geom2[:n]
        item = self._geom_masks[name]
        item1, item2 = item[g1], item[g2]
        for pad in self._pad_masks:
            if not ((pad[g1] & item2) | (pad[g2] & item1)).any():
                return False
        return True

    def _setup_references(self) -> None:
        super()._setup_references()
        m = self.sim.model
        gripper = self.robots[0].gripper[self.robots[0].arms[0]]
        # One boolean per geom of the model: True for the geoms of a finger pad, of an item.
        self._pad_masks = [
            _geom_mask(m, gripper.important_geoms[k]) for k in ("left_fingerpad", "right_fingerpad")
        ]
        self._geom_masks = {
            name: _geom_mask(m, item.obj.contact_geoms) for name, item in self.items.items()
        }

    def _update_hold(self) -> None:
        if self._grasped(self.target):
            self._held, self._misses = True, 0
        else:
            self._misses += 1
            if self._misses >= _RELEASE_STEPS:
                self._held = False

    @property
    def holding(self) -> bool:
        """Whether the gripper holds the task's item (released after a few steps without grasp)."""
        return self._held

    def _phase_from_state(self) -> str:
        self._update_hold()
        if self.RETURNS and self._held and self._above(self.target, self.CARRY_PLACE[self.target]):
            self._visited = True
        if self._check_success():
            return "done"
        if not self._held:
            if self._phase in ("carry_to_target", "return") and self._settling(self.target):
                return self._phase  # just let go: judge where it lands once it rests
            return "reach_item"
        if self.RETURNS and self._visited:
            return "return"
        return "carry_to_target"

    def _current_goals(self) -> GoalSet:
        """Grasp points of the items in ``reach_item``, else release points of the places.

        Names are :attr:`ITEMS` or :attr:`PLACES`; positions are world-frame metres.
        """
        if self._phase == "reach_item":
            return GoalSet(self.ITEMS, [self.grasp_point(n) for n in self.ITEMS])
        return GoalSet(self.PLACES, [self.release_point(p) for p in self.PLACES])

    def assist_targets(self) -> GoalSet:
        """The approach to each goal: where the assistance steers (names as :meth:`goals`).

        A goal's target is its position lifted to a safe height while the gripper is not
        over it, lowered onto it as the gripper comes over it: with ``x`` the gripper's
        sideways distance to the goal, the lift is full beyond ``OVER_RADIUS[1]`` (3 cm),
        zero within ``OVER_RADIUS[0]`` (1 cm), linear between. The safe height is
        ``REACH_LIFT`` (12 cm, the simulated operator's own hover) above a grasp point while
        empty-handed (the fingers come down
        on an item from above, never against its side), and, while carrying, high enough for
        the carried item's bottom to clear the tallest item of the scene by
        ``CARRY_CLEARANCE`` (it is never dragged through another), or the release point if
        that is higher. Released over an item, the assistance therefore lowers the gripper
        straight onto it.
        """
        goals = self.goals()
        pos = np.array(goals.positions)
        if self._phase == "reach_item":
            safe_z = pos[:, 2] + self.REACH_LIFT
        else:
            tallest = max(item.top_height for item in self.items.values())
            carry_z = self.table_offset[2] + tallest + self.CARRY_CLEARANCE
            carry_z += self.items[self.target].grasp_height
            safe_z = np.maximum(pos[:, 2], carry_z)
        return GoalSet(goals.names, self._approach(pos, safe_z))

    @property
    def intended_goal(self) -> str:
        """The wanted item, then its carry place, then (returning tasks) ``base``."""
        if self._phase == "reach_item":
            return self.target
        if self.RETURNS and self._phase in ("return", "done"):
            return "base"
        return self.CARRY_PLACE[self.target]

    def _check_success(self) -> bool:
        """Returning tasks: visited the carry place, then released upright at its base."""
        if not self.RETURNS or not self._visited or self._held:
            return False
        pos = self._body_pos(self.items[self.target].obj)
        near_base = np.linalg.norm(pos - self._target_base()) < self.RETURN_TOLERANCE
        return bool(near_base and self._upright(self.target))
