"""Configuration of the shared-autonomy core, with the paper's and the reference code's presets."""

from __future__ import annotations

from dataclasses import asdict, dataclass, replace
from typing import Any, Literal

from ..checks import check_choice, check_number, is_number
from ..errors import InvalidConfig, unknown_name

__all__ = [
    "ALIGNED_MODELS",
    "INTERFACE_MODES",
    "MODES",
    "NORMALIZERS",
    "TARGETS",
    "AssistConfig",
    "Mode",
    "Normalizer",
    "Target",
]

Mode = Literal["teleop", "learning", "communication", "aligned"]
Normalizer = Literal["exact", "none"]
Target = Literal["expected", "argmax"]
AlignedModel = Literal["release", "away", "paper"]

MODES: tuple[str, ...] = ("teleop", "learning", "communication", "aligned")
"""The paper's conditions plus plain teleoperation (docs/design.md, Modes)."""
INTERFACE_MODES: frozenset[str] = frozenset({"communication", "aligned"})
"""The modes in which the operator sees the belief (overlay and in-scene markers)."""
NORMALIZERS: tuple[str, ...] = ("exact", "none")
TARGETS: tuple[str, ...] = ("expected", "argmax")
ALIGNED_MODELS: tuple[str, ...] = ("release", "away", "paper")
PRESETS: tuple[str, ...] = ("paper", "reference")

#: Metres per unit of OSC_POSE position action per control step, measured on robosuite 1.5.2's
#: default Panda OSC_POSE controller at 20 Hz (steady end-effector speed 0.256 m/s per unit
#: action; `python benchmarks/bench_robots.py --k` re-measures it for any robot).
PANDA_K_20HZ = 0.0128
_NUMBER_FIELDS = (
    "beta",
    "k",
    "max_belief",
    "gain",
    "alpha_min",
    "alpha_max",
    "alpha_start",
    "step_up",
    "step_down",
    "input_threshold",
    "confidence_margin",
    "alpha_unconfident",
    "robot_speed",
    "rebuttal_gain",
)


def _as_floats(config: Any, names: tuple[str, ...]) -> None:
    """Store numpy scalars (np.int64(60)) as plain floats: the config stays JSON-able."""
    for name in names:
        value = getattr(config, name)
        if value is not None and is_number(value):
            object.__setattr__(config, name, float(value))


@dataclass(frozen=True, kw_only=True)
class AssistConfig:
    """Everything that parameterises goal inference, assistance and arbitration.

    Use the presets :meth:`paper` and :meth:`reference` rather than building one by hand; change
    a field with :meth:`replace`. Every field is checked in ``__post_init__`` and a bad value
    raises :class:`~robosuite_sa.errors.InvalidConfig` naming the allowed range.
    """

    mode: Mode = "aligned"
    """`teleop` (no assistance), `learning`, `communication` or `aligned` (docs/design.md,
    Modes)."""
    beta: float = 60.0
    """Boltzmann rationality, in 1/m (it multiplies a cost in metres); range (0, 1e6]."""
    k: float = PANDA_K_20HZ
    """Metres of end-effector displacement per unit action per control step; range (0, 1]."""
    normalizer: Normalizer = "exact"
    """`exact`: the Boltzmann normaliser over the ball of actions, which makes letting go
    evidence where the effort weight is the belief (`aligned`); `none`: the paper-literal
    proportionality, under which letting go tells nothing in any mode."""
    aligned_model: AlignedModel = "release"
    """`aligned` only (docs/design.md). `release`: the belief-weighted effort is read where it
    says something: letting go confirms the goal the robot shows (the normaliser of the
    belief-weighted cost), and a push counts against a goal for its part that another goal
    explains better, measured against how far apart the two goals are and weighted by the
    belief shown in it (a rebuttal: pushing at the fork while the spoon is shown); the goal
    that explains a push best never loses by it and a steady push toward another goal always
    wins (no lock-in). `away`: the same, but a push counts against a goal only for its part
    that points away from it (the reading before issue 33: between goals less than 90 degrees
    apart a push straight at one never rebuts the other). `paper`: the paper's
    cost ``b |u|`` with its per-goal normaliser for every input, taken literally (a push
    toward the leader then counts against it, and a weak push toward another goal can count
    for a 0.99 leader, which then never loses)."""
    rebuttal_gain: float = 1.0
    """`aligned` only: the rebuttal's weight is this times the belief shown in a goal
    (docs/design.md); 1 charges the belief-weighted effort of the paper's cost on the part of a
    push another goal explains better, 0 reads pushes as learning does; [0, 100]."""
    max_belief: float = 0.99
    """Upper clip on any one goal's belief, so that the belief can always recover; (0.5, 1]."""
    target: Target = "expected"
    """`expected`: belief-weighted robot action (paper); `argmax`: most likely goal (ref. code)."""
    gain: float = 0.5
    """Robot action gain on (goal - s) / k, before clipping to the action limits; (0, 10]."""
    robot_speed: float = 1.0
    """The robot's top speed in units of the operator's full push: the norm its action is
    scaled down to; (0, 10]. 1: never faster than the operator's full stick (the presets). The
    paper's real robot reached 3.4 times its participants' full push (docs/people.md); above
    1 it needs an arm driven below its own top speed
    (:class:`~robosuite_sa.wrappers.SharedAutonomyWrapper`'s ``arm_scale``)."""
    alpha_min: float = 0.25
    """Lowest arbitration weight, reached while the operator keeps giving input; [0, 1]."""
    alpha_max: float = 1.0
    """Highest arbitration weight, reached while the operator lets go; [alpha_min, 1]."""
    alpha_start: float = 0.25
    """Arbitration weight after a reset; [alpha_min, alpha_max]."""
    step_up: float = 0.05
    """Alpha increment per step while the operator gives no input; [0, 1]."""
    step_down: float = 0.1
    """Alpha decrement per step while the operator gives input; [0, 1]."""
    input_threshold: float = 0.05
    """Operator translation norms below this count as "no input"; [0, 1)."""
    step_yield: float = 0.4
    """Alpha decrement per step while the operator pushes against the robot (cosine between
    their command and the robot's below ``yield_cos``), down to 0 whatever ``alpha_min``;
    (0, 1]."""
    yield_cos: float = 0.0
    """A push whose cosine with the robot's command is below this opposes it; [-1, 1]."""
    wait_for_input: bool = True
    """No assistance before intent: in each task phase alpha stays 0 (the robot adds nothing)
    until the operator's first input of at least ``input_threshold``; the arbitration then runs
    as usual. False: the paper's literal rule, alpha rising from the first step while the stick
    is still (the arm then sets off before anyone touched the stick)."""
    confidence_margin: float | None = None
    """Alpha moves only while top belief - second belief >= this; None disables; [0, 1]."""
    alpha_unconfident: float | None = None
    """Alpha applied while the confidence gate is closed; required with the margin; [0, 1]."""

    def __post_init__(self) -> None:
        check_choice("mode", self.mode, MODES)  # a list or None: the same clear error
        check_choice("normalizer", self.normalizer, NORMALIZERS)
        check_choice("target", self.target, TARGETS)
        check_choice("aligned_model", self.aligned_model, ALIGNED_MODELS)
        check_number("beta", self.beta, 0.0, 1e6, lo_open=True)
        check_number("k", self.k, 0.0, 1.0, lo_open=True)
        check_number("max_belief", self.max_belief, 0.5, 1.0, lo_open=True)
        check_number("gain", self.gain, 0.0, 10.0, lo_open=True)
        check_number("robot_speed", self.robot_speed, 0.0, 10.0, lo_open=True)
        check_number("rebuttal_gain", self.rebuttal_gain, 0.0, 100.0)
        check_number("alpha_min", self.alpha_min, 0.0, 1.0)
        check_number("alpha_max", self.alpha_max, self.alpha_min, 1.0)
        check_number("alpha_start", self.alpha_start, self.alpha_min, self.alpha_max)
        check_number("step_up", self.step_up, 0.0, 1.0)
        check_number("step_down", self.step_down, 0.0, 1.0)
        check_number("input_threshold", self.input_threshold, 0.0, 1.0)
        check_number("step_yield", self.step_yield, 0.0, 1.0, lo_open=True)
        check_number("yield_cos", self.yield_cos, -1.0, 1.0)
        if not isinstance(self.wait_for_input, bool):
            raise InvalidConfig(
                f"`wait_for_input` must be True or False, got {self.wait_for_input!r}"
            )
        if self.input_threshold >= 1.0:
            raise InvalidConfig("`input_threshold` must be in the range [0, 1), got 1.0")
        if (self.confidence_margin is None) != (self.alpha_unconfident is None):
            raise InvalidConfig(
                "`confidence_margin` and `alpha_unconfident` go together: set both or neither"
            )
        if self.confidence_margin is not None and self.alpha_unconfident is not None:
            check_number("confidence_margin", self.confidence_margin, 0.0, 1.0)
            check_number("alpha_unconfident", self.alpha_unconfident, 0.0, 1.0)
        _as_floats(self, _NUMBER_FIELDS)

    @property
    def assists(self) -> bool:
        """False in `teleop`: the blended action is then the operator's own."""
        return self.mode != "teleop"

    @property
    def shows_belief(self) -> bool:
        """True in the modes whose interface communicates the belief to the operator."""
        return self.mode in INTERFACE_MODES

    @property
    def effort_weighted_by_belief(self) -> bool:
        """True in `aligned`: the effort term of Q is weighted by the belief, w_i = b(theta_i)."""
        return self.mode == "aligned"

    def replace(self, **changes: Any) -> AssistConfig:
        """A copy with ``changes`` applied (and validated)."""
        return replace(self, **changes)

    def to_dict(self) -> dict[str, Any]:
        """Plain dict of every field (JSON-serialisable)."""
        return asdict(self)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> AssistConfig:
        """Inverse of :meth:`to_dict`; unknown keys raise InvalidConfig naming them."""
        if not isinstance(data, dict):
            raise InvalidConfig(f"an AssistConfig must be a mapping of fields, got {data!r}")
        fields = set(cls.__dataclass_fields__)
        if not all(isinstance(k, str) for k in data):
            raise InvalidConfig(f"AssistConfig field names must be strings, got {list(data)}")
        extra = sorted(set(data) - fields)
        if extra:
            raise InvalidConfig(
                f"unknown AssistConfig field(s): {', '.join(extra)}; "
                f"allowed: {', '.join(sorted(fields))}"
            )
        return cls(**data)

    @classmethod
    def paper(cls, mode: str = "aligned", **overrides: Any) -> AssistConfig:
        """The paper's equations, with defaults calibrated on robosuite's Panda at 20 Hz.

        - ``normalizer="exact"``, ``aligned_model="release"`` and ``target="expected"``: the
          paper's Boltzmann likelihood, read as docs/design.md derives it (letting go by the
          normaliser of the belief-weighted cost, a push by the cost with the rebuttal), and
          its belief-weighted robot action.
        - ``k = 0.0128`` m: measured (0.256 m/s per unit action at 20 Hz, Panda OSC_POSE).
        - ``beta = 60`` /m: with ``k = 0.0128`` one full push costs ``beta * k = 0.77`` nats at
          most, so no single step decides; a steady full push toward one of two goals 0.20 m
          apart and 0.41 m away reaches ``b >= 0.9`` in 15 steps (0.75 s, the arm following
          the blend) in every assisted mode, well inside the 40 of the core's test, while a
          few steps of noisy aiming move the belief little.
        - ``max_belief = 0.99``: Javdani et al.'s clip, which the paper builds on.
        - ``gain = 0.5``: the robot covers half the remaining distance per step before the
          action limit clips it, so it brakes smoothly on the goal instead of overshooting.
        - alpha in [0.25, 1.0] from 0.25, +0.05 / -0.10 per step: letting go hands full
          control to the robot in 0.75 s; pushing takes it back within 0.4 s.
        - ``input_threshold = 0.05``: above the stick's resting noise after the pad's deadzone.
        - ``wait_for_input = True``: no assistance in a phase before the operator's first input
          (``False`` is the paper's literal rule, under which the arm drives off on its own).
        """
        return cls(mode=mode, **overrides)  # type: ignore[arg-type]

    @classmethod
    def reference(cls, mode: str = "aligned", **overrides: Any) -> AssistConfig:
        """The constants of the paper's reference code.

        Belief clip 0.95; a confidence gate that moves alpha only while the top belief exceeds
        the second by 0.15, holding it at 0.25 otherwise; alpha starting at 0.4 within
        [0.3, 1.0] with steps +0.03 / -0.04; the robot heads for the most likely goal.
        """
        base: dict[str, Any] = {
            "mode": mode,
            "max_belief": 0.95,
            "target": "argmax",
            "alpha_min": 0.3,
            "alpha_max": 1.0,
            "alpha_start": 0.4,
            "step_up": 0.03,
            "step_down": 0.04,
            "confidence_margin": 0.15,
            "alpha_unconfident": 0.25,
        }
        base.update(overrides)
        return cls(**base)

    @classmethod
    def preset(cls, name: str, mode: str = "aligned", **overrides: Any) -> AssistConfig:
        """:meth:`paper` or :meth:`reference` by name (`paper`, `reference`)."""
        if name == "paper":
            return cls.paper(mode, **overrides)
        if name == "reference":
            return cls.reference(mode, **overrides)
        raise unknown_name("preset", name, PRESETS)
