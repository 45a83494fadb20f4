"""Robot logs without MuJoCo state: recordings of people on a real arm, for the fitting.

A **log directory** holds an ``episodes.json`` and one CSV per episode (docs/people.md, "The
log format"; ``../shared/people/paper_study1`` is one: the paper's own Study 1 on a real
Panda). ``episodes.json`` is a list with one object per episode:

=============================  ==========================================================
field                          what
=============================  ==========================================================
``file``                       the episode's CSV, relative to the directory (required)
``participant``                who operated (required; a string)
``condition``                  ``with_interface`` or ``without_interface`` (required)
``mode``                       the project's name for the condition: ``communication`` or
                               ``aligned`` with the interface, ``learning`` or ``teleop``
                               without; default ``communication`` / ``learning``
``goals``                      goal name -> ``[x, y, z]`` (m, the robot's base frame), or
                               ``null`` when not known (then only what needs no goal is
                               measured: inputs, push sizes, times)
``true_goal``                  the goal the participant was asked to reach (a key of
                               ``goals`` when they are known)
``sample_period_s``            seconds between samples (``sample_period_s_estimated`` is
                               read too, as the paper's conversion names it)
``layout``, ``setting``,       free-form (kept in the episode's label)
``demo``, ``samples``          ``samples``, when given, must equal the CSV's rows
``display_period_s``           optional: the interface refreshed what it showed this often;
                               the belief shown is then held between refreshes (default 0:
                               the logged belief was shown as it changed)
``speed_per_unit_m_s``         optional: the arm's speed per unit of stick (m/s); measured
                               from the log if absent: the median of ``|human_v| / |stick|``
                               while pushing, to 4 significant digits (0.03125 in the paper's)
=============================  ==========================================================

Each CSV has a header and one row per sample: ``sample`` (0, 1, 2, ...), ``eef_x, eef_y, eef_z``
(the end effector, m, base frame), ``stick_0, stick_1, stick_2`` (the pad's translation axes as
read, each in [-1, 1], exactly 0 when let go), ``human_vx, human_vy, human_vz`` (the Cartesian
command the stick gave, m/s, base frame), ``robot_vx, robot_vy, robot_vz`` (the robot's own
command, m/s) and, optionally, ``belief_<goal>`` for every goal (the belief over the goals at the
sample, what the interface showed where it was shown). Without belief columns the belief is
**replayed** with the project's own assistance core (:class:`~robosuite_sa.assist.SharedAutonomy`,
``AssistConfig.paper(mode)`` with the log's ``k``) on the log's positions and commands, and the
episode says so (:attr:`LogEpisode.belief_source`).

**The rate.** The fit runs at the model's control rate, 20 Hz (:data:`FIT_RATE_HZ`): every
``round(0.05 / period)``-th sample is one control step (a point sample, what a controller reading
the pad at 20 Hz would have read). Why not the log's own 200 Hz: the Boltzmann model takes every
step as an independent choice, while a thumb holds its push for seconds (pushes run 2-3 s in the
paper's logs), so 200 Hz would count each choice ten times and make every interval look three
times narrower than the data allow; and ``beta`` and ``k`` are per control step, the units the
robot's own inference runs in. The behaviour metrics (:mod:`robosuite_sa.fit.people`) read the
samples at the log's period and at the paper's 0.02 s.

Bad input is a :class:`~robosuite_sa.fit.data.FitDataError` naming the file, the row and the
column: a missing column, a NaN or a non-number, an unknown condition, an ``episodes.json`` entry
naming a file that does not exist, belief columns for goals the entry does not name.
"""

from __future__ import annotations

import json
import logging
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from robosuite_sa.assist.config import INTERFACE_MODES, MODES
from robosuite_sa.fit.data import EpisodeData, FitDataError

__all__ = [
    "CONDITIONS",
    "FIT_RATE_HZ",
    "LOG_INDEX",
    "REQUIRED_COLUMNS",
    "LogEpisode",
    "is_log_directory",
    "read_log_directory",
    "replayed_belief",
]

logger = logging.getLogger(__name__)

FloatArray = NDArray[np.float64]

LOG_INDEX = "episodes.json"
"""The file that makes a directory a log directory."""
FIT_RATE_HZ = 20.0
"""The control rate logs are resampled to for the fit (the model's; module docstring)."""
CONDITIONS: dict[str, tuple[str, ...]] = {
    "with_interface": ("communication", "aligned"),
    "without_interface": ("learning", "teleop"),
}
"""Each condition and the modes it may be recorded as (the first is the default)."""
REQUIRED_COLUMNS: tuple[str, ...] = (
    "sample",
    "eef_x",
    "eef_y",
    "eef_z",
    "stick_0",
    "stick_1",
    "stick_2",
    "human_vx",
    "human_vy",
    "human_vz",
    "robot_vx",
    "robot_vy",
    "robot_vz",
)
BELIEF_PREFIX = "belief_"
_ENTRY_FIELDS = frozenset(
    {
        "file",
        "participant",
        "condition",
        "mode",
        "goals",
        "true_goal",
        "sample_period_s",
        "sample_period_s_estimated",
        "samples",
        "layout",
        "setting",
        "demo",
        "display_period_s",
        "speed_per_unit_m_s",
        "interface_confident_time_s",
        "source",
    }
)
#: |human_v| / |stick| must agree within this share over a log's pushes to be one speed.
_SPEED_SPREAD = 0.05


@dataclass(frozen=True)
class LogEpisode:
    """One episode of a log directory, at the log's own rate (``N`` samples).

    Attributes:
        where: the CSV's path.
        participant: who operated.
        condition: ``with_interface`` or ``without_interface``.
        mode: the project's mode for it (:data:`CONDITIONS`).
        layout: the entry's layout (free-form; None if absent).
        goal_names: the goals, in the entry's order (empty when not known).
        goals: ``(G, 3)`` where they are (m, base frame).
        true_goal: the goal the participant was asked to reach.
        period_s: seconds between samples.
        speed_per_unit: the arm's speed per unit of stick (m/s).
        eef: ``(N, 3)`` the end effector (m).
        stick: ``(N, 3)`` the pad's translation axes as read.
        human_velocity: ``(N, 3)`` the stick's Cartesian command (m/s).
        robot_velocity: ``(N, 3)`` the robot's (m/s).
        belief: ``(N, G)`` the belief at each sample (None without goals).
        belief_source: ``log`` (the CSV's columns), ``replayed`` (the project's core on the
            log's positions and commands) or ``none`` (no goals).
        display_period_s: how often the interface refreshed what it showed (0: continuously).
    """

    where: str
    participant: str
    condition: str
    mode: str
    layout: str | None
    goal_names: tuple[str, ...]
    goals: FloatArray
    true_goal: str
    period_s: float
    speed_per_unit: float
    eef: FloatArray
    stick: FloatArray
    human_velocity: FloatArray
    robot_velocity: FloatArray
    belief: FloatArray | None
    belief_source: str
    display_period_s: float = 0.0

    @property
    def samples(self) -> int:
        """``N``."""
        return len(self.eef)

    @property
    def shows_belief(self) -> bool:
        """Whether the participant saw the belief."""
        return self.condition == "with_interface"

    @property
    def own(self) -> int:
        """Index of the true goal among :attr:`goal_names` (-1 when the goals are unknown)."""
        return self.goal_names.index(self.true_goal) if self.true_goal in self.goal_names else -1

    def shown_belief(self) -> FloatArray | None:
        """``(N, G)`` the belief before each sample as the interface showed it: the belief at
        the sample before (the prior at the first), held between refreshes when the entry has
        a ``display_period_s``."""
        if self.belief is None:
            return None
        before = np.vstack([self.belief[:1], self.belief[:-1]])
        if self.display_period_s <= 0.0:
            return before
        every = max(1, round(self.display_period_s / self.period_s))
        held = (np.arange(self.samples) // every) * every
        return before[held]

    def samples_per_step(self, rate_hz: float) -> int:
        """Samples per control step at ``rate_hz``: ``round(1 / (rate_hz * period))``, >= 1."""
        return max(1, round(1.0 / (rate_hz * self.period_s)))

    def step_indices(self, rate_hz: float) -> NDArray[np.int64]:
        """The samples read at ``rate_hz``: every :meth:`samples_per_step`-th."""
        return np.arange(0, self.samples, self.samples_per_step(rate_hz))

    def to_episode(self, rate_hz: float = FIT_RATE_HZ) -> EpisodeData:
        """The episode as the fit reads every episode, at ``rate_hz`` (module docstring).

        ``human`` holds the stick as read (its three axes, then three zero rotation axes);
        ``human_world`` and ``robot_world`` the commands in units of a full stick axis
        (``velocity / speed_per_unit``), so that ``k = speed_per_unit / rate_hz`` metres per
        step is the displacement of a unit command, as in the simulated episodes. The goals
        are where the log's belief was inferred over, so they are also the approach targets;
        alpha is not recorded (NaN); the phase is ``reach`` throughout; the steps from the
        first input to the arm's arrival are ``active`` (:meth:`active`).
        """
        idx = self.step_indices(rate_hz)
        every = self.samples_per_step(rate_hz)
        steps = len(idx)
        g = len(self.goal_names)
        stick = self.stick[idx]
        human = np.zeros((steps, 6))
        human[:, :3] = stick
        names = np.array([list(self.goal_names)] * steps, dtype=object).reshape(steps, g)
        goals = np.broadcast_to(self.goals, (steps, g, 3)).copy()
        shown = self.shown_belief()
        if shown is None:
            shown_names: list[tuple[str, ...]] = [()] * steps
            shown_belief = [np.zeros(0)] * steps
            after = np.zeros((steps, 0))
        else:
            shown_names = [self.goal_names] * steps
            shown_belief = list(shown[idx])
            after = self.belief[np.minimum(idx + every - 1, self.samples - 1)]
        freq = 1.0 / (every * self.period_s)
        config = {
            "k": self.speed_per_unit / freq,
            "input_threshold": 0.05,
            "yield_cos": 0.0,
            "speed_per_unit_m_s": self.speed_per_unit,
            "belief_source": self.belief_source,
        }
        return EpisodeData(
            where=self.where,
            participant=self.participant,
            task=f"log/{self.layout}" if self.layout is not None else "log",
            mode=self.mode,
            success=True,
            config=config,
            control_freq=freq,
            human=human,
            gripper=np.zeros(steps),
            human_world=np.clip(self.human_velocity[idx] / self.speed_per_unit, -1.0, 1.0),
            robot_world=self.robot_velocity[idx] / self.speed_per_unit,
            alpha=np.full(steps, np.nan),
            eef=self.eef[idx].copy(),
            phase=np.full(steps, "reach", dtype=object),
            intended=np.full(steps, self.true_goal, dtype=object),
            goal_names=names,
            goals=goals,
            targets=goals.copy(),
            own=np.full(steps, self.own, dtype=np.int64),
            shown_names=shown_names,
            shown_belief=shown_belief,
            belief_after=after,
            active=self.active()[idx],
        )

    def active(self) -> NDArray[np.bool_]:
        """``(N,)`` the samples from the first input to the arm's first arrival within
        :data:`~robosuite_sa.fit.people.ARRIVAL_RADIUS` of where the episode ended (before it
        people sit and watch, after it the arm stands at the goal)."""
        from robosuite_sa.fit.people import active_window

        out = np.zeros(self.samples, dtype=bool)
        window = active_window(self.stick, self.eef)
        if window is not None:
            out[window[0] : window[1]] = True
        return out


def is_log_directory(path: str | Path) -> bool:
    """Whether ``path`` is a log directory (it holds :data:`LOG_INDEX`)."""
    return (Path(path) / LOG_INDEX).is_file()


def read_log_directory(
    path: str | Path, *, skip_bad: bool = False
) -> tuple[list[LogEpisode], list[tuple[str, str]]]:
    """Read and check every episode of the log directory ``path`` (module docstring).

    Args:
        path: the directory.
        skip_bad: skip an entry that cannot be read (returned with its reason) instead of
            raising; a bad ``episodes.json`` itself always raises.

    Returns:
        The episodes, and the ``(where, reason)`` of every entry skipped.

    Raises:
        FitDataError: naming the file, entry, row and column that are wrong.
    """
    root = Path(path)
    index = root / LOG_INDEX
    try:
        text = index.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise FitDataError(f"{root}: no {LOG_INDEX}; a log directory needs one") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise FitDataError(f"{index} cannot be read: {exc}") from exc
    try:
        entries = json.loads(text)
    except ValueError as exc:
        raise FitDataError(f"{index} is not JSON: {exc}") from exc
    if not isinstance(entries, list) or not entries:
        raise FitDataError(f"{index} must be a non-empty JSON list, one object per episode")
    episodes = []
    skipped: list[tuple[str, str]] = []
    seen: set[str] = set()
    for i, entry in enumerate(entries):
        where = f"{index}: entry {i}"
        try:
            if not isinstance(entry, dict):
                raise FitDataError(f"{where} must be an object, got {type(entry).__name__}")
            name = _text_field(entry, "file", where)
            where = f"{index}: entry {i} ({name})"
            if name in seen:
                raise FitDataError(f"{where}: names the same file as an earlier entry")
            seen.add(name)
            episodes.append(_read_entry(root, entry, where))
        except FitDataError as exc:
            if not skip_bad:
                raise
            logger.warning("skipping %s", exc)
            skipped.append((where, str(exc)))
    return episodes, skipped


def _text_field(entry: dict[str, Any], key: str, where: str) -> str:
    value = entry.get(key)
    if not isinstance(value, str) or not value:
        raise FitDataError(f"{where}: `{key}` must be a non-empty string, got {value!r}")
    return value


def _number_field(entry: dict[str, Any], key: str, where: str, default: float | None) -> float:
    value = entry.get(key, default)
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise FitDataError(f"{where}: `{key}` must be a finite number, got {value!r}")
    return float(value)


def _read_entry(root: Path, entry: dict[str, Any], where: str) -> LogEpisode:
    unknown = sorted(set(entry) - _ENTRY_FIELDS)
    if unknown:
        raise FitDataError(
            f"{where}: unknown field(s) {', '.join(unknown)}; allowed: "
            f"{', '.join(sorted(_ENTRY_FIELDS))}"
        )
    name = _text_field(entry, "file", where)
    participant = _text_field(entry, "participant", where)
    condition = _text_field(entry, "condition", where)
    if condition not in CONDITIONS:
        raise FitDataError(
            f"{where}: `condition` is {condition!r}, not one of {', '.join(CONDITIONS)}"
        )
    mode = entry.get("mode", CONDITIONS[condition][0])
    if mode not in CONDITIONS[condition]:
        raise FitDataError(
            f"{where}: `mode` {mode!r} does not go with `condition` {condition!r}; allowed: "
            f"{', '.join(CONDITIONS[condition])}"
        )
    assert mode in MODES and (mode in INTERFACE_MODES) == (condition == "with_interface")
    goal_names, goals = _goals(entry, where)
    true_goal = _text_field(entry, "true_goal", where)
    if goal_names and true_goal not in goal_names:
        raise FitDataError(
            f"{where}: `true_goal` {true_goal!r} is not one of its goals ({', '.join(goal_names)})"
        )
    key = "sample_period_s" if "sample_period_s" in entry else "sample_period_s_estimated"
    period = _number_field(entry, key, where, None)
    if not 0.0 < period <= 1.0:
        raise FitDataError(f"{where}: `{key}` must be in (0, 1] s, got {period}")
    display = _number_field(entry, "display_period_s", where, 0.0)
    if not 0.0 <= display <= 60.0:
        raise FitDataError(f"{where}: `display_period_s` must be in [0, 60] s, got {display}")
    csv_path = root / name
    if not csv_path.is_file():
        raise FitDataError(f"{where}: names {name}, which is not a file in {root}")
    columns, table = _read_csv(csv_path)
    _check_columns(csv_path, columns, goal_names)
    samples = len(table)
    if "samples" in entry:
        stated = _number_field(entry, "samples", where, None)
        if stated != samples:
            raise FitDataError(f"{where}: `samples` is {stated:g}, but {name} has {samples} rows")
    col = {c: table[:, j] for j, c in enumerate(columns)}
    if samples < 2:
        raise FitDataError(f"{csv_path}: {samples} row(s); an episode needs at least 2")
    expected = np.arange(samples)
    bad = np.flatnonzero(col["sample"] != expected)
    if bad.size:
        row = int(bad[0])
        raise FitDataError(
            f"{csv_path}: row {row + 1}, column sample: {col['sample'][row]:g}; the samples "
            f"must count 0, 1, 2, ... (expected {row})"
        )

    def stack(*names: str) -> FloatArray:
        return np.stack([col[n] for n in names], axis=1)

    stick = stack("stick_0", "stick_1", "stick_2")
    over = np.argwhere(np.abs(stick) > 1.0 + 1e-9)
    if over.size:
        row, axis = (int(x) for x in over[0])
        raise FitDataError(
            f"{csv_path}: row {row + 1}, column stick_{axis}: {stick[row, axis]:g}; the "
            "stick's axes read within [-1, 1]"
        )
    human_v = stack("human_vx", "human_vy", "human_vz")
    speed = _speed(entry, where, csv_path, stick, human_v)
    belief = None
    source = "none"
    if goal_names:
        names = [f"{BELIEF_PREFIX}{g}" for g in goal_names]
        if names[0] in col:
            belief = stack(*names)
            _check_belief(csv_path, belief, names)
            source = "log"
    episode = LogEpisode(
        where=str(csv_path),
        participant=participant,
        condition=condition,
        mode=str(mode),
        layout=None if entry.get("layout") is None else str(entry["layout"]),
        goal_names=goal_names,
        goals=goals,
        true_goal=true_goal,
        period_s=period,
        speed_per_unit=speed,
        eef=stack("eef_x", "eef_y", "eef_z"),
        stick=stick,
        human_velocity=human_v,
        robot_velocity=stack("robot_vx", "robot_vy", "robot_vz"),
        belief=belief,
        belief_source=source,
        display_period_s=display,
    )
    if goal_names and belief is None:
        episode = _replayed(episode)
    return episode


def _goals(entry: dict[str, Any], where: str) -> tuple[tuple[str, ...], FloatArray]:
    goals = entry.get("goals")
    if goals is None:
        return (), np.zeros((0, 3))
    if not isinstance(goals, dict) or not goals:
        raise FitDataError(
            f"{where}: `goals` must be an object of goal name -> [x, y, z], or null, got {goals!r}"
        )
    names, rows = [], []
    for goal, xyz in goals.items():
        ok = (
            isinstance(xyz, list)
            and len(xyz) == 3
            and all(
                isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v)
                for v in xyz
            )
        )
        if not ok:
            raise FitDataError(
                f"{where}: goal {goal!r} must be [x, y, z] in metres (three finite numbers), "
                f"got {xyz!r}"
            )
        names.append(str(goal))
        rows.append([float(v) for v in xyz])
    return tuple(names), np.array(rows)


def _read_csv(path: Path) -> tuple[list[str], FloatArray]:
    """The header and the values of a log CSV; a cell that is not a number is named."""
    try:
        with path.open(encoding="utf-8") as fh:
            header = fh.readline().strip()
            body = fh.read()
    except (OSError, UnicodeDecodeError) as exc:
        raise FitDataError(f"{path} cannot be read as text: {exc}") from exc
    columns = [c.strip() for c in header.split(",")] if header else []
    if not columns or columns == [""]:
        raise FitDataError(f"{path}: no header row (it names the columns)")
    lines = body.splitlines()
    while lines and not lines[-1].strip():
        lines.pop()
    values = np.full((len(lines), len(columns)), np.nan)
    for r, line in enumerate(lines):
        cells = line.split(",")
        if len(cells) != len(columns):
            raise FitDataError(
                f"{path}: row {r + 1} has {len(cells)} values, the header {len(columns)} columns"
            )
        try:
            values[r] = [float(c) for c in cells]
        except ValueError:
            for c, cell in zip(columns, cells, strict=True):
                try:
                    float(cell)
                except ValueError:
                    raise FitDataError(
                        f"{path}: row {r + 1}, column {c}: {cell.strip()!r} is not a number"
                    ) from None
    bad = np.argwhere(~np.isfinite(values))
    if bad.size:
        r, c = (int(x) for x in bad[0])
        raise FitDataError(
            f"{path}: row {r + 1}, column {columns[c]}: {values[r, c]}; every value must be a "
            "finite number"
        )
    return columns, values


def _check_columns(path: Path, columns: list[str], goal_names: tuple[str, ...]) -> None:
    if len(set(columns)) != len(columns):
        twice = sorted({c for c in columns if columns.count(c) > 1})
        raise FitDataError(f"{path}: column(s) {', '.join(twice)} appear more than once")
    missing = [c for c in REQUIRED_COLUMNS if c not in columns]
    if missing:
        raise FitDataError(
            f"{path}: no column {', '.join(missing)}; a log needs {', '.join(REQUIRED_COLUMNS)}"
            f" (its header has {', '.join(columns)})"
        )
    beliefs = [c for c in columns if c.startswith(BELIEF_PREFIX)]
    wanted = [f"{BELIEF_PREFIX}{g}" for g in goal_names]
    if beliefs and sorted(beliefs) != sorted(wanted):
        raise FitDataError(
            f"{path}: belief columns {', '.join(beliefs)} do not match the entry's goals "
            f"(expected {', '.join(wanted) or 'none: the entry has no goals'}); give one "
            "belief column per goal, or none (the belief is then replayed)"
        )
    extra = [c for c in columns if c not in REQUIRED_COLUMNS and c not in beliefs]
    if extra:
        raise FitDataError(
            f"{path}: unknown column(s) {', '.join(extra)}; allowed: "
            f"{', '.join(REQUIRED_COLUMNS)} and belief_<goal>"
        )


def _check_belief(path: Path, belief: FloatArray, names: list[str]) -> None:
    bad = np.argwhere((belief < -1e-9) | (belief > 1.0 + 1e-9))
    if bad.size:
        r, c = (int(x) for x in bad[0])
        raise FitDataError(
            f"{path}: row {r + 1}, column {names[c]}: {belief[r, c]:g}; a belief is in [0, 1]"
        )
    sums = belief.sum(axis=1)
    off = np.flatnonzero(np.abs(sums - 1.0) > 0.01)
    if off.size:
        r = int(off[0])
        raise FitDataError(
            f"{path}: row {r + 1}, columns {', '.join(names)}: the beliefs sum to "
            f"{sums[r]:.4f}, not 1"
        )


def _speed(
    entry: dict[str, Any], where: str, path: Path, stick: FloatArray, human_v: FloatArray
) -> float:
    """The arm's speed per unit of stick: the entry's, or ``|human_v| / |stick|`` pushing."""
    if "speed_per_unit_m_s" in entry:
        speed = _number_field(entry, "speed_per_unit_m_s", where, None)
        if speed <= 0.0:
            raise FitDataError(f"{where}: `speed_per_unit_m_s` must be positive, got {speed}")
        return speed
    size = np.linalg.norm(stick, axis=1)
    pushing = size > 0.0
    if not pushing.any():
        raise FitDataError(
            f"{where}: {path.name} has no push to measure the arm's speed per unit of stick "
            "from; give `speed_per_unit_m_s`"
        )
    ratio = np.linalg.norm(human_v[pushing], axis=1) / size[pushing]
    # to 4 significant digits: one controller's constant, not each log's rounding of it
    speed = float(f"{float(np.median(ratio)):.4g}")
    spread = float(np.percentile(np.abs(ratio / speed - 1.0), 90)) if speed > 0 else math.inf
    if not speed > 0.0 or spread > _SPEED_SPREAD:
        raise FitDataError(
            f"{where}: |human_v| / |stick| is not one speed over {path.name}'s pushes (median "
            f"{speed:.4g} m/s, 90 % within {100 * spread:.0f} %); the columns human_v* must be "
            "the stick times one speed, or give `speed_per_unit_m_s`"
        )
    return speed


def replayed_belief(episode: LogEpisode, beta: float | None = None) -> FloatArray:
    """``(N, G)`` the belief the project's core infers from ``episode``'s positions and
    commands, stepped at :data:`FIT_RATE_HZ` and held between the control steps:
    ``AssistConfig.paper`` in the episode's mode with the log's ``k`` (and ``beta``, the
    preset's if None)."""
    from robosuite_sa.assist import AssistConfig, GoalSet, SharedAutonomy

    every = episode.samples_per_step(FIT_RATE_HZ)
    k = min(episode.speed_per_unit * every * episode.period_s, 1.0)
    options = {"k": k} if beta is None else {"k": k, "beta": beta}
    core = SharedAutonomy(AssistConfig.paper(episode.mode, **options))
    core.reset(GoalSet(episode.goal_names, episode.goals))
    command = np.clip(episode.human_velocity / episode.speed_per_unit, -1.0, 1.0)
    belief = np.empty((episode.samples, len(episode.goal_names)))
    current = core.belief
    for i in range(episode.samples):
        if i % every == 0:
            current = core.step(episode.eef[i], command[i]).belief
        belief[i] = current
    return belief


def _replayed(episode: LogEpisode) -> LogEpisode:
    """``episode`` with the belief the project's core infers from its positions and commands
    (:func:`replayed_belief`)."""
    from dataclasses import replace

    logger.info("%s: no belief columns; the belief is replayed by the core", episode.where)
    return replace(episode, belief=replayed_belief(episode), belief_source="replayed")
