"""The study's per-process env cache keeps a bounded number of envs and closes those it drops."""

from __future__ import annotations

import pytest

from robosuite_sa.study import participant_episode
from robosuite_sa.study.participant_episode import ENV_CACHE_SIZE, make_env

pytestmark = pytest.mark.sim


def test_the_cache_keeps_the_most_recent_envs_and_closes_the_one_it_drops(monkeypatch) -> None:
    monkeypatch.setattr(participant_episode, "_ENV_CACHE", type(participant_episode._ENV_CACHE)())
    options = (("layout", 0),)
    # one env per horizon (the horizon is part of what an env is built with)
    envs = [make_env("ReachCube", options, 10 + i) for i in range(ENV_CACHE_SIZE)]
    assert make_env("ReachCube", options, 10) is envs[0]  # a hit, and now the most recent
    newest = make_env("ReachCube", options, 10 + ENV_CACHE_SIZE)  # one more than it keeps
    assert envs[1].sim is None  # the least recently used, closed (its sim freed)
    assert all(env.sim is not None for env in (envs[0], *envs[2:], newest))
    assert make_env("ReachCube", options, 10 + ENV_CACHE_SIZE) is newest
    rebuilt = make_env("ReachCube", options, 11)
    assert rebuilt is not envs[1] and rebuilt.sim is not None and rebuilt.horizon == 11
    for env in participant_episode._ENV_CACHE.values():
        env.close()


class _PoolStarted(Exception):
    pass


def test_a_pool_is_forked_only_after_dropped_envs_are_collected(monkeypatch) -> None:
    """A fork must commit the process's memory again (an env's model and data): an env that is
    garbage in a reference cycle is collected before the pool's workers are forked."""
    import gc
    import weakref

    import robosuite as suite

    from robosuite_sa.study import executor
    from robosuite_sa.study.runner import build_episodes, study_preset

    episodes = build_episodes(study_preset("study1", participants=1, tasks=["ReachCube/0"]))[:2]
    seen: list[bool] = []

    def fake_pool(*args, **kwargs):  # stands in for ProcessPoolExecutor: where the fork is
        seen.append(dropped() is None)
        raise _PoolStarted

    monkeypatch.setattr(executor, "ProcessPoolExecutor", fake_pool)
    monkeypatch.setattr(participant_episode, "_ENV_CACHE", type(participant_episode._ENV_CACHE)())
    gc.collect()
    gc.disable()  # no collection but the executor's
    try:
        env = suite.make(
            "ReachCube",
            robots="Panda",
            has_renderer=False,
            has_offscreen_renderer=False,
            use_camera_obs=False,
        )
        dropped = weakref.ref(env)
        del env
        assert dropped() is not None  # robosuite's env is in a cycle: only a collection frees it
        with pytest.raises(_PoolStarted):
            list(executor.LocalExecutor(2, force=True).run(episodes))
    finally:
        gc.enable()
        for env in participant_episode._ENV_CACHE.values():
            env.close()
    assert seen == [True]
