"""``robosuite-sa-study --record``: every simulated episode written in the collection format.

A recorded study writes one file per episode, in the layout of a collection's episode files
(:mod:`robosuite_sa.collection.episode_file`: the demo group ``episode`` with the states, the
executed and human actions, the robot's action, alpha, the belief and its goal names, the
phase and the intended goal; the session's ``env`` and ``env_info`` at the root), so that the
fitting (:mod:`robosuite_sa.fit`), playback and the exports read simulated and human episodes
through one path. Each participant's condition is a collection directory, one episode file
per mode (numbered by the mode's place in ``teleop, learning, communication, aligned``)::

    OUT/recorded/<study>/p<NNN>/<condition>/episodes/ep_00000<M>.hdf5

so that ``robosuite-sa-collect gather DIR --keep all`` assembles its ``demo.hdf5`` (one env
per directory), which ``robosuite-sa-playback`` plays and ``robosuite-sa-collect export``
exports.

The file's root attributes also say which episode of which study it is: ``participant``,
``study``, ``condition``, ``order``, ``env_seed``, ``operator_seed`` and ``operator_params``
(the simulated participant's :class:`~robosuite_sa.operators.OperatorParams`, JSON: the truth
a recovery study compares its fit with).

The streams are the collection's own (:class:`~robosuite_sa.collection.episode_file.EpisodeBuffer`
and :func:`~robosuite_sa.collection.episode_file.write_episode`); only the states are taken here,
from the sim before each step, instead of through robosuite's ``DataCollectionWrapper``:
that wrapper reloads the model from its XML at every reset, which moves a study's episode by
about 1e-6 within 150 steps (measured), so a recorded study would no longer be the study it
records. Restoring a recorded state (``sim.set_state_from_flattened``) gives the recorded
phase, goals and end-effector exactly, which is what the fitting reads.
"""

from __future__ import annotations

import json
import logging
import re
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from robosuite_sa.collection.episode_file import EpisodeBuffer, write_episode

if TYPE_CHECKING:
    from robosuite_sa.assist import AssistConfig
    from robosuite_sa.loop import StepRecord
    from robosuite_sa.study.participant_episode import EpisodeSpec

__all__ = ["RECORD_DIR", "EpisodeRecorder", "record_path"]

logger = logging.getLogger(__name__)

RECORD_DIR = "recorded"
"""Sub-directory of a study's ``--out`` that ``--record`` writes."""


def _safe(label: str) -> str:
    """A condition label as a file-name part (``ReachCube/1`` -> ``ReachCube-1``)."""
    return re.sub(r"[^A-Za-z0-9_.-]+", "-", label).strip("-") or "condition"


def record_path(directory: str | Path, study: str, spec: EpisodeSpec) -> Path:
    """``directory/<study>/p<NNN>/<condition>/episodes/ep_00000<M>.hdf5``, one episode's file
    (``M`` the mode's place in :data:`~robosuite_sa.assist.config.MODES`, from 1)."""
    from robosuite_sa.assist.config import MODES
    from robosuite_sa.collection.episode_file import episode_path
    from robosuite_sa.collection.schema import EPISODES_DIR

    folder = Path(directory) / _safe(study) / f"p{spec.participant:03d}" / _safe(spec.condition)
    return episode_path(folder / EPISODES_DIR, MODES.index(spec.mode) + 1)


class EpisodeRecorder:
    """Records one study episode as it runs; :meth:`write` makes its file.

    Make it after the wrapper's reset (it takes the initial state and the model then), call
    :meth:`step` from the episode loop's ``on_step``, and :meth:`write` at the end.

    Args:
        env: the unwrapped task env.
        spec: the episode (its participant, condition, seeds, parameters, ``record_to``).
        config: the assistance configuration it runs with.
        study: the study's name (a root attribute of the file).
    """

    def __init__(self, env: Any, spec: EpisodeSpec, config: AssistConfig, study: str) -> None:
        self.env = env
        self.spec = spec
        self.config = config
        self.study = study
        self.buffer = EpisodeBuffer()
        self.states: list[np.ndarray] = [np.array(env.sim.get_state().flatten())]
        self.model_xml = str(env.sim.model.get_xml())
        self.ep_meta = env.get_ep_meta()

    def step(self, step: StepRecord) -> None:
        """Keep one step: the collection's streams and the state after it."""
        self.buffer.record(step.action, step.phase, step.intended_goal, step.reward, step.info)
        self.states.append(np.array(self.env.sim.get_state().flatten()))

    def session_attrs(self) -> dict[str, str]:
        """The file's root attributes: the collection's session keys and the episode's."""
        import robosuite
        from robosuite.controllers import load_composite_controller_config

        from robosuite_sa.collection.env import prebuilt_env_kwargs

        robot = self.env.robots[0].name
        env_info = {
            "env_name": type(self.env).__name__,
            "robots": [robot],
            "controller_configs": load_composite_controller_config(robot=robot),
            **dict(self.spec.env_options),
        }
        text = json.dumps(env_info)
        kwargs = prebuilt_env_kwargs(self.env, text)
        kwargs.pop("env_name", None)
        return {
            "env": type(self.env).__name__,
            "env_info": text,
            "repository_version": robosuite.__version__,
            "env_kwargs": json.dumps(kwargs),
            "participant": str(self.spec.participant),
            "study": self.study,
            "condition": self.spec.condition,
            "order": str(self.spec.order),
            "env_seed": str(self.spec.env_seed),
            "operator_seed": str(self.spec.operator_seed),
            "operator_params": json.dumps(self.spec.params.to_dict()),
        }

    def write(self, path: str | Path, success: bool) -> Path:
        """Write the episode's file (durably: temporary name, fsync, rename).

        A file already there is the same episode, written by a run killed before its journal
        line (the episode ran again from the same seeds): it is replaced, with a warning.
        """
        executed = [np.asarray(a) for a in self.buffer.executed]
        episode = self.buffer.finish(
            states=np.array(self.states),
            actions=np.array(executed).reshape(len(executed), -1),
            model_file=self.model_xml,
            ep_meta=self.ep_meta,
            mode=self.config.mode,
            assist_config=self.config.to_dict(),
            success=success,
            operator="sim",
            seed=int(self.spec.env_seed),
        )
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        if path.exists():
            logger.warning("%s exists (a run killed before its journal line): replaced", path)
            path.unlink()
        return write_episode(path, episode, self.session_attrs())
