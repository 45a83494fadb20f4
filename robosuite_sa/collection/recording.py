"""robosuite's DataCollectionWrapper, keeping the episode in memory instead of npz dumps.

The collector needs robosuite's reset semantics (the model reloaded from the episode's own
XML and reset with ``deterministic_reset=True``, so that the recorded states replay) and its
state after every step, but writes each episode itself, durably and at once
(:mod:`robosuite_sa.collection.episode_file`). This subclass therefore never touches the disk:
its periodic and end-of-episode flushes only start a fresh episode in memory.

Put it *inside* the shared-autonomy wrapper,
``SharedAutonomyWrapper(RecordingWrapper(env), config)``, so that the actions it records are
the blended ones the env executes.
"""

from __future__ import annotations

import copy
import sys
from typing import Any

import numpy as np
from numpy.typing import NDArray
from robosuite.wrappers import DataCollectionWrapper

__all__ = ["RecordingWrapper"]


class RecordingWrapper(DataCollectionWrapper):
    """A :class:`~robosuite.wrappers.DataCollectionWrapper` that records to memory only.

    Args:
        env: the robosuite env to record.
        directory: passed on to robosuite's wrapper, which creates it if missing; nothing
            is written there.
    """

    def __init__(self, env: Any, directory: str) -> None:
        super().__init__(env, directory, collect_freq=1, flush_freq=sys.maxsize)
        self.ep_meta: dict[str, Any] = {}

    def _on_first_interaction(self) -> None:
        """Start the episode's record with its initial state (no directory, no files)."""
        self.has_interaction = True
        self.ep_meta = copy.deepcopy(self.env.get_ep_meta())
        self.states = [self._current_task_instance_state]
        self.action_infos = []

    def _flush(self) -> None:
        """Forget the episode (the collector has taken what it keeps)."""
        self.states = []
        self.action_infos = []
        self.successful = False

    def close(self) -> None:
        """Close the env without writing anything."""
        self.env.close()

    @property
    def model_xml(self) -> str:
        """The XML of the current episode's model (what ``reset`` reloaded)."""
        return str(self._current_task_instance_xml)

    def recorded_states(self) -> NDArray[np.float64]:
        """``T + 1`` flattened states: the initial one, then one after every step."""
        if not self.has_interaction:
            return np.array([self._current_task_instance_state], dtype=np.float64)
        return np.array(self.states, dtype=np.float64)

    def recorded_actions(self) -> NDArray[np.float64]:
        """The ``T`` actions the env executed, as robosuite's wrapper recorded them."""
        if not self.action_infos:
            return np.zeros((0, int(self.env.action_dim)))
        return np.array([info["actions"] for info in self.action_infos], dtype=np.float64)
