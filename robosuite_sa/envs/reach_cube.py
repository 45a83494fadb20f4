"""ReachCube, the paper's first study: up to three coloured cubes, reach the intended one.

The cubes stand in a fixed layout (:attr:`ReachCube.LAYOUTS`, positions from the table
centre), at random, or where a *layout mapping* puts them: goal positions in the robot's base
frame, as a real robot's logs give them (:meth:`ReachCube.make_layout`), among them the
paper's own three layouts (:attr:`ReachCube.PAPER_LAYOUTS`). A layout mapping may also give
the end effector's start, which inverse kinematics (:func:`solve_site_ik`) turns into the
arm's initial joint positions.
"""

from __future__ import annotations

import copy
import json
import math
import numbers
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any, ClassVar

import mujoco
import numpy as np
from numpy.typing import ArrayLike, NDArray
from robosuite.models.objects import BoxObject, MujocoObject
from robosuite.utils.placement_samplers import UniformRandomSampler

from robosuite_sa.assist.goals import GoalSet
from robosuite_sa.envs.base import SharedAutonomyEnv
from robosuite_sa.errors import InvalidConfig, unknown_name

__all__ = ["IKResult", "ReachCube", "solve_site_ik"]

_RGBA = {
    "red": (0.85, 0.1, 0.1, 1.0),
    "blue": (0.1, 0.25, 0.9, 1.0),
    "green": (0.1, 0.75, 0.2, 1.0),
    "yellow": (0.95, 0.8, 0.1, 1.0),
}
# Cubes whose names are not colours, in the order they appear in a layout's goals.
_PALETTE = (
    (0.95, 0.5, 0.1, 1.0),  # orange
    (0.6, 0.2, 0.8, 1.0),  # purple
    (0.1, 0.8, 0.85, 1.0),  # cyan
)
_LAYOUT_KEYS = ("goals", "intended", "start", "frame")
_FRAMES = ("base",)
_GOAL_NAME = re.compile(r"[A-Za-z0-9_-]{1,32}")  # becomes a MuJoCo body name: "<name>_cube"
_IDENTITY_WXYZ = (1.0, 0.0, 0.0, 0.0)
_PAPER_START = (0.3075, 0.0002, 0.4874)  # m, robot base frame: the real end effector's start


def _coords(value: object, where: str) -> list[float]:
    """``value`` as three finite floats, or an :class:`InvalidConfig` naming ``where``."""
    what = f"`{where}` must be 3 finite numbers (x, y, z in metres, robot base frame)"
    if isinstance(value, np.ndarray) and value.ndim == 1:
        items = value.tolist()
    elif isinstance(value, Sequence) and not isinstance(value, str | bytes):
        items = list(value)
    else:
        raise InvalidConfig(f"{what}, got {value!r}")
    if len(items) != 3:
        raise InvalidConfig(f"{what}, got {len(items)} values: {value!r}")
    out = []
    for v in items:
        if isinstance(v, bool | np.bool_) or not isinstance(v, numbers.Real):
            raise InvalidConfig(f"{what}, got the non-numeric {v!r} in {value!r}")
        if not math.isfinite(float(v)):
            raise InvalidConfig(f"{what}, got the non-finite {v!r} in {value!r}")
        out.append(float(v))
    return out


def _frozen_layout(goals: dict[str, tuple[float, float, float]]) -> Mapping[str, Any]:
    """A read-only layout mapping of the paper's study: green intended, the paper's start."""
    return MappingProxyType(
        {
            "goals": MappingProxyType(goals),
            "intended": "green",
            "start": _PAPER_START,
            "frame": "base",
        }
    )


@dataclass(frozen=True)
class IKResult:
    """What :func:`solve_site_ik` reached.

    Attributes:
        qpos: the joints' positions (rad or m, one per joint asked for), within their limits.
        position_error: distance from the site to the target position (m).
        rotation_error: angle between the site's orientation and the target's (rad).
        iterations: the iterations used.
    """

    qpos: NDArray[np.float64]
    position_error: float
    rotation_error: float
    iterations: int


def solve_site_ik(
    model: mujoco.MjModel,
    site: int,
    joints: Sequence[int],
    target_pos: ArrayLike,
    target_mat: ArrayLike,
    *,
    qpos: ArrayLike,
    damping: float = 1e-2,
    max_step: float = 0.2,
    max_iterations: int = 500,
    tolerance: float = 1e-6,
) -> IKResult:
    """Joint positions putting a site at a position and orientation (damped least squares).

    Each iteration computes the site's 6-D error ``e = [p* - p; r]`` (``r`` the rotation
    vector taking the site's orientation to ``R*``, rad, weighted as metres) and MuJoCo's site
    Jacobian ``J`` (6 x n, the given joints' columns only), and steps

        dq = J^T (J J^T + damping^2 I)^-1 e,

    scaled down to ``max_step`` (rad) at most, then clipped to the joints' limits. The damping
    keeps the step bounded near singularities; from the same start, the result is the same
    every time. It stops when ``|e|`` is below ``tolerance`` or after ``max_iterations``; the
    caller checks the errors in the result.

    Args:
        model: the compiled model; a fresh ``MjData`` is used, the caller's is untouched.
        site: the site's id.
        joints: ids of the hinge or slide joints to move (their ``qpos`` is what is solved).
        target_pos: the site's target position (world, m).
        target_mat: the site's target orientation, a 3 x 3 rotation matrix (world).
        qpos: the model's full ``qpos`` to start from (the other joints keep theirs).
        damping: the damping ``lambda`` (m or rad).
        max_step: the largest joint step of one iteration (rad or m, the step's norm).
        max_iterations: the iterations at most.
        tolerance: the 6-D error's norm at which to stop.

    Returns:
        The joints' positions and the errors left.
    """
    data = mujoco.MjData(model)
    data.qpos[:] = np.asarray(qpos, dtype=np.float64)
    ids = np.asarray(joints, dtype=np.intp)
    qadr = model.jnt_qposadr[ids]
    dadr = model.jnt_dofadr[ids]
    limited = model.jnt_limited[ids].astype(bool)
    lo = np.where(limited, model.jnt_range[ids, 0], -np.inf)
    hi = np.where(limited, model.jnt_range[ids, 1], np.inf)
    p_star = np.asarray(target_pos, dtype=np.float64)
    q_star = np.zeros(4)
    mujoco.mju_mat2Quat(q_star, np.asarray(target_mat, dtype=np.float64).ravel())
    jacp = np.zeros((3, model.nv))
    jacr = np.zeros((3, model.nv))
    q_site, q_conj, q_err = np.zeros(4), np.zeros(4), np.zeros(4)
    err = np.zeros(6)

    def error() -> float:
        """The site's 6-D error now, into ``err``; its norm."""
        mujoco.mj_kinematics(model, data)
        mujoco.mj_comPos(model, data)  # the Jacobian needs the bodies' com positions
        err[:3] = p_star - data.site_xpos[site]
        mujoco.mju_mat2Quat(q_site, data.site_xmat[site])
        mujoco.mju_negQuat(q_conj, q_site)
        mujoco.mju_mulQuat(q_err, q_star, q_conj)
        mujoco.mju_quat2Vel(err[3:], q_err, 1.0)  # world-frame rotation vector, site -> target
        return float(np.linalg.norm(err))

    iterations = 0
    while error() >= tolerance and iterations < max_iterations:
        iterations += 1
        mujoco.mj_jacSite(model, data, jacp, jacr, site)
        jac = np.vstack([jacp[:, dadr], jacr[:, dadr]])
        dq = jac.T @ np.linalg.solve(jac @ jac.T + damping**2 * np.eye(6), err)
        norm = np.linalg.norm(dq)
        if norm > max_step:
            dq *= max_step / norm
        data.qpos[qadr] = np.clip(data.qpos[qadr] + dq, lo, hi)
    return IKResult(
        qpos=np.array(data.qpos[qadr]),
        position_error=float(np.linalg.norm(err[:3])),
        rotation_error=float(np.linalg.norm(err[3:])),
        iterations=iterations,
    )


@dataclass(frozen=True)
class _Placement:
    """A layout mapping resolved in the sim's world: cube centres, start, start joints."""

    cubes: dict[str, tuple[float, float, float]]
    start: tuple[float, float, float] | None
    start_qpos: NDArray[np.float64] | None


class ReachCube(SharedAutonomyEnv):
    """Reach the intended cube among up to three coloured ones.

    Success: the gripper (grip site) within 3 cm of the intended cube's centre. The goals are
    the cube centres in every phase. With ``layout`` ``0``, ``1``, ``2`` or ``None`` there are
    a red, a blue and a green cube and the intended goal is ``"green"``; a layout mapping
    names its own cubes and the intended one (:meth:`make_layout`).

    A layout mapping's goals are in the robot's base frame (metres, as a real robot's logs give
    them). The cubes rest on the table at ``x, y`` = the sim robot's base ``x, y`` plus the
    goal's; the goals' ``z`` do not set the cubes' heights (a real cup's centre sits lower than
    a block's) but the start's: the start is put at world ``(base_x + sx, base_y + sy,
    z_cube + sz - z_intended)``, as high above the intended cube as the real start was above the
    intended goal. At every reset the arm starts there: robosuite's robot resets to its
    ``init_qpos``, which is set to the inverse kinematics solution (:func:`solve_site_ik`) of
    the grip site at the start with the orientation of robosuite's default pose (the gripper
    pointing down), computed once per env. robosuite's ``initialization_noise`` is added on top
    at a reset that is not deterministic, as for any of its robots.

    Args:
        robots: robosuite robot name(s); one single-arm robot.
        layout: ``0``, ``1`` or ``2`` for a fixed layout of :attr:`LAYOUTS`; ``None`` places
            the cubes at random (from the env's seed) at every (non-deterministic) reset; a
            name of :attr:`PAPER_LAYOUTS` (``"paper1"``, ``"paper2"``, ``"paper3"``); or a
            layout mapping (:meth:`make_layout`, :meth:`check_layout`), JSON-serialisable so
            that the env can be rebuilt from its recorded keyword arguments, or that mapping's
            JSON text (a string starting with ``{``; hashable, as a study's condition options
            must be).
        **kwargs: see :class:`~robosuite_sa.envs.base.SharedAutonomyEnv`.

    Attributes:
        layout: the layout as given (an int, ``None``, a paper layout's name or JSON text)
            or, for a mapping, its checked plain-JSON copy (:meth:`check_layout`): what
            rebuilds the env.
        cube_names: the cubes (the goals' names), in the goals' order: :attr:`CUBES` for the
            layouts 0-2 and ``None``.

    Raises:
        UnknownName: for a ``layout`` that is none of these, or a mapping with an unknown
            key, frame or intended goal.
        InvalidConfig: for a layout mapping whose goals or start are not 1 to
            :attr:`MAX_GOALS` named positions of 3 finite numbers, whose cubes would lie off
            the table or overlap, or whose start the arm cannot reach within
            :attr:`START_TOLERANCE`.
    """

    PHASES: ClassVar[tuple[str, ...]] = ("reach", "done")
    CUBES: ClassVar[tuple[str, ...]] = ("red", "blue", "green")
    """The cubes of the layouts :attr:`LAYOUTS` and ``None``; see :attr:`cube_names`."""
    MAX_GOALS: ClassVar[int] = 3
    LAYOUTS: ClassVar[tuple[dict[str, tuple[float, float]], ...]] = (
        # cube centres (x, y) in metres from the table centre
        {"red": (0.05, 0.2), "blue": (0.05, -0.2), "green": (0.08, 0.0)},  # green in the middle
        {"red": (0.08, 0.0), "blue": (0.05, -0.2), "green": (0.05, 0.2)},  # green on the left
        {"red": (-0.05, 0.18), "blue": (0.12, 0.0), "green": (-0.02, -0.2)},  # green near right
    )
    PAPER_START: ClassVar[tuple[float, float, float]] = _PAPER_START
    """The real robot's end-effector start in the paper's study (robot base frame, m)."""
    PAPER_LAYOUTS: ClassVar[Mapping[str, Mapping[str, Any]]] = MappingProxyType(
        {
            "paper1": _frozen_layout(
                {"red": (0.65, 0.1, 0.1), "yellow": (0.5, -0.25, 0.1), "green": (0.45, 0.275, 0.1)}
            ),
            "paper2": _frozen_layout(
                {"red": (0.5, 0.35, 0.1), "yellow": (0.5, 0.0, 0.1), "green": (0.65, -0.15, 0.1)}
            ),
            "paper3": _frozen_layout(
                {"red": (0.5, 0.125, 0.07), "yellow": (0.55, 0.35, 0.1), "green": (0.65, 0.25, 0.1)}
            ),
        }
    )
    """The paper's three real layouts (the authors' env files; robot base frame, m): a red
    cup, a yellow mug and the green block, which is the true goal, from :attr:`PAPER_START`.
    Read-only; :meth:`check_layout` gives a plain (JSON) copy of one."""
    SUCCESS_DISTANCE: ClassVar[float] = 0.03  # m
    HALF_SIZE: ClassVar[float] = 0.02  # m, cube half edge
    DEFAULT_FOOTPRINT: ClassVar[float] = 0.03  # m, a marker disc reaches past the corners
    START_TOLERANCE: ClassVar[float] = 1e-3  # m, the start's inverse kinematics must get this close
    START_ROTATION_TOLERANCE: ClassVar[float] = 0.01  # rad, and the gripper within this of down

    def __init__(
        self,
        robots: str | list[str],
        *,
        layout: int | str | Mapping[str, Any] | None = None,
        **kwargs: Any,
    ) -> None:
        self.layout: int | str | dict[str, Any] | None
        self._layout_spec: dict[str, Any] | None
        if isinstance(layout, Mapping):
            self._layout_spec = self.check_layout(layout)
            self.layout = copy.deepcopy(self._layout_spec)  # plain JSON: rebuilds the env
        elif isinstance(layout, str) and layout.lstrip().startswith("{"):
            # A mapping's JSON text: hashable, as a study's condition options must be.
            try:
                parsed = json.loads(layout)
            except json.JSONDecodeError as exc:
                raise InvalidConfig(
                    f"`layout` starts like JSON text but is not JSON: {exc}"
                ) from exc
            self._layout_spec = self.check_layout(parsed)
            self.layout = layout
        elif isinstance(layout, str) and layout in self.PAPER_LAYOUTS:
            self._layout_spec = self.check_layout(self.PAPER_LAYOUTS[layout])
            self.layout = layout
        else:
            valid = isinstance(layout, numbers.Integral) and not isinstance(layout, bool)
            if layout is not None and not (valid and 0 <= layout < len(self.LAYOUTS)):
                allowed = [*range(len(self.LAYOUTS)), None, *self.PAPER_LAYOUTS]
                raise unknown_name("layout", layout, [*allowed, "a layout mapping or its JSON"])
            self._layout_spec = None
            self.layout = None if layout is None else int(layout)  # np.int64(1) is layout 1
        spec = self._layout_spec
        self.cube_names: tuple[str, ...] = self.CUBES if spec is None else tuple(spec["goals"])
        self._intended = "green" if spec is None else str(spec["intended"])
        self._placement: _Placement | None = None  # resolved once the first model is loaded
        self.cubes: dict[str, BoxObject] = {}
        super().__init__(robots, **kwargs)

    # ----------------------------------------------------------------- layouts
    @classmethod
    def make_layout(
        cls,
        goals: Mapping[str, ArrayLike],
        *,
        intended: str = "green",
        start: ArrayLike | None = None,
        frame: str = "base",
    ) -> dict[str, Any]:
        """A layout mapping for ``layout=``, checked: plain lists and strings (JSON).

        Args:
            goals: 1 to :attr:`MAX_GOALS` cube names (what the HUD shows; ``red``, ``green``,
                ``blue`` and ``yellow`` get their colour, other names one of a palette), each
                with its goal position ``(x, y, z)`` in the robot's base frame (m). The
                order is the goals' order.
            intended: the goal the task wants, one of ``goals``.
            start: the end effector's (grip site's) start ``(x, y, z)`` in the robot's base
                frame (m); ``None`` for robosuite's default arm pose.
            frame: the frame of ``goals`` and ``start``; only ``"base"``.

        Returns:
            ``{"goals": {name: [x, y, z]}, "intended": name, "start": [x, y, z] or None,
            "frame": "base"}``.

        Raises:
            InvalidConfig, UnknownName: as :meth:`check_layout`.
        """
        layout = {"goals": goals, "intended": intended, "start": start, "frame": frame}
        return cls.check_layout(layout)

    @classmethod
    def check_layout(cls, layout: Mapping[str, Any]) -> dict[str, Any]:
        """``layout`` checked and as plain JSON values (a new dict; ``layout`` is untouched).

        The keys are ``goals`` (required), ``intended`` (default ``"green"``), ``start``
        (default ``None``) and ``frame`` (default ``"base"``); see :meth:`make_layout`. Where
        the cubes land (on the table, apart) is checked when the env is built, against its
        table and robot.

        Raises:
            UnknownName: for an unknown key, a ``frame`` other than ``"base"`` or an
                ``intended`` not among the goals.
            InvalidConfig: for no goals, more than :attr:`MAX_GOALS`, a goal name that is not
                1 to 32 letters, digits, ``_`` or ``-``, or a position that is not 3 finite
                numbers.
        """
        if not isinstance(layout, Mapping):
            raise InvalidConfig(
                f"`layout` must be a mapping with keys {', '.join(_LAYOUT_KEYS)}; got {layout!r}"
            )
        for key in layout:
            if key not in _LAYOUT_KEYS:
                raise unknown_name("`layout` key", key, _LAYOUT_KEYS)
        if "goals" not in layout:
            raise InvalidConfig(
                f"`layout` must have `goals` (cube name -> [x, y, z]); got the keys {list(layout)}"
            )
        frame = layout.get("frame", "base")
        if frame not in _FRAMES:
            raise unknown_name("`layout['frame']`", frame, _FRAMES)
        goals = layout["goals"]
        if not isinstance(goals, Mapping) or not 1 <= len(goals) <= cls.MAX_GOALS:
            raise InvalidConfig(
                f"`layout['goals']` must map 1 to {cls.MAX_GOALS} cube names to [x, y, z], "
                f"got {goals!r}"
            )
        checked: dict[str, list[float]] = {}
        for name, pos in goals.items():
            if not isinstance(name, str) or not _GOAL_NAME.fullmatch(name):
                raise InvalidConfig(
                    f"`layout['goals']` names must be 1 to 32 letters, digits, '_' or '-', "
                    f"got {name!r}"
                )
            checked[name] = _coords(pos, f"layout['goals'][{name!r}]")
        intended = layout.get("intended", "green")
        if not isinstance(intended, str) or intended not in checked:
            raise unknown_name("`layout['intended']`", intended, list(checked))
        start = layout.get("start")
        return {
            "goals": checked,
            "intended": intended,
            "start": None if start is None else _coords(start, "layout['start']"),
            "frame": frame,
        }

    @property
    def start_pos(self) -> NDArray[np.float64] | None:
        """The world position (m) the layout starts the end effector at; ``None`` when the arm
        starts in robosuite's default pose (and for the layouts 0-2 and ``None``)."""
        p = self._placement
        return None if p is None or p.start is None else np.array(p.start)

    def _cube_rgba(self) -> dict[str, tuple[float, float, float, float]]:
        """Each cube's colour: its name's, else the palette's next (distinct up to 3 others)."""
        others = [c for c in self.cube_names if c not in _RGBA]
        return {
            c: _RGBA[c] if c in _RGBA else _PALETTE[others.index(c) % len(_PALETTE)]
            for c in self.cube_names
        }

    def _resolve_layout(self, spec: dict[str, Any]) -> _Placement:
        """The layout mapping ``spec`` in this sim: cube centres, start, the start's joints."""
        robot = self.robots[0]
        arm = robot.arms[0]
        model = self.sim.model._model
        qpos = np.array(model.qpos0)
        qpos[robot._ref_joint_pos_indexes] = robot.robot_model.init_qpos
        if robot.has_gripper[arm]:
            qpos[robot._ref_gripper_joint_pos_indexes[arm]] = robot.gripper[arm].init_qpos
        data = mujoco.MjData(model)
        data.qpos[:] = qpos
        mujoco.mj_kinematics(model, data)
        base = np.array(data.xpos[self.sim.model.body_name2id(robot.robot_model.root_body)])
        z = self.table_offset[2] + self.HALF_SIZE + 0.002
        cubes = {c: (base[0] + g[0], base[1] + g[1], z) for c, g in spec["goals"].items()}
        self._check_on_table(cubes, base)
        if spec["start"] is None:
            return _Placement(cubes=cubes, start=None, start_qpos=None)
        sx, sy, sz = spec["start"]
        start = (base[0] + sx, base[1] + sy, z + sz - spec["goals"][spec["intended"]][2])
        site = robot.eef_site_id[arm]
        joints = [self.sim.model.joint_name2id(j) for j in robot.robot_arm_joints]
        result = solve_site_ik(
            model, site, joints, start, data.site_xmat[site].reshape(3, 3), qpos=qpos
        )
        if (
            result.position_error > self.START_TOLERANCE
            or result.rotation_error > self.START_ROTATION_TOLERANCE
        ):
            raise InvalidConfig(
                f"`layout['start']` {spec['start']} (world {np.round(start, 4).tolist()}) is out "
                f"of the arm's reach with the gripper pointing down: inverse kinematics got to "
                f"{1e3 * result.position_error:.1f} mm and "
                f"{np.degrees(result.rotation_error):.2f} deg from it after {result.iterations} "
                f"iterations; it must get within {1e3 * self.START_TOLERANCE:.0f} mm and "
                f"{np.degrees(self.START_ROTATION_TOLERANCE):.2f} deg"
            )
        init = np.array(robot.robot_model.init_qpos, dtype=np.float64)
        for j, q in zip(robot.robot_arm_joints, result.qpos, strict=True):
            init[robot.robot_joints.index(j)] = q
        init.setflags(write=False)
        return _Placement(cubes=cubes, start=start, start_qpos=init)

    def _check_on_table(
        self, cubes: dict[str, tuple[float, float, float]], base: NDArray[np.float64]
    ) -> None:
        """Each cube lies wholly on the table, and no two overlap (they stand axis-aligned)."""
        h = self.HALF_SIZE
        lo = self.table_offset[:2] - np.array(self.table_full_size[:2]) / 2.0 + h
        hi = self.table_offset[:2] + np.array(self.table_full_size[:2]) / 2.0 - h
        for c, (x, y, _) in cubes.items():
            if not (lo[0] <= x <= hi[0] and lo[1] <= y <= hi[1]):
                a, b = lo - base[:2], hi - base[:2]
                raise InvalidConfig(
                    f"`layout['goals'][{c!r}]` puts the cube off the table (at world x, y = "
                    f"{x:.3f}, {y:.3f}): in the robot base frame x must be in "
                    f"[{a[0]:.3f}, {b[0]:.3f}] and y in [{a[1]:.3f}, {b[1]:.3f}] m"
                )
        names = list(cubes)
        for i, a in enumerate(names):
            for b in names[i + 1 :]:
                if all(abs(cubes[a][k] - cubes[b][k]) < 2 * h for k in (0, 1)):
                    raise InvalidConfig(
                        f"`layout['goals']` {a!r} and {b!r} overlap: the cubes ({2 * h} m wide) "
                        f"must be at least {2 * h} m apart in x or in y"
                    )

    # ----------------------------------------------------------------- robosuite hooks
    def _scene_objects(self) -> list[MujocoObject]:
        h = self.HALF_SIZE
        rgba = self._cube_rgba()
        self.cubes = {
            c: BoxObject(name=f"{c}_cube", size=[h, h, h], rgba=list(rgba[c]))
            for c in self.cube_names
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

    def _setup_references(self) -> None:
        super()._setup_references()
        if self._layout_spec is None:
            return
        # Once per env: the robot, its base and the table do not change between models.
        if self._placement is None:
            self._placement = self._resolve_layout(self._layout_spec)
        if self._placement.start_qpos is not None:
            # Before robosuite's robot.reset, which starts the arm there (noise on top when
            # the reset is not deterministic); a hard reset makes new robots, so every time.
            self.robots[0].init_qpos = np.array(self._placement.start_qpos)

    def _placement_samplers(self) -> list[Any]:
        sampler = getattr(self, "_sampler", None)
        return [] if sampler is None else [sampler]

    def _sample_placements(self) -> None:
        if self._placement is not None:
            for c, pos in self._placement.cubes.items():
                self._set_free_pose(self.cubes[c], pos, _IDENTITY_WXYZ)
        elif self.layout is None:
            for pos, quat, obj in self._sampler.sample().values():
                self._set_free_pose(obj, pos, quat)
        else:
            z = self.table_offset[2] + self.HALF_SIZE + 0.002
            for c, (x, y) in self.LAYOUTS[self.layout].items():
                self._set_free_pose(self.cubes[c], (x, y, z), _IDENTITY_WXYZ)

    def _draw_intent(self) -> None:
        """The intent is fixed by the layout."""

    def _observed_objects(self) -> dict[str, MujocoObject]:
        return dict(self.cubes)

    def _current_goals(self) -> GoalSet:
        """The cube centres, in the order of :attr:`cube_names`."""
        return GoalSet(self.cube_names, [self._body_pos(self.cubes[c]) for c in self.cube_names])

    @property
    def intended_goal(self) -> str:
        """The layout's intended cube: ``"green"`` for the layouts 0-2 and ``None``."""
        return self._intended

    def _phase_from_state(self) -> str:
        return "done" if self._check_success() else "reach"

    def _check_success(self) -> bool:
        """The grip site is within :attr:`SUCCESS_DISTANCE` of the intended cube's centre."""
        d = np.linalg.norm(self.eef_pos() - self._body_pos(self.cubes[self._intended]))
        return bool(d < self.SUCCESS_DISTANCE)
