"""One trial of a session: collection's recording stack, the one episode loop, the study's row.

The stack is collection's (:mod:`robosuite_sa.collection.collector`)::

    SharedAutonomyWrapper (the trial's mode)
      RecordingWrapper     robosuite's DataCollectionWrapper, kept in memory
        the task's env     one per task variant, built once per session

Each trial reseeds the env with the trial's seed (the simulated study's placements and
intent), runs :func:`robosuite_sa.loop.run` until success (held as collection holds it),
the horizon or a give-up, and gives back the demonstration (collection's
:class:`~robosuite_sa.collection.episode_file.Episode`) and the row. The row is the simulated
study's (:mod:`robosuite_sa.study.participant_episode`'s, from the same metrics over the steps up to
the first success, so a held success does not lengthen the task time), plus the session's fields.
"""

from __future__ import annotations

import datetime
import json
import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import robosuite

from robosuite_sa import loop as episode_loop
from robosuite_sa.assist import AssistConfig
from robosuite_sa.collection.env import env_make_kwargs
from robosuite_sa.collection.episode_file import Episode, EpisodeBuffer
from robosuite_sa.collection.recording import RecordingWrapper
from robosuite_sa.collection.settings import CollectionSettings
from robosuite_sa.study.participant_episode import EpisodeSpec, EpisodeTrace, _row

__all__ = ["SUCCESS_HOLD", "TrialEnv", "TrialEnvs", "TrialOutcome", "demo_dir_name", "now"]

SUCCESS_HOLD = CollectionSettings().success_hold
"""Steps recorded after the first success before a trial ends: collection's (robosuite's 10)."""

#: The arguments of robosuite.make that robosuite's own collection keeps as ``env_info``.
_ENV_INFO_KEYS = ("env_name", "robots", "controller_configs", "gripper_types")


def now() -> str:
    """The wall-clock time, UTC, ISO 8601 to the millisecond (``2026-12-17T06:30:04.123Z``)."""
    stamp = datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="milliseconds")
    return stamp.replace("+00:00", "Z")


def demo_dir_name(label: str) -> str:
    """The directory of a task variant's demos under ``demos/`` (``ReachCube/1`` ->
    ``ReachCube-1``)."""
    return re.sub(r"[^A-Za-z0-9_.-]+", "-", label)


@dataclass
class TrialEnv:
    """A task variant's env and recorder, and where its demos go."""

    env: Any
    recorder: RecordingWrapper
    session_attrs: dict[str, str]
    demo_dir: Path


class TrialEnvs:
    """The session's envs, one per task variant, built when first needed.

    Args:
        demos: ``OUT/demos``.
        offscreen: give the envs an offscreen renderer (the live window needs one).
    """

    def __init__(self, demos: Path, *, offscreen: bool) -> None:
        self.demos = Path(demos)
        self.offscreen = offscreen
        self._envs: dict[tuple[str, tuple[tuple[str, Any], ...]], TrialEnv] = {}

    def get(self, spec: EpisodeSpec) -> TrialEnv:
        """The env of ``spec``'s task variant (its condition label names the demo folder)."""
        key = (spec.task, spec.env_options)
        found = self._envs.get(key)
        if found is not None:
            return found
        kwargs = env_make_kwargs(CollectionSettings(task=spec.task), offscreen=self.offscreen)
        kwargs.update(dict(spec.env_options))
        env = robosuite.make(**kwargs)
        demo_dir = self.demos / demo_dir_name(spec.condition)
        (demo_dir / "episodes").mkdir(parents=True, exist_ok=True)
        attrs = {
            "env": type(env).__name__,
            "env_info": json.dumps({k: kwargs[k] for k in _ENV_INFO_KEYS if k in kwargs}),
            "repository_version": robosuite.__version__,
            "env_kwargs": json.dumps({k: v for k, v in kwargs.items() if k != "env_name"}),
        }
        found = TrialEnv(env, RecordingWrapper(env, str(demo_dir / "episodes")), attrs, demo_dir)
        self._envs[key] = found
        return found

    def close(self) -> None:
        """Close every env."""
        for te in self._envs.values():
            te.env.close()
        self._envs.clear()


@dataclass
class TrialOutcome:
    """What a trial did: its row, trace and demonstration."""

    row: dict[str, Any]
    trace: EpisodeTrace
    episode: Episode | None
    """None for a trial of no step (given up at once)."""
    result: episode_loop.EpisodeResult
    extra: dict[str, Any] = field(default_factory=dict)


class Trial:
    """One trial, prepared: the env reseeded and reset, the wrapper of its mode around it.

    Args:
        te: the task variant's env.
        spec: the trial's episode.
        listeners: the wrapper's belief listeners (the pad's rumble).
    """

    def __init__(self, te: TrialEnv, spec: EpisodeSpec, listeners: list[Any] | None = None) -> None:
        self.te, self.spec = te, spec
        self.config = AssistConfig.preset(spec.preset, spec.mode)
        self.wrapper = _wrapper(te.recorder, self.config, listeners or [])
        te.env.reseed(spec.env_seed)
        self.wrapper.reset()
        self.target = str(getattr(te.env, "target", te.env.intended_goal))

    def run(self, source: Any, *, rate_hz: float | None, idle: Any = None) -> TrialOutcome:
        """Run the trial to success (held), the horizon or the source's end."""
        env, spec = self.te.env, self.spec
        buffer, trace = EpisodeBuffer(), EpisodeTrace()
        trace.eef.append(env.eef_pos())
        seen_success = [False]

        def record(step: episode_loop.StepRecord) -> None:
            buffer.record(step.action, step.phase, step.intended_goal, step.reward, step.info)
            if not seen_success[0]:  # the metrics stop at the first success
                trace.record(step.action, step.info["assist"])
                trace.eef.append(env.eef_pos())
                seen_success[0] = bool(step.info["success"])

        started_at = now()
        result = episode_loop.run(
            self.wrapper,
            source,
            horizon=spec.horizon,
            reset=False,
            success_hold=SUCCESS_HOLD,
            rate_hz=rate_hz,
            on_step=record,
            idle=idle,
        )
        ended_at = now()
        episode = None
        if result.steps:
            rec = self.te.recorder
            episode = buffer.finish(
                states=rec.recorded_states(),
                actions=rec.recorded_actions(),
                model_file=rec.model_xml,
                ep_meta=rec.ep_meta,
                mode=self.config.mode,
                assist_config=self.config.to_dict(),
                success=result.success,
                operator=source.operator,
                seed=spec.env_seed,
            )
        decisions = getattr(getattr(source, "inner", source), "sim_operator", None)
        counts = dict(decisions.decisions) if decisions is not None else {}
        counts = {"release": 0, "intervene": 0, **counts}
        row = _row(spec, self.target, result.success, trace, counts, float(env.control_freq))
        if decisions is None:  # a person: what they decided is not known
            row["release_share"] = row["intervene_share"] = math.nan
        row.update(_timing(result, source, float(env.control_freq), started_at, ended_at))
        return TrialOutcome(row, trace, episode, result)


def _wrapper(recorder: Any, config: AssistConfig, listeners: list[Any]) -> Any:
    from robosuite_sa.wrappers import SharedAutonomyWrapper

    return SharedAutonomyWrapper(recorder, config, belief_listeners=listeners)


def _timing(
    result: episode_loop.EpisodeResult,
    source: Any,
    control_hz: float,
    started_at: str,
    ended_at: str,
) -> dict[str, Any]:
    """The loop's timing of a trial: the rate it achieved and its late steps, without the
    time spent in "give up?" screens (and the step that follows each, late by that pause)."""
    paused = float(getattr(source, "paused_s", 0.0))
    after_pause = set(getattr(source, "pause_steps", ()))
    late = [
        i
        for i, s in enumerate(result.step_late_s)
        if s > episode_loop.ON_TIME_S and i not in after_pause
    ]
    control_s = max(result.elapsed_s - paused, 0.0)
    steps = result.steps
    return {
        "started_at": started_at,
        "ended_at": ended_at,
        "wall_s": round(result.elapsed_s, 3),
        "control_hz": control_hz,
        "achieved_hz": round(steps / control_s, 3) if control_s > 0 and steps else 0.0,
        "late_steps": len(late),
        "on_time_share": round(1.0 - len(late) / steps, 4) if steps else 1.0,
        "steps_recorded": steps,
        "paused_s": round(paused, 3),
        "mean_step_busy_ms": round(1e3 * float(np.mean(result.step_busy_s)), 3) if steps else 0.0,
    }
