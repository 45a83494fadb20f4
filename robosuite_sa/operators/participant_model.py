"""The simulated operator's parameters, their distributions, and its pure building blocks.

A simulated participant is one :class:`OperatorParams`, drawn by
:meth:`ParticipantDistribution.sample` from an explicit :class:`numpy.random.Generator`. The
functions here are the parts of the model that need no simulator: noisy-rational aiming
(:func:`sample_direction`), the thumb on a gamepad stick (:func:`thumb_to_stick`; the pad's
gate and deadzone are the pad's own, :mod:`robosuite_sa.devices.sticks`), and the
decision rules of the paper's first study (:func:`interface_decision`,
:func:`motion_decision`). :class:`~robosuite_sa.operators.simulated.SimulatedOperator` puts
them together around a robosuite env.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from robosuite_sa.checks import check_number
from robosuite_sa.devices.sticks import PANDA_SPEED
from robosuite_sa.errors import InvalidConfig

__all__ = [
    "DECISIONS",
    "MIN_ROBOT_SPEED",
    "Decision",
    "OperatorParams",
    "ParticipantDistribution",
    "interface_decision",
    "motion_decision",
    "sample_direction",
    "stable_slow_radius",
    "stalled",
    "thumb_to_stick",
]

Decision = Literal["steer", "release", "intervene", "take_over"]
DECISIONS: tuple[str, ...] = ("steer", "release", "intervene", "take_over")
"""What the operator does with the stick this step (see :func:`interface_decision`)."""

FloatArray = NDArray[np.float64]

#: m/s: an arm slower than this is going nowhere an operator could judge; it is read neither
#: as the robot's intent (:func:`motion_decision`) nor as progress (:func:`stalled`).
MIN_ROBOT_SPEED = 0.02


@dataclass(frozen=True, kw_only=True)
class OperatorParams:
    """One simulated participant: how they aim, how fast they react, when they let go.

    Every field is checked in ``__post_init__``; a bad value raises
    :class:`~robosuite_sa.errors.InvalidConfig` naming its range.
    """

    rationality: float = 20.0
    """kappa, concentration of the Boltzmann distribution over stick directions (1/rad^2
    scale: the RMS aiming error is about sqrt(2 / kappa) rad); [0.5, 1000]."""
    reaction_delay_s: float = 0.25
    """Seconds between the world changing and the operator acting on it; [0, 1]."""
    effort: float = 0.75
    """Stick deflection used to travel (fraction of full deflection); [0.2, 1]."""
    slow_radius: float = 0.09
    """m from a waypoint within which the push shrinks in proportion to the distance; the
    operator's own position gain is k / slow_radius per step; [0.03, 0.3]."""
    deadzone_compensation: float = 0.8
    """Fraction of the pad's deadzone the thumb adds to any intended push (people learn to
    push past it); [0, 1]."""
    smoothing_s: float = 0.1
    """Time constant of the thumb (first-order lag on the stick); [0, 1] s."""
    release_threshold: float = 0.6
    """Interface shown: let go while the displayed top goal is one's own with at least this
    belief; [0, 1]."""
    intervene_margin: float = 0.05
    """Interface shown: a wrong goal leading one's own by at least this counts as "the robot
    is wrong"; [0, 1]."""
    intervene_gain: float = 1.6
    """Interface shown and the robot wrong: the push is multiplied by this (then saturates);
    [1, 5]."""
    take_over_distance: float = 0.06
    """m from the intended goal within which the operator steers the precise part (grasp,
    put down) themself, whatever the robot shows; [0, 0.5]."""
    motion_trust: float = 0.9
    """No interface: let go while the robot's observed motion points at one's own goal with
    at least this cosine; [-1, 1]."""
    motion_margin: float = 0.08
    """No interface: and leads every other goal's cosine by at least this (close goals are
    hard to tell apart by motion); [0, 2]."""
    motion_window_s: float = 0.3
    """Seconds of motion the operator averages to judge where the robot goes; [0.05, 2]."""
    motion_attribution: float = 0.8
    """No interface: share of its own push the operator subtracts from the arm's motion before
    reading the rest as the robot's intent (1: knows its own contribution exactly; 0: takes
    all motion, its own included, for the robot's); [0, 1]."""
    fine_effort: float = 0.5
    """The share of ``effort`` pushed in the careful steps of a plan (coming down onto an item,
    lowering it); 1: as hard as travelling, the paper's participants' full pushes; [0.1, 1]."""
    pause_rate: float = 0.0
    """Assisted: how often (per second) the operator lets go where its rules would push, to
    watch what the robot does; 0: never (the default population); [0, 5]."""
    pause_s: float = 1.0
    """The mean length of such a pause (exponentially distributed), seconds; [0.05, 10]."""

    def __post_init__(self) -> None:
        check_number("rationality", self.rationality, 0.5, 1000.0)
        check_number("reaction_delay_s", self.reaction_delay_s, 0.0, 1.0)
        check_number("effort", self.effort, 0.2, 1.0)
        check_number("slow_radius", self.slow_radius, 0.03, 0.3)
        check_number("deadzone_compensation", self.deadzone_compensation, 0.0, 1.0)
        check_number("smoothing_s", self.smoothing_s, 0.0, 1.0)
        check_number("release_threshold", self.release_threshold, 0.0, 1.0)
        check_number("intervene_margin", self.intervene_margin, 0.0, 1.0)
        check_number("intervene_gain", self.intervene_gain, 1.0, 5.0)
        check_number("take_over_distance", self.take_over_distance, 0.0, 0.5)
        check_number("motion_trust", self.motion_trust, -1.0, 1.0)
        check_number("motion_margin", self.motion_margin, 0.0, 2.0)
        check_number("motion_window_s", self.motion_window_s, 0.05, 2.0)
        check_number("motion_attribution", self.motion_attribution, 0.0, 1.0)
        check_number("fine_effort", self.fine_effort, 0.1, 1.0)
        check_number("pause_rate", self.pause_rate, 0.0, 5.0)
        check_number("pause_s", self.pause_s, 0.05, 10.0)

    def to_dict(self) -> dict[str, float]:
        """Every field as a plain dict (JSON-serialisable)."""
        return asdict(self)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> OperatorParams:
        """Inverse of :meth:`to_dict`; unknown keys raise InvalidConfig naming them."""
        names = {f.name for f in fields(cls)}
        extra = sorted(set(data) - names)
        if extra:
            raise InvalidConfig(f"unknown OperatorParams field(s): {', '.join(extra)}")
        return cls(**data)

    def replace(self, **changes: Any) -> OperatorParams:
        """A copy with ``changes`` applied (and validated)."""
        return OperatorParams.from_dict({**self.to_dict(), **changes})


#: The uniform draws of :class:`ParticipantDistribution`, in the order they are drawn (the
#: order fixes what a seed gives).
_UNIFORM_DRAWS: dict[str, tuple[float, float]] = {
    "reaction_delay_s": (0.15, 0.35),
    "effort": (0.55, 0.95),
    "slow_radius": (0.07, 0.12),
    "deadzone_compensation": (0.6, 1.0),
    "smoothing_s": (0.05, 0.15),
    "release_threshold": (0.45, 0.80),
    "intervene_margin": (0.02, 0.10),
    "intervene_gain": (1.3, 2.0),
    "take_over_distance": (0.04, 0.08),
    "motion_trust": (0.88, 0.97),
    "motion_margin": (0.05, 0.15),
    "motion_window_s": (0.2, 0.5),
    "motion_attribution": (0.6, 1.0),
}


@dataclass(frozen=True, kw_only=True)
class ParticipantDistribution:
    """Where simulated participants' parameters come from; every draw is documented here.

    ``U(a, b)`` is uniform, ``logN(m, s)`` draws ``exp(N(log m, s))`` (median ``m``),
    clipped to the field's range.

    ============================ ========================== ===================================
    field                        distribution               why
    ============================ ========================== ===================================
    rationality                  logN(20, 0.4), [4, 100]    RMS aiming error ~ 10-35 degrees
    reaction_delay_s             U(0.15, 0.35)              human simple reaction times
    effort                       U(0.55, 0.95)              people rarely push a stick fully
    slow_radius                  U(0.07, 0.12), at least    stable under one's own delay and
                                 stable_slow_radius()       thumb lag (20 degrees of margin)
    deadzone_compensation        U(0.6, 1.0)                practice time with the pad
    smoothing_s                  U(0.05, 0.15)              thumb bandwidth ~ 1-3 Hz
    release_threshold            U(0.45, 0.80)              "confident enough" differs by user
    intervene_margin             U(0.02, 0.10)              how soon a wrong lead is noticed
    intervene_gain               U(1.3, 2.0)                "stronger input" when wrong
    take_over_distance           U(0.04, 0.08)              the last few cm are done by hand
    motion_trust                 U(0.88, 0.97)              strict: motion is an indirect cue
    motion_margin                U(0.05, 0.15)              close goals look alike in motion
    motion_window_s              U(0.2, 0.5)                how long one watches the arm
    motion_attribution           U(0.6, 1.0)                one knows what one pushed
    ============================ ========================== ===================================

    ``fixed`` pins fields to one value for every participant (the sensitivity sweep).
    ``ranges`` replaces a field's draw by ``U(low, high)`` (a population fitted to people,
    :mod:`robosuite_sa.operators.populations`); a field without a draw above (``fine_effort``)
    is drawn after all the others, so that the draws above keep what a seed gives them; a field
    neither drawn nor in ``ranges`` keeps its :class:`OperatorParams` default.
    """

    fixed: tuple[tuple[str, float], ...] = ()
    ranges: tuple[tuple[str, float, float], ...] = ()

    def __post_init__(self) -> None:
        names = {f.name for f in fields(OperatorParams)}
        for name in [n for n, _ in self.fixed] + [r[0] for r in self.ranges]:
            if name not in names:
                raise InvalidConfig(
                    f"unknown OperatorParams field {name!r}; allowed: {', '.join(sorted(names))}"
                )
        for name, lo, hi in self.ranges:
            if not (math.isfinite(lo) and math.isfinite(hi) and lo <= hi):
                raise InvalidConfig(
                    f"the range of {name!r} must be two finite numbers, low <= high; got "
                    f"[{lo}, {hi}]"
                )
            for end in (lo, hi):  # both ends must be values the field takes
                OperatorParams().replace(**{name: float(end)})
        _refuse_twice("ranges", [r[0] for r in self.ranges])

    @classmethod
    def with_fixed(cls, **values: float) -> ParticipantDistribution:
        """The default distribution with ``values`` pinned for everyone."""
        return cls(fixed=tuple(sorted(values.items())))

    def sample(self, rng: np.random.Generator, *, arm_speed: float = PANDA_SPEED) -> OperatorParams:
        """Draw one participant. Draws happen in a fixed order, so a seed fixes them all.

        ``arm_speed`` (m/s per unit of stick) is the arm the participant will steer, for the
        stability floor of ``slow_radius`` (a slower arm lets a person keep a higher gain)."""
        ranges = {name: (lo, hi) for name, lo, hi in self.ranges}
        if "rationality" in ranges:
            kappa = float(rng.uniform(*ranges["rationality"]))
        else:
            kappa = float(np.clip(math.exp(rng.normal(math.log(20.0), 0.4)), 4.0, 100.0))
        drawn: dict[str, float] = {"rationality": kappa}
        for name, (lo, hi) in _UNIFORM_DRAWS.items():
            lo, hi = ranges.get(name, (lo, hi))
            drawn[name] = float(rng.uniform(lo, hi))
        for name, (lo, hi) in ranges.items():  # fields the default does not draw, after all
            if name not in drawn:
                drawn[name] = float(rng.uniform(lo, hi))
        drawn.update(dict(self.fixed))
        if "slow_radius" not in dict(self.fixed):
            # People with a long reaction delay and a slow thumb steer more gently: no one
            # keeps a gain that makes them oscillate about a waypoint under plain teleop.
            stable = stable_slow_radius(
                drawn["reaction_delay_s"], drawn["smoothing_s"], speed=arm_speed
            )
            drawn["slow_radius"] = float(min(max(drawn["slow_radius"], stable), 0.3))
        return OperatorParams(**drawn)


def _refuse_twice(field_name: str, names: list[str]) -> None:
    twice = sorted({n for n in names if names.count(n) > 1})
    if twice:
        raise InvalidConfig(f"`{field_name}` gives {', '.join(twice)} more than once")


#: Phase margin (rad) the operator's position loop keeps under its delay and thumb lag.
STABILITY_MARGIN = math.radians(20.0)


def stable_slow_radius(
    delay_s: float,
    smoothing_s: float,
    margin: float = STABILITY_MARGIN,
    *,
    speed: float = PANDA_SPEED,
) -> float:
    """The smallest ``slow_radius`` (m) whose position loop keeps ``margin`` of phase.

    Pushing ``(waypoint - s) / slow_radius`` moves the arm at ``v = speed`` (``PANDA_SPEED``,
    0.256 m/s, by default) per unit of stick: an integrator with gain ``omega = v /
    slow_radius`` (1/s), seen through the
    reaction delay ``tau_d`` and the thumb's first-order lag ``tau_s``. Its phase at the
    crossover ``omega`` is ``-pi/2 - omega tau_d - atan(omega tau_s)``; keeping ``margin`` from
    ``-pi`` needs ``omega tau_d + atan(omega tau_s) <= pi/2 - margin``, solved for the largest
    ``omega`` by bisection. (A participant with 0.35 s of delay, a 0.15 s thumb and a 7 cm
    radius oscillated about the hover point for a whole teleop episode.)
    """
    budget = math.pi / 2.0 - margin
    lo, hi = 0.0, 1e3
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if mid * delay_s + math.atan(mid * smoothing_s) <= budget:
            lo = mid
        else:
            hi = mid
    return speed / max(lo, 1e-9)


# ------------------------------------------------------------------------------ aiming


def sample_direction(mean: ArrayLike, kappa: float, rng: np.random.Generator) -> FloatArray:
    """A unit direction from the Boltzmann (von Mises-Fisher) distribution around ``mean``.

    The operator's cost of pushing at unit speed in direction ``x`` toward a goal in direction
    ``mu`` is, to first order, the paper's ``Q = d(s + u, theta) - d(s, theta) + |u| =
    |u| (1 - cos angle(x, mu))``; the Boltzmann policy ``p(x) ~ exp(-beta Q)`` over directions
    is then ``p(x) ~ exp(kappa mu . x)`` with ``kappa = beta |u|`` (here a parameter of its
    own, the rationality). On the sphere in 3-D the cosine ``w = mu . x`` has the closed-form
    inverse CDF ``w = 1 + log(xi + (1 - xi) e^{-2 kappa}) / kappa`` (``xi ~ U(0, 1)``), and
    the rest of ``x`` is uniform on the circle orthogonal to ``mu``.

    Args:
        mean: ``(3,)`` the direction the operator means (need not be unit; zero: uniform).
        kappa: concentration, > 0.
        rng: the participant's generator.

    Returns:
        ``(3,)`` unit vector.
    """
    mu = np.asarray(mean, dtype=np.float64)
    norm = float(np.linalg.norm(mu))
    if norm < 1e-12:
        v = rng.normal(size=3)
        return v / np.linalg.norm(v)
    mu = mu / norm
    xi = float(rng.uniform())
    w = 1.0 + math.log(xi + (1.0 - xi) * math.exp(-2.0 * kappa)) / kappa
    w = min(max(w, -1.0), 1.0)
    # a random unit vector orthogonal to mu
    v = rng.normal(size=3)
    v -= (v @ mu) * mu
    vn = float(np.linalg.norm(v))
    if vn < 1e-12:
        return mu
    return w * mu + math.sqrt(max(0.0, 1.0 - w * w)) * (v / vn)


def thumb_to_stick(intended: ArrayLike, deadzone: float, compensation: float) -> FloatArray:
    """Raw stick deflection for an intended (post-deadzone) command.

    People learn to push past a pad's deadzone: the thumb adds ``compensation * deadzone`` to
    the magnitude of any push it means, ``r = m + c * dz`` (``m = |intended|``, 0 stays 0).
    With ``c < 1`` the smallest intended pushes still land inside the deadzone and read zero.
    """
    x = np.asarray(intended, dtype=np.float64)
    m = float(np.linalg.norm(x))
    if m < 1e-9:
        return np.zeros_like(x)
    return x * ((m + compensation * deadzone) / m)


# ------------------------------------------------------------------------------ decisions


def interface_decision(
    goal_names: tuple[str, ...],
    belief: ArrayLike,
    own_goal: str,
    params: OperatorParams,
) -> Decision:
    """What the first study found people do when the interface shows the belief.

    - ``release`` (let go) while the displayed most likely goal is the operator's own and its
      belief is at least ``release_threshold``;
    - ``intervene`` (push harder, by ``intervene_gain``) while another goal leads the
      operator's own by at least ``intervene_margin``;
    - ``steer`` otherwise (the robot is unsure, or right but not confident enough).
    """
    b = np.asarray(belief, dtype=np.float64)
    if own_goal not in goal_names or b.size == 0:
        return "steer"
    own = goal_names.index(own_goal)
    top = int(np.argmax(b))
    if top == own and b[own] >= params.release_threshold:
        return "release"
    if b[top] - b[own] >= params.intervene_margin:
        return "intervene"
    return "steer"


def motion_decision(
    velocity: ArrayLike,
    eef: ArrayLike,
    goal_positions: ArrayLike,
    own_index: int,
    params: OperatorParams,
    *,
    min_speed: float = MIN_ROBOT_SPEED,
) -> Decision:
    """Without the interface: judge the robot's intent from its motion alone.

    The operator watches the end effector's velocity over ``motion_window_s`` and takes away
    what its own pushes explain (``v = v_observed - v_per_unit * mean(own stick)``): ``v`` is
    the robot's share of the motion (all of it while released). With the cosine
    ``c_i = v . (theta_i - s) / (|v| |theta_i - s|)`` to every goal it can see, it lets go
    (``release``) only while the motion clearly heads for
    its own goal: ``c_own >= motion_trust`` and ``c_own - max_{i != own} c_i >=
    motion_margin``, at a speed of at least ``min_speed`` m/s. Otherwise it ``steer``s: it
    has no evidence that a wrong guess is being made, so it never pushes harder.
    """
    v = np.asarray(velocity, dtype=np.float64)
    speed = float(np.linalg.norm(v))
    if speed < min_speed:
        return "steer"
    to_goals = np.asarray(goal_positions, dtype=np.float64) - np.asarray(eef, dtype=np.float64)
    dist = np.linalg.norm(to_goals, axis=1)
    cos = (to_goals @ v) / (np.maximum(dist, 1e-9) * speed)
    own = float(cos[own_index])
    others = np.delete(cos, own_index)
    lead = own - float(others.max()) if others.size else 2.0
    if own >= params.motion_trust and lead >= params.motion_margin:
        return "release"
    return "steer"


def stalled(
    velocity: ArrayLike, eef: ArrayLike, goal: ArrayLike, *, min_speed: float = MIN_ROBOT_SPEED
) -> bool:
    """Whether the arm makes no headway toward ``goal``: its velocity's component toward it
    is below ``min_speed`` (m/s).

    People let go while the robot does the work; an arm that has come to a stop short of
    their goal, whatever the display says, gets a push. With the interface shown the operator
    lets go only while the arm is not stalled (the display alone never keeps them waiting on
    a robot that stands still).
    """
    to_goal = np.asarray(goal, dtype=np.float64) - np.asarray(eef, dtype=np.float64)
    dist = float(np.linalg.norm(to_goal))
    if dist < 1e-9:
        return False
    return float(np.asarray(velocity, dtype=np.float64) @ to_goal) / dist < min_speed
