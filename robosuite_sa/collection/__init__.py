"""Demonstration collection under shared autonomy, in robosuite's hdf5 layout, and playback.

- :class:`Collector` runs a session (:mod:`~robosuite_sa.collection.collector`), its
  settings and manifest in :mod:`~.settings`, its env in :mod:`~.env`, its directory's
  policy and lock in :mod:`~.directory`; the action sources are
  :mod:`robosuite_sa.sources` (re-exported here), shared with teleop.
- Each finished episode is written durably to its own file
  (:mod:`~robosuite_sa.collection.episode_file`) before the next starts, and :func:`gather`
  assembles ``demo.hdf5`` from those files (:mod:`~.schema` describes it).
- :func:`check_hdf5` checks a file against the layout, with errors naming what is missing.
- :func:`playback_demo` restores or replays a demo and reports the largest state divergence.
"""

from robosuite_sa.collection.collector import CollectionReport, Collector, EpisodeOutcome
from robosuite_sa.collection.demo_playback import PlaybackResult, make_playback_env, playback_demo
from robosuite_sa.collection.directory import lock_collection
from robosuite_sa.collection.env import build_env, env_make_kwargs
from robosuite_sa.collection.episode_file import Episode, EpisodeBuffer, list_episode_files
from robosuite_sa.collection.gather import KEEP_POLICIES, GatherResult, gather
from robosuite_sa.collection.recording import RecordingWrapper
from robosuite_sa.collection.schema import (
    DATA_ATTRS,
    DEMO_ATTRS,
    DEMO_FILE,
    EPISODES_DIR,
    STEP_DATASETS,
    DemoFileError,
    DemoFileSummary,
    check_hdf5,
)
from robosuite_sa.collection.settings import (
    DEVICES,
    MANIFEST,
    CollectionSettings,
    load_settings,
)
from robosuite_sa.sources import (
    ActionSource,
    GamepadSource,
    ReplaySource,
    SimSource,
    keyboard_source,
    make_sim_operator,
)

__all__ = [
    "DATA_ATTRS",
    "DEMO_ATTRS",
    "DEMO_FILE",
    "DEVICES",
    "EPISODES_DIR",
    "KEEP_POLICIES",
    "MANIFEST",
    "STEP_DATASETS",
    "ActionSource",
    "CollectionReport",
    "CollectionSettings",
    "Collector",
    "DemoFileError",
    "DemoFileSummary",
    "Episode",
    "EpisodeBuffer",
    "EpisodeOutcome",
    "GamepadSource",
    "GatherResult",
    "PlaybackResult",
    "RecordingWrapper",
    "ReplaySource",
    "SimSource",
    "build_env",
    "check_hdf5",
    "env_make_kwargs",
    "gather",
    "keyboard_source",
    "list_episode_files",
    "load_settings",
    "lock_collection",
    "make_playback_env",
    "make_sim_operator",
    "playback_demo",
]
