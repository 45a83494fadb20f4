"""The stateful shared-autonomy loop: belief, robot action, blend and alpha, one step at a time."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..checks import check_array, check_belief
from ..errors import InvalidConfig, InvalidInput
from . import model
from .config import AssistConfig
from .goals import MAX_POSITION_M, GoalSet, check_position_range

__all__ = ["AssistStep", "SharedAutonomy"]


@dataclass(frozen=True)
class AssistStep:
    """What one step of :class:`SharedAutonomy` decided.

    Attributes:
        belief: ``(G,)`` posterior over the goals after this step's input.
        robot_action: ``(3,)`` the robot's translation command ``a_R`` (unit-action units).
        blended_action: ``(3,)`` ``a_B``, what should be sent to the controller.
        alpha: the arbitration weight used for this blend.
        goal_names: the goals ``belief`` refers to, in order.
        human_action: ``(3,)`` the operator's translation, clipped to [-1, 1] per component.
        waiting: the robot waits for the operator's first input of this phase
            (``AssistConfig.wait_for_input``): alpha is 0 and the robot adds nothing.
    """

    belief: NDArray[np.float64]
    robot_action: NDArray[np.float64]
    blended_action: NDArray[np.float64]
    alpha: float
    goal_names: tuple[str, ...]
    human_action: NDArray[np.float64] = field(default_factory=lambda: np.zeros(3))
    waiting: bool = False

    @property
    def most_likely_goal(self) -> str:
        """Name of the goal with the highest belief."""
        return self.goal_names[int(np.argmax(self.belief))]

    def belief_by_name(self) -> dict[str, float]:
        """The belief as ``{goal name: probability}``."""
        return {n: float(b) for n, b in zip(self.goal_names, self.belief, strict=True)}


class SharedAutonomy:
    """Infers the operator's goal and blends assistance into their commands (docs/design.md).

    Each :meth:`step` takes the end-effector position ``s`` and the operator's translation
    command ``a_H`` (robosuite's position action, nominally in [-1, 1] per axis), and:

    1. takes ``a_H`` into the unit ball for the inference (a full push is a unit vector) and
       forms ``u = k * a_H``;
    2. updates the belief from what the step tells (docs/design.md, "What a step tells the
       robot"). A push (``|a_H| >= input_threshold``) is read by the paper's cost with effort
       weight 1, plus in `aligned` the belief shown in each goal times the part of the push
       that another goal explains better (:func:`~robosuite_sa.assist.model.push_log_likelihood`):
       a push that a goal explains best never lowers it, a push toward another goal than the
       one the robot shows is a rebuttal of it, as strong between close goals as between far
       ones. Letting go (``|a_H|`` below the threshold) is read by the normaliser of the
       belief-weighted cost in `aligned` (it confirms the goal the robot shows) and changes
       nothing in the other modes, where the belief is not shown
       (:func:`~robosuite_sa.assist.model.release_log_likelihood`). ``normalizer="none"``
       makes letting go uninformative in `aligned` too; ``aligned_model="paper"`` reads every
       input by the paper's belief-weighted cost and per-goal normaliser literally;
    3. computes the robot action from the updated belief (limited by its norm to the full
       stick) and blends it with ``a_H`` by alpha;
    4. moves alpha by the schedule (and the confidence gate, if configured); a push against
       the robot (``cos(a_H, a_R) < yield_cos``) lowers it by ``step_yield`` toward 0 through
       any floor, so the robot yields and regains authority only as the operator lets go.
       With ``wait_for_input`` (the default), alpha is 0 in each phase until the operator's
       first input of at least ``input_threshold``: the robot never sets off on its own.

    The goals given to :meth:`reset` / :meth:`set_goals` are where the robot steers: with
    robosuite-sa's envs, the approach targets of ``env.assist_targets()``, not the items.

    In `teleop` mode the belief is still inferred (for metrics) but alpha is 0 and the
    blended action is the operator's own.

    Example:
        >>> sa = SharedAutonomy(AssistConfig.paper("aligned"))
        >>> sa.reset(GoalSet(["a", "b"], [[0.4, 0.1, 0.0], [0.4, -0.1, 0.0]]))
        >>> out = sa.step([0.0, 0.0, 0.0], [1.0, 0.25, 0.0])
        >>> out.goal_names
        ('a', 'b')
    """

    def __init__(self, config: AssistConfig | None = None) -> None:
        if config is not None and not isinstance(config, AssistConfig):
            raise InvalidConfig(
                f"`config` must be an AssistConfig (AssistConfig.paper(mode), or "
                f"AssistConfig.from_dict for a mapping) or None, got {type(config).__name__}"
            )
        self.config = config if config is not None else AssistConfig.paper()
        self._goals: GoalSet | None = None
        self._belief = np.ones(1)
        self._normalize = self.config.normalizer == "exact"
        self._aligned = self.config.effort_weighted_by_belief
        self._literal = self._aligned and self.config.aligned_model == "paper"
        self._away_only = self.config.aligned_model == "away"
        self._engaged = False  # the operator has given an input in this phase
        self._alpha = self._start_alpha()
        self._schedule_alpha = self.config.alpha_start

    def _start_alpha(self) -> float:
        if not self.config.assists or (self.config.wait_for_input and not self._engaged):
            return 0.0
        return self.config.alpha_start

    @property
    def waiting(self) -> bool:
        """True while the robot waits for the operator's first input of this phase
        (``AssistConfig.wait_for_input``; always False in `teleop`, which never assists)."""
        return self.config.assists and self.config.wait_for_input and not self._engaged

    @property
    def goals(self) -> GoalSet | None:
        """The goal set of the current phase (None before :meth:`reset`)."""
        return self._goals

    @property
    def belief(self) -> NDArray[np.float64]:
        """A copy of the current belief over :attr:`goals`."""
        return self._belief.copy()

    @property
    def alpha(self) -> float:
        """The arbitration weight the last step used (after a reset ``alpha_start``, or 0
        while the robot waits for the operator's first input)."""
        return self._alpha

    def reset(self, goals: GoalSet, prior: ArrayLike | None = None) -> None:
        """Start over with ``goals``: belief from ``prior`` (uniform if None), alpha from start.

        Raises:
            InvalidInput: if ``prior`` is not a finite, non-negative ``(G,)`` vector with a
                positive sum.
        """
        if not isinstance(goals, GoalSet):
            raise InvalidInput(f"`goals` must be a GoalSet, got {type(goals).__name__}")
        g = len(goals)
        if prior is None:
            belief = np.full(g, 1.0 / g)
        else:
            p = check_belief(prior, "prior", size=g, normalised=False, shape_note=f"for {g} goals")
            belief = p / p.sum()
        self._goals = goals
        self._belief = model.clip_belief(belief, self.config.max_belief)
        self._schedule_alpha = self.config.alpha_start
        self._engaged = False
        self._alpha = self._start_alpha()

    def set_goals(self, goals: GoalSet, prior: ArrayLike | None = None) -> bool:
        """Follow a goal set that may have changed: restart (as :meth:`reset`) only if it did.

        A phase change shows as new goal names, and restarts the belief from the prior and
        alpha from its start (the robot waits for the operator's first input again). Goals
        whose names are unchanged but whose positions moved (an item nudged, a carried item's
        base) keep the belief and alpha.

        Returns:
            True if the goal names changed and everything restarted.
        """
        if goals.same_names(self._goals):
            self._goals = goals
            return False
        self.reset(goals, prior)
        return True

    def step(self, eef_pos: ArrayLike, human_translation: ArrayLike) -> AssistStep:
        """Advance one control step.

        Args:
            eef_pos: ``(3,)`` end-effector position in metres (world frame).
            human_translation: ``(3,)`` the operator's translation action (clipped to [-1, 1]).

        Returns:
            The new belief, the robot and blended actions and the alpha used.

        Raises:
            RuntimeError: if :meth:`reset` was never called.
            InvalidInput: on a wrong shape, NaN or inf, or an ``eef_pos`` coordinate beyond
                :data:`~robosuite_sa.assist.goals.MAX_POSITION_M`; the state is then unchanged.
        """
        if self._goals is None:
            raise RuntimeError("SharedAutonomy.step() called before reset(goals)")
        cfg = self.config
        # Both inputs are checked before any state changes: a bad step raises and leaves
        # belief and alpha as they were, so the next valid step carries on.
        s = _checked_position(eef_pos)
        a_h, norm = _human_command(human_translation)
        pushed = norm >= cfg.input_threshold
        offsets = model.goal_offsets(s, self._goals.positions)
        self._belief = self._infer(offsets, a_h, norm, pushed)
        a_r = model.robot_action(
            offsets, self._belief, cfg.k, cfg.gain, cfg.target, cfg.robot_speed
        )
        self._engaged = self._engaged or pushed
        waiting = self.waiting
        if cfg.assists and not waiting:
            opposed = model.opposes(a_h, a_r, cfg.yield_cos, cfg.input_threshold)
            alpha = self._next_alpha(min(norm, 1.0), opposed)
            a_b = model.blend(a_h, a_r, alpha)
        else:
            alpha, a_b = 0.0, a_h.copy()
        self._alpha = alpha
        return AssistStep(
            belief=self._belief,  # update_belief returns a fresh array every step
            robot_action=a_r,
            blended_action=a_b,
            alpha=alpha,
            goal_names=self._goals.names,
            human_action=a_h,
            waiting=waiting,
        )

    def _infer(
        self, offsets: model.GoalOffsets, a_h: NDArray[np.float64], norm: float, pushed: bool
    ) -> NDArray[np.float64]:
        """The belief after the operator's command ``a_h`` (of norm ``norm``), step 2 above.

        ``a_H`` is taken into the unit ball (a full push is a unit vector), ``u = k * a_H``.
        Letting go (``pushed`` False) is read as a zero input.
        """
        cfg = self.config
        belief = self._belief
        if self._literal:
            u = (a_h / norm if norm > 1.0 else a_h) * cfg.k if pushed else np.zeros(3)
            log_lik = model.log_likelihood(
                offsets, u, belief, cfg.beta, cfg.k, normalize=self._normalize
            )
        elif not pushed:
            if not (self._aligned and self._normalize):
                return belief.copy()  # letting go says nothing where it is not read
            log_lik = model.release_log_likelihood(belief, cfg.beta, cfg.k)
        else:
            u = (a_h / norm if norm > 1.0 else a_h) * cfg.k
            rebut = cfg.rebuttal_gain * belief if self._aligned else 0.0
            log_lik = model.push_log_likelihood(
                offsets, u, rebut, cfg.beta, away_only=self._away_only
            )
        return model.update_belief(belief, log_lik, cfg.max_belief)

    def _next_alpha(self, human_norm: float, opposed: bool) -> float:
        """Move the schedule, unless the confidence gate holds it; the gate caps alpha.

        While the gate is closed (the top two goals closer than ``confidence_margin``) the
        schedule holds and alpha is ``min(alpha_unconfident, schedule)``. A push against the
        robot lowers the schedule by ``step_yield`` toward 0 in any case, through the floor
        and through the gate, so that the robot yields within ``ceil(alpha / step_yield)``
        steps and regains authority only as the operator lets go.
        """
        cfg = self.config
        gated = (
            cfg.confidence_margin is not None
            and cfg.alpha_unconfident is not None
            and _top_margin(self._belief) < cfg.confidence_margin
        )
        if opposed or not gated:  # a closed gate holds the schedule, unless the robot yields
            self._schedule_alpha = model.update_alpha(
                self._schedule_alpha,
                human_norm,
                input_threshold=cfg.input_threshold,
                step_up=cfg.step_up,
                step_down=cfg.step_down,
                alpha_min=cfg.alpha_min,
                alpha_max=cfg.alpha_max,
                opposed=opposed,
                step_yield=cfg.step_yield,
            )
        if gated:
            return min(float(cfg.alpha_unconfident), self._schedule_alpha)  # type: ignore[arg-type]
        return self._schedule_alpha


def _checked_position(eef_pos: ArrayLike) -> NDArray[np.float64]:
    """``eef_pos`` as a finite ``(3,)`` vector within :data:`MAX_POSITION_M` of the origin."""
    s = check_array(eef_pos, "eef_pos", shape=(3,))
    if max(map(abs, s.tolist())) > MAX_POSITION_M:
        check_position_range(s, "eef_pos")
    return s


def _human_command(human_translation: ArrayLike) -> tuple[NDArray[np.float64], float]:
    """The operator's translation clipped to [-1, 1] per component, and its norm."""
    # Three entries: plain floats are cheaper than numpy calls here.
    hx, hy, hz = (
        min(max(x, -1.0), 1.0)
        for x in check_array(human_translation, "human_translation", shape=(3,)).tolist()
    )
    return np.array((hx, hy, hz)), math.sqrt(hx * hx + hy * hy + hz * hz)


def _top_margin(belief: NDArray[np.float64]) -> float:
    """Top belief minus the second (the top belief itself for a single goal)."""
    if belief.shape[0] == 1:
        return float(belief[0])
    two = np.partition(belief, -2)[-2:]
    return float(two[1] - two[0])
