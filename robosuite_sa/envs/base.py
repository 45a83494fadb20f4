"""The shared base of every task: a table, goal candidates, task phases and belief markers.

A task says which candidate goals exist in each phase (:meth:`SharedAutonomyEnv.goals`),
which one it wants (:attr:`SharedAutonomyEnv.intended_goal`) and how the phase follows from
the simulation state (:meth:`SharedAutonomyEnv._phase_from_state`). This base turns that
into observables (``goal_pos``, ``phase_index``, ``object_pos``), a sparse or staged
reward, and one visual-only marker disc per candidate goal, on the table around it, that
:meth:`SharedAutonomyEnv.set_goal_markers` colours and sizes from a belief.

Its parts live beside it: the task's state kept in slide joints (:mod:`.task_state`), the belief
markers (:mod:`.goal_markers`), the observables (:mod:`.observables`) and the registration with
robosuite (:mod:`._registry`, whose metaclass also makes the hooks here abstract).

Why this module is a little over 400 lines: what is left are robosuite's ``ManipulationEnv``
hooks (model loading, references, reset, pre/post action, observables, reward) and the tasks'
abstract hooks, which must be methods of the one class that robosuite registers.
"""

from __future__ import annotations

import logging
from abc import abstractmethod
from collections import OrderedDict
from typing import Any, ClassVar

import mujoco
import numpy as np
from numpy.typing import ArrayLike, NDArray
from robosuite.environments.manipulation.manipulation_env import ManipulationEnv
from robosuite.models.arenas import TableArena
from robosuite.models.objects import MujocoObject
from robosuite.models.tasks import ManipulationTask
from robosuite.utils.mjcf_utils import new_element
from robosuite.utils.observables import Observable
from robosuite.utils.transform_utils import mat2quat

from robosuite_sa.assist.goals import GoalSet
from robosuite_sa.envs._registry import SAEnvMeta
from robosuite_sa.envs.cameras import OPERATOR_VIEW, add_camera
from robosuite_sa.envs.compiled import compiled_sim, robot_models_cached
from robosuite_sa.envs.goal_markers import GoalMarkersMixin
from robosuite_sa.envs.observables import task_observables
from robosuite_sa.envs.robots import CONTACT_EXCLUDES, check_single_arm, default_gripper
from robosuite_sa.envs.task_state import TaskStateMixin
from robosuite_sa.errors import InvalidInput
from robosuite_sa.render.context import (
    carry_render_context,
    cheap_model_settings,
    cheap_scene_settings,
    free_contexts_in_their_own,
    release_offscreen_context,
    render_in_own_context,
)

__all__ = ["ARENA_MEMORY", "SharedAutonomyEnv"]

ARENA_MEMORY = "64M"
"""The size of MuJoCo's arena in each of the tasks' ``MjData`` (the ``memory`` of their MJCF's
``<size>``), in place of robosuite's ``njmax``/``nconmax`` 5000 (its ``base.xml``), which MuJoCo
turns into a 1.33 GB arena. The arena holds each step's contacts and constraints; the kitchen's
busiest steps (a grasp, items touching) use under 1 MB of it (``tests/envs/test_env_oracle.py``
checks a tenth at most). Almost none of robosuite's 1.33 GB was ever touched, but a fork must
be able to commit all of it again: a process holding a score of envs could not start a
subprocess (``ENOMEM`` from ffmpeg's start, or a study's worker pool, on a 24 GB machine). The
physics is the same to the bit: in MuJoCo 3 these sizes bound memory, not contacts."""

free_contexts_in_their_own()  # robosuite is imported: its contexts free in their own GL context

logger = logging.getLogger(__name__)


#: The longest horizon an env takes (control steps): 10**7 is six days at 20 Hz.
MAX_HORIZON = 10**7


def _check_horizon_and_seed(kwargs: dict[str, Any]) -> None:
    """``horizon`` an integer in [1, 10**7] and ``seed`` None or an integer in [0, 2**63), if
    given: robosuite takes a horizon of 0 or -1 and ends every episode at once, and numpy's
    message for a negative seed names no seed."""
    from robosuite_sa.checks import check_int, check_seed

    if "horizon" in kwargs:
        kwargs["horizon"] = check_int("horizon", kwargs["horizon"], 1, MAX_HORIZON)
    if kwargs.get("seed") is not None:
        kwargs["seed"] = check_seed(kwargs["seed"], "`seed`")


class SharedAutonomyEnv(TaskStateMixin, GoalMarkersMixin, ManipulationEnv, metaclass=SAEnvMeta):
    """A single-arm table-top task with candidate goals, phases and belief markers.

    Subclasses set :attr:`PHASES` and :attr:`MAX_GOALS` and implement :meth:`_scene_objects`,
    :meth:`_sample_placements`, :meth:`_draw_intent`, :meth:`goals`, :attr:`intended_goal`,
    :meth:`_current_goals`, :meth:`_phase_from_state` and :meth:`_check_success`, declared
    abstract: a subclass missing one cannot be instantiated (``TypeError`` naming them).

    The task's state (the phase, and whatever else :attr:`TASK_STATE` lists) lives in the
    MuJoCo state vector (:mod:`robosuite_sa.envs.task_state`): a restored state restores the
    phase, the goals, the reward and success with it. The env writes it with
    :meth:`_set_task_state` and reads it with :meth:`_task_state`. The belief markers are
    :class:`~robosuite_sa.envs.goal_markers.GoalMarkersMixin`.

    Robots whose default gripper cannot hold the kitchen items get the one in
    :data:`~robosuite_sa.envs.robots.RECOMMENDED_GRIPPERS` unless ``gripper_types`` is given
    (one log line says so).

    Args:
        robots: robosuite robot name(s); one single-arm robot.
        table_full_size: table size ``(x, y, z)`` in metres.
        table_friction: table friction ``(sliding, torsional, rolling)``.
        use_object_obs: include object and goal observables.
        reward_scale: the reward on success; ``None`` leaves it unscaled (1.0).
        reward_shaping: give a staged reward below the success reward before success.
        **kwargs: robosuite's usual arguments (``has_renderer``, ``has_offscreen_renderer``,
            ``use_camera_obs``, ``camera_names``, ``control_freq``, ``horizon``, ``seed``, ...),
            passed on to robosuite's ``ManipulationEnv``.
    """

    _abstract = True

    PHASES: ClassVar[tuple[str, ...]] = ()
    """The task's phases, in order; :attr:`task_phase` is always one of them."""
    MAX_GOALS: ClassVar[int] = 1
    """The largest number of candidate goals in any phase (one marker each)."""
    TABLE_TOP_Z: ClassVar[float] = 0.8
    # Approach targets (assist_targets): above a goal until the gripper is over it.
    REACH_LIFT: ClassVar[float] = 0.12  # m above a goal while the gripper is not over it
    OVER_RADIUS: ClassVar[tuple[float, float]] = (0.01, 0.03)  # m sideways: fully down, fully up
    MARKER_FOOTPRINT: ClassVar[dict[str, float]] = {}
    """Radius (m) of the item or place each goal marks; its marker disc reaches beyond it."""
    DEFAULT_FOOTPRINT: ClassVar[float] = 0.02
    OPERATOR_VIEW: ClassVar[tuple[tuple[float, float, float], tuple[float, float, float], float]]
    OPERATOR_VIEW = ((0.45, 1.0, 1.9), (0.2, 0.0, 0.85), 45.0)
    """The ``operatorview`` camera: position, the point it looks at (world, m), fovy (deg)."""

    def __init__(
        self,
        robots: str | list[str],
        *,
        table_full_size: tuple[float, float, float] = (0.8, 1.2, 0.05),
        table_friction: tuple[float, float, float] = (1.0, 5e-3, 1e-4),
        use_object_obs: bool = True,
        reward_scale: float | None = 1.0,
        reward_shaping: bool = False,
        **kwargs: Any,
    ) -> None:
        default_gripper(check_single_arm(robots), kwargs)
        _check_horizon_and_seed(kwargs)
        self.table_full_size = tuple(table_full_size)
        self.table_friction = tuple(table_friction)
        self.table_offset = np.array((0.0, 0.0, self.TABLE_TOP_Z))
        self.use_object_obs = use_object_obs
        self.reward_scale = reward_scale
        self.reward_shaping = reward_shaping
        self._init_task_state()
        self._init_goal_markers()
        self._goals_cache: tuple[tuple[int, float, str], GoalSet] | None = None
        super().__init__(robots=robots, **kwargs)

    # ----------------------------------------------------------------- for subclasses
    @abstractmethod
    def _scene_objects(self) -> list[MujocoObject]:
        """Build (fresh, on every model load) and return the task's objects."""

    @abstractmethod
    def _sample_placements(self) -> None:
        """Place the objects in the sim (random, from ``self.rng``); record base poses."""

    @abstractmethod
    def _draw_intent(self) -> None:
        """Choose what the task wants this episode (from ``self.rng`` when not fixed)."""

    @abstractmethod
    def _phase_from_state(self) -> str:
        """The phase that follows from the previous phase and the simulation state."""

    @abstractmethod
    def _current_goals(self) -> GoalSet:
        """The goals computed from the simulation state now (tasks implement this)."""

    @property
    @abstractmethod
    def intended_goal(self) -> str:
        """The name of the goal the task wants now; always one of ``goals().names``."""

    @abstractmethod
    def _check_success(self) -> bool:
        """Whether the task is done (robosuite's hook; every step's ``info["success"]``)."""

    def _restore_episode(self, meta: dict[str, Any]) -> None:
        """Restore the intent and base poses from :meth:`get_ep_meta` output, if present."""

    def _episode_meta(self) -> dict[str, Any]:
        """JSON-serialisable intent and base poses, for :meth:`get_ep_meta`."""
        return {}

    def goals(self) -> GoalSet:
        """The current phase's candidate goals: where the gripper should go (world, m).

        Computed once per simulation instant (keyed on the sim, its time and ``qpos``, which
        holds the phase) and shared by everything that asks during a control step: the
        wrapper, the markers and the reward ask several times a step. A reset clears it; any
        step or ``set_state`` changes the key. Code that moves fixtures in the model (not
        ``qpos``) should call :meth:`forget_goals` afterwards.
        """
        key = (id(self.sim), float(self.sim.data.time), self.sim.data.qpos.tobytes())
        if self._goals_cache is None or self._goals_cache[0] != key:
            self._goals_cache = (key, self._current_goals())
        return self._goals_cache[1]

    def assist_targets(self) -> GoalSet:
        """Where the assistance steers for each of :meth:`goals`: the same names, in order.

        :meth:`goals` is what the operator wants (the item, the place); this is where a robot
        can safely go toward it now, an approach that a grasp or a release can follow. The
        shared-autonomy wrapper asks for it every step and both infers the goal and steers
        over these positions. Here (ReachCube) each goal is approached from above: it is
        lifted by ``REACH_LIFT`` while the gripper is not over it and lowered onto it as the
        gripper comes over it (:meth:`_approach`), so the fingers never push a cube along the
        table (measured: steering straight at the cube centre pushed the green cube 25 cm and
        the episode never ended). The kitchen adds a carrying height
        (:meth:`~robosuite_sa.envs.kitchen.KitchenEnv.assist_targets`).
        """
        goals = self.goals()
        pos = np.array(goals.positions)
        return GoalSet(goals.names, self._approach(pos, pos[:, 2] + self.REACH_LIFT))

    def _approach(
        self, positions: NDArray[np.float64], safe_z: NDArray[np.float64]
    ) -> NDArray[np.float64]:
        """``positions`` lifted toward ``safe_z`` by how far the gripper is from over them.

        With ``x`` the gripper's sideways distance to a goal, the lift is full beyond
        ``OVER_RADIUS[1]`` (3 cm), zero within ``OVER_RADIUS[0]`` (1 cm), linear between.
        """
        pos = np.array(positions, dtype=np.float64)
        lo, hi = self.OVER_RADIUS
        sideways = np.linalg.norm(pos[:, :2] - self.eef_pos()[:2], axis=1)
        lift = np.clip((sideways - lo) / (hi - lo), 0.0, 1.0)
        pos[:, 2] += lift * (np.asarray(safe_z, dtype=np.float64) - pos[:, 2])
        return pos

    def forget_goals(self) -> None:
        """Drop the cached :meth:`goals` (after moving objects without stepping)."""
        self._goals_cache = None

    # ----------------------------------------------------------------- task state
    @property
    def _phase(self) -> str:
        if not self.task_state_qpos:  # before the first model is loaded
            return self.PHASES[0]
        return self._task_choice("phase", self.PHASES)

    @_phase.setter
    def _phase(self, phase: str) -> None:
        self._set_task_state("phase", [self.PHASES.index(phase)])

    # ----------------------------------------------------------------- public API
    @property
    def task_phase(self) -> str:
        """The current phase, one of :attr:`PHASES` (read from the simulation state)."""
        return self._phase

    @property
    def phase_index(self) -> int:
        """Index of :attr:`task_phase` in :attr:`PHASES`."""
        return self.PHASES.index(self._phase)

    def eef_pos(self) -> NDArray[np.float64]:
        """The end-effector (grip site) position in the world frame, ``(3,)`` metres."""
        site = self.robots[0].eef_site_id[self.robots[0].arms[0]]
        return np.array(self.sim.data.site_xpos[site])

    def eef_quat(self) -> NDArray[np.float64]:
        """The end-effector orientation as a world-frame quaternion ``(x, y, z, w)``."""
        site = self.robots[0].eef_site_id[self.robots[0].arms[0]]
        return mat2quat(np.array(self.sim.data.site_xmat[site]).reshape(3, 3))

    # ----------------------------------------------------------------- robosuite hooks
    def _load_model(self) -> None:
        super()._load_model()
        robot = self.robots[0]
        robot.robot_model.set_base_xpos(
            robot.robot_model.base_xpos_offset["table"](self.table_full_size[0])
        )
        arena = TableArena(
            table_full_size=self.table_full_size,
            table_friction=self.table_friction,
            table_offset=self.table_offset,
        )
        arena.set_origin([0, 0, 0])
        add_camera(arena, OPERATOR_VIEW, *self.OPERATOR_VIEW)
        self.model = ManipulationTask(
            mujoco_arena=arena,
            mujoco_robots=[r.robot_model for r in self.robots],
            mujoco_objects=self._scene_objects(),
        )
        prefix = robot.robot_model.naming_prefix
        for body1, body2 in CONTACT_EXCLUDES.get(type(robot.robot_model).__name__, ()):
            self.model.contact.append(
                new_element("exclude", name=None, body1=prefix + body1, body2=prefix + body2)
            )
        self._add_goal_markers(self.model.worldbody)
        self._add_task_state_joints(self.model.worldbody)
        size = self.model.root.find("size")
        if size is None:  # robosuite's base.xml has one
            size = new_element("size", name=None)
            self.model.root.append(size)
        for name in ("njmax", "nconmax"):
            size.attrib.pop(name, None)
        size.set("memory", ARENA_MEMORY)

    def _load_robots(self) -> None:
        # robosuite's, with each robot's own model (compiled on every hard reset) compiled once
        # per process and shared (envs/compiled.py)
        with robot_models_cached():
            super()._load_robots()

    def _initialize_sim(self, xml_string: str | None = None) -> None:
        # robosuite's MujocoEnv._initialize_sim (1.5.2), with the model compiled once per process
        # and copied on every reset (envs/compiled.py): the XML is the same on every reset.
        old = getattr(self, "sim", None)
        xml = xml_string if xml_string else self.model.get_xml()
        for processor in self._xml_processors:
            xml = processor(xml)
        self.sim = compiled_sim(xml)
        # A copy of the same model keeps the old sim's render context (render/context.py);
        # another model's frees it now, in its own GL context, and robosuite makes a new one
        # after the model below is set to render without multisampling.
        if not carry_render_context(old, self.sim):
            release_offscreen_context(old)
        self.sim.forward()
        self.initialize_time(self.control_freq)
        cheap_model_settings(self.sim.model)
        render_in_own_context(self.sim)  # camera observations too, with several envs

    def _destroy_sim(self) -> None:
        release_offscreen_context(self.sim)
        super()._destroy_sim()

    def _setup_references(self) -> None:
        super()._setup_references()
        m = self.sim.model
        self._find_task_state(m)
        self._find_goal_markers(m)
        ids = [m.body_name2id(obj.root_body) for obj in self._observed_objects().values()]
        self._observed_body_ids = np.array(ids, dtype=np.intp)
        self._observed_body_ids.flags.writeable = False  # handed out by observed_body_ids

    def reseed(self, seed: int | np.random.Generator) -> None:
        """Restart the env's generator from ``seed`` (an int >= 0, or a Generator to use).

        The next reset's placements and intent then follow from ``seed`` alone, whatever the
        env ran before and whether or not that reset rebuilds the model: robosuite makes the
        placement samplers from ``env.rng`` on a hard reset only, so they are pointed at the new
        generator here too. Every app, the study and the Gymnasium env seed through this.
        """
        if isinstance(seed, np.random.Generator):
            self.rng = seed
        elif isinstance(seed, int | np.integer) and not isinstance(seed, bool) and seed >= 0:
            self.rng = np.random.default_rng(int(seed))
        else:
            raise InvalidInput(f"`seed` must be an int >= 0 or a numpy Generator, got {seed!r}")
        for sampler in self._placement_samplers():
            sampler.rng = self.rng

    def _placement_samplers(self) -> list[Any]:
        """The task's placement samplers, each holding its own reference to ``self.rng``."""
        return []

    def _reset_internal(self) -> None:
        self._goals_cache = None
        super()._reset_internal()
        cheap_scene_settings(self.sim)  # reflections off in a newly made render context
        if self.deterministic_reset:
            # The model came from XML (e.g. DataCollectionWrapper): keep placements and intent.
            self._restore_episode(self._ep_meta)
        else:
            self._sample_placements()
            self._draw_intent()
        self._reset_task_state()
        self.forget_goals()  # the items were just placed, at the same simulation time
        self.sim.forward()
        self._phase = self.PHASES[0]
        self._phase = self._phase_from_state()
        self.reset_goal_markers()

    def _reset_task_state(self) -> None:
        """Clear per-episode latches (grasp hysteresis, visited targets)."""

    def _pre_action(self, action: NDArray[np.float64], policy_step: bool = False) -> None:
        # Markers follow moving goals (the shared-autonomy wrapper also sets them after every
        # step; then they already show these goals and this costs nothing).
        if policy_step:
            self.refresh_goal_markers()
        super()._pre_action(action, policy_step)

    def _post_action(self, action: NDArray[np.float64]) -> tuple[float, bool, dict[str, Any]]:
        # mj_step leaves positions and contacts of the state before its last integration;
        # recompute them for the state now, which is what a restored state (set, then
        # forward) gives, so the phase, goals, reward and success agree with a restore.
        # Position stage only: it changes neither the state nor the next step.
        mujoco.mj_fwdPosition(self.sim.model._model, self.sim.data._data)
        self.forget_goals()  # the observables' sensors may have cached the earlier positions
        new_phase = self._phase_from_state()
        if new_phase != self._phase:
            logger.debug("%s: phase %s -> %s", type(self).__name__, self._phase, new_phase)
            self._phase = new_phase
            # A new phase brings a new goal set; the old belief does not describe it.
            self.make_goal_markers_uniform()
        reward, done, info = super()._post_action(action)
        info["task_phase"] = self._phase
        info["success"] = self.succeeded
        self._sample_observables()
        return reward, done, info

    def _sample_observables(self) -> None:
        """Sample every observable at the state the step ends in.

        robosuite samples an observable at the first physics substep of each of its sampling
        periods, so the observations ``step`` returns would show the state of one substep into
        the step (the end effector up to about 1 cm behind at full speed, the phase and goals
        of the step before): what a restored state gives (export, playback) and what
        robomimic's wrapper hands a policy at rollout would differ. The timers are left as
        they are (``timestep`` 0).
        """
        for observable in self._observables.values():
            observable.update(timestep=0.0, obs_cache=self._obs_cache, force=True)

    def _setup_observables(self) -> OrderedDict[str, Observable]:
        observables = super()._setup_observables()
        for name, observable in observables.items():
            # qacc follows from the controller's torques, which no saved state holds: a
            # restored state cannot give the accelerations the robot had (export, playback).
            if name.endswith("joint_acc"):
                observable.set_active(False)
        if not self.use_object_obs:
            return observables
        for observable in task_observables(self):
            observables[observable.name] = observable
        return observables

    def _observed_objects(self) -> dict[str, MujocoObject]:
        """The objects whose positions make up the ``object_pos`` observable, in order."""
        return {}

    @property
    def succeeded(self) -> bool:
        """Whether the task is done in the current state: what each step's ``info["success"]``
        reports, readable also after a state restore without a step (export, playback)."""
        return bool(self._check_success())

    @property
    def object_names(self) -> tuple[str, ...]:
        """Names of the objects in ``object_pos`` (3 values each, world frame, m)."""
        return tuple(self._observed_objects())

    @property
    def observed_body_ids(self) -> NDArray[np.intp]:
        """The body ids in ``sim.model`` of the objects in ``object_pos``, in the order of
        :attr:`object_names` (read-only; found anew each time the model is loaded)."""
        return self._observed_body_ids

    def reward(self, action: NDArray[np.float64] | None = None) -> float:
        """1.0 on success; with shaping, a staged reward below 1.0 before it.

        The staged reward is ``(k + 1 - tanh(10 d)) / (K + 1)``, with ``k`` the phase index,
        ``K`` the number of phases and ``d`` the end-effector's distance to the intended goal
        (m): it grows with every phase reached and as the gripper nears the intended goal.
        Both are multiplied by ``reward_scale`` when it is set.
        """
        if self._check_success():
            r = 1.0
        elif self.reward_shaping:
            d = float(np.linalg.norm(self.eef_pos() - self.goals().position(self.intended_goal)))
            r = (self.phase_index + 1.0 - np.tanh(10.0 * d)) / (len(self.PHASES) + 1.0)
        else:
            r = 0.0
        return r * (self.reward_scale if self.reward_scale is not None else 1.0)

    def get_ep_meta(self) -> dict[str, Any]:
        """robosuite's episode metadata plus the task's intent and base poses."""
        meta = super().get_ep_meta()
        meta["robosuite_sa"] = self._episode_meta()
        return meta

    # ----------------------------------------------------------------- helpers
    def _body_pos(self, obj: MujocoObject) -> NDArray[np.float64]:
        return np.array(self.sim.data.body_xpos[self.sim.model.body_name2id(obj.root_body)])

    def _body_mat(self, obj: MujocoObject) -> NDArray[np.float64]:
        bid = self.sim.model.body_name2id(obj.root_body)
        return np.array(self.sim.data.body_xmat[bid]).reshape(3, 3)

    def _set_free_pose(self, obj: MujocoObject, pos: ArrayLike, quat_wxyz: ArrayLike) -> None:
        self.sim.data.set_joint_qpos(
            obj.joints[0], np.concatenate([np.asarray(pos, float), np.asarray(quat_wxyz, float)])
        )
