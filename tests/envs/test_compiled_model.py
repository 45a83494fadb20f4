"""A task's model is compiled once per process; a reset's copy simulates as a fresh compile."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
from robosuite.utils.binding_utils import MjSim

from robosuite_sa.envs import compiled
from robosuite_sa.envs.oracle import Oracle
from robosuite_sa.render.context import cheap_model_settings

from ._helpers import make_env

pytestmark = pytest.mark.sim


@pytest.fixture(autouse=True)
def _keep_the_process_cache():
    """Put this process's compiled models back after each test: the tests here clear the cache
    to count its hits and misses, and without this every module that runs after them in the
    same process (a pytest-xdist worker runs many) compiled its tasks again, ~2 s a kitchen."""
    with compiled._lock:
        saved, counts = compiled._cache.copy(), dict(compiled._counts)
    yield
    with compiled._lock:
        compiled._cache.clear()
        compiled._cache.update(saved)
        compiled._counts.update(counts)


def _processed_xml(env) -> str:
    xml = env.model.get_xml()
    for processor in env._xml_processors:
        xml = processor(xml)
    return xml


def test_resets_reuse_the_compiled_model_and_each_env_has_its_own_copy() -> None:
    compiled.clear_cache()
    a = make_env("Seasoning", seed=1)
    b = make_env("Seasoning", seed=2)
    try:
        info = compiled.cache_info()
        assert info == {"hits": 1, "misses": 1, "size": 1}  # two envs built: one compile
        a.reset()
        assert compiled.cache_info()["hits"] == info["hits"] + 1
        assert a.sim.model._model is not b.sim.model._model
        before = b.sim.model._model.geom_rgba.copy()
        a.sim.model._model.geom_rgba[:] = 0.5  # an edit of one env's model stays in that env
        np.testing.assert_array_equal(b.sim.model._model.geom_rgba, before)
    finally:
        a.close()
        b.close()


def test_a_copied_model_steps_as_a_freshly_compiled_one(monkeypatch: pytest.MonkeyPatch) -> None:
    size = compiled.CACHE_SIZE

    def run(cache_size: int) -> tuple[np.ndarray, int]:
        monkeypatch.setattr(compiled, "CACHE_SIZE", cache_size)
        compiled.clear_cache()
        env = make_env("Drink", seed=5)
        try:
            env.reset()
            oracle = Oracle(env)
            for _ in range(40):
                env.step(oracle.act())
            return env.sim.data.qpos.copy(), compiled.cache_info()["hits"]
        finally:
            env.close()

    fresh, fresh_hits = run(0)  # every sim compiled from the XML, as robosuite does
    cached, cached_hits = run(size)
    assert fresh_hits == 0 and cached_hits == 1  # built (compiled), reset (copied)
    np.testing.assert_array_equal(cached, fresh)  # the same physics to the last bit
    assert np.linalg.norm(cached[:7] - make_env("Drink", seed=5).sim.data.qpos[:7]) > 0.01


def test_get_xml_names_its_own_model_after_another_task_compiled() -> None:
    reach = make_env("ReachCube", seed=0)
    kitchen = make_env("Utensil", seed=0)  # compiled after ReachCube: MuJoCo's last XML
    try:
        xml = reach.sim.model.get_xml()
        assert "fork" not in xml  # the kitchen's items are not in ReachCube's model
        assert "fork" in kitchen.sim.model.get_xml()
        # what robosuite's own path writes for this XML: a fresh compile, then mj_saveLastXML
        fresh = MjSim.from_xml_string(_processed_xml(reach))
        cheap_model_settings(fresh.model)  # what the env does to its model
        assert fresh.model.get_xml() == xml
        assert isinstance(reach.sim.model._model, mujoco.MjModel)
    finally:
        reach.close()
        kitchen.close()


@pytest.mark.render
def test_a_reset_keeps_the_render_context_and_draws_what_a_fresh_env_draws() -> None:
    from robosuite_sa.render.context import carry_render_context, offscreen_context, render

    kept = make_env("Seasoning", seed=4, has_offscreen_renderer=True)
    try:
        kept.reset()
        ctx = offscreen_context(kept.sim)
        oracle = Oracle(kept)
        for _ in range(15):
            kept.step(oracle.act())
        kept.reset()  # a new sim, a copy of the same model: the same context, carried over
        assert offscreen_context(kept.sim) is ctx and ctx.sim is kept.sim
        for _ in range(10):
            kept.step(Oracle(kept).act())
        state = kept.sim.get_state().flatten()
        frame = render(kept.sim, "frontview", 96, 96)
        fresh = make_env("Seasoning", seed=4, has_offscreen_renderer=True)
        try:
            fresh.reset()
            fresh.sim.set_state_from_flattened(state)
            fresh.sim.forward()
            reference = render(fresh.sim, "frontview", 96, 96)
        finally:
            fresh.close()
        diff = np.abs(frame.astype(int) - reference).mean()
        assert diff < 1.0, diff  # the carried context draws the new sim, not the old one
        assert np.abs(frame.astype(int) - render(kept.sim, "agentview", 96, 96)).mean() > 5
        # Another model (ReachCube's) cannot use the kitchen's meshes: nothing moves.
        reach = make_env("ReachCube", has_offscreen_renderer=True)
        try:
            assert not carry_render_context(kept.sim, reach.sim)
            assert offscreen_context(kept.sim) is ctx
            assert offscreen_context(reach.sim) is not ctx
        finally:
            reach.close()
    finally:
        kept.close()


def test_a_robots_own_model_is_what_robosuite_compiles(monkeypatch: pytest.MonkeyPatch) -> None:
    """Each robot's ``robot_model.mujoco_model`` (robosuite compiles it on every load) comes
    from the cache, the same to the byte as robosuite's own compile, and only while the env
    loads its robots: robosuite's method is back afterwards."""
    import contextlib
    import pickle

    from robosuite.models.robots.robot_model import RobotModel

    from robosuite_sa.envs import base

    original = RobotModel.__dict__["set_mujoco_model"]
    with monkeypatch.context() as m:
        m.setattr(base, "robot_models_cached", contextlib.nullcontext)  # robosuite's path
        plain = make_env("ReachCube", seed=0)
    cached = make_env("ReachCube", seed=0)
    try:
        assert RobotModel.__dict__["set_mujoco_model"] is original
        want = pickle.dumps(plain.robots[0].robot_model.mujoco_model)
        assert pickle.dumps(cached.robots[0].robot_model.mujoco_model) == want
        cached.reset()  # a hard reset loads the robot again: from the cache
        assert pickle.dumps(cached.robots[0].robot_model.mujoco_model) == want
        assert RobotModel.__dict__["set_mujoco_model"] is original
    finally:
        plain.close()
        cached.close()


@pytest.mark.render
@pytest.mark.parametrize("offscreen", [False, True], ids=["no-renderer", "offscreen"])
def test_a_reset_frees_the_old_sim_at_once_and_runs_no_garbage_collection(
    offscreen: bool, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A hard reset, and a reset from XML (a recorded episode's start), leave nothing of the old
    sim for the garbage collector: with the collector off, the old sim, its model and its data
    are gone as soon as the reset returns, and neither asks for a collection. Before issue 21 a
    closure on the sim kept it in a cycle (a process grew by about 12 MB a reset), and
    robosuite's ``MjSim.free`` (``close``, ``reset_from_xml_string``) ran a full
    ``gc.collect()``, 0.3-0.4 s in a test worker's heap."""
    import gc
    import weakref

    from robosuite_sa.render.context import render

    collections: list[tuple] = []
    env = make_env("Seasoning", seed=3, has_offscreen_renderer=offscreen)
    try:
        env.reset()
        monkeypatch.setattr(gc, "collect", lambda *a: collections.append(a) or 0)
        gc.disable()
        xml = env.sim.model.get_xml()
        try:
            for reset in (env.reset, env.reset, lambda: env.reset_from_xml_string(xml)):
                old = env.sim
                if offscreen:
                    render(old, "frontview", 32, 32)
                refs = [weakref.ref(old), weakref.ref(old.model), weakref.ref(old.data)]
                del old
                env.step(np.zeros(env.action_dim))
                reset()
                assert [r() is None for r in refs] == [True, True, True]
                if offscreen:  # the carried context draws the new sim
                    assert render(env.sim, "frontview", 32, 32).std() > 5
        finally:
            gc.enable()
        assert collections == []
    finally:
        env.close()


def test_a_new_process_loads_the_robots_own_model_from_disk_and_the_scene_keeps_its_xml(
    tmp_path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The robot's own model one process compiled, the next loads from the disk cache without
    compiling it (here: this process with its memory cache emptied), to the byte what the
    compiler gives. The scene is compiled in each process, not kept on disk: a model loaded
    from MJB has no signature, and ``get_xml()`` of it lost the env's edits. (A model's pickle
    is its ``mj_saveModel`` bytes.)"""
    import pickle

    monkeypatch.setenv(compiled.DISK_CACHE_ENV, str(tmp_path / "models"))
    compiler = mujoco.MjModel.__dict__["from_xml_string"]
    compiles: list[str] = []

    def counting(xml: str, *args, **kwargs):
        compiles.append(xml)
        return compiler(xml, *args, **kwargs)

    monkeypatch.setattr(mujoco.MjModel, "from_xml_string", staticmethod(counting))
    built = []
    for _ in range(2):
        compiled.clear_cache()
        compiles.clear()
        env = make_env("Seasoning", seed=5)
        robot = env.robots[0].robot_model
        built.append((len(compiles), pickle.dumps(robot.mujoco_model), env.sim.model.get_xml()))
        env.close()
    assert len(list((tmp_path / "models").glob("*.mjb"))) == 1  # the Panda's own model
    assert [n for n, _, _ in built] == [2, 1]  # the scene and the robot; then the scene alone
    assert built[1][1] == built[0][1]  # loaded from disk == compiled by the first round
    assert built[1][2] == built[0][2] and 'offsamples="0"' in built[1][2]


def test_a_damaged_cache_file_is_compiled_again_and_replaced(
    tmp_path, monkeypatch: pytest.MonkeyPatch, caplog: pytest.LogCaptureFixture
) -> None:
    """A file cut short (a process killed mid-write cannot leave one: it writes a temporary
    name and renames) or overwritten with garbage is logged, compiled again and replaced; with
    the cache off nothing is written."""
    import logging

    monkeypatch.chdir(tmp_path)  # MuJoCo's warning on the bad file goes to ./MUJOCO_LOG.TXT
    monkeypatch.setenv(compiled.DISK_CACHE_ENV, str(tmp_path / "models"))
    compiled.clear_cache()
    make_env("ReachCube").close()
    make_env("ReachCube", robots="UR5e").close()
    files = sorted((tmp_path / "models").glob("*.mjb"))
    assert len(files) == 2  # each robot's own model
    whole = {f: f.read_bytes() for f in files}
    files[0].write_bytes(whole[files[0]][:100_000])
    files[1].write_bytes(b"not a model")
    compiled.clear_cache()
    with caplog.at_level(logging.WARNING, logger="robosuite_sa.envs.compiled"):
        make_env("ReachCube").close()
        make_env("ReachCube", robots="UR5e").close()
    assert sum("does not load" in r.getMessage() for r in caplog.records) == 2
    assert {f: f.read_bytes() for f in files} == whole  # replaced by the same compile
    assert not list((tmp_path / "models").glob(".*.tmp"))

    monkeypatch.setenv(compiled.DISK_CACHE_ENV, "off")
    assert compiled.disk_cache_dir() is None
    compiled.clear_cache()
    make_env("ReachCube").close()  # compiled, and nothing written anywhere
    assert sorted((tmp_path / "models").glob("*.mjb")) == files


def test_a_cache_that_cannot_be_written_only_costs_the_compile(
    tmp_path, monkeypatch: pytest.MonkeyPatch, caplog: pytest.LogCaptureFixture
) -> None:
    """A cache directory that cannot be made (here a file is in its place) or a write that
    fails (a full disk) leaves the env as it would be without the cache, and no file behind."""
    import errno
    import logging

    blocked = tmp_path / "models"
    blocked.write_text("a file, not a directory")
    monkeypatch.setenv(compiled.DISK_CACHE_ENV, str(blocked))
    compiled.clear_cache()
    with caplog.at_level(logging.DEBUG, logger="robosuite_sa.envs.compiled"):
        env = make_env("ReachCube")
    assert env.robots[0].robot_model.mujoco_model is not None
    env.close()
    assert any("could not write" in r.getMessage() for r in caplog.records)

    monkeypatch.setenv(compiled.DISK_CACHE_ENV, str(tmp_path / "full"))
    real_fdopen = compiled.os.fdopen

    class FullDisk:
        def __init__(self, fd: int, mode: str) -> None:
            self._file = real_fdopen(fd, mode)

        def __enter__(self):
            return self

        def __exit__(self, *exc: object) -> None:
            self._file.close()

        def write(self, data: object) -> int:
            raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(compiled.os, "fdopen", FullDisk)
    compiled.clear_cache()
    make_env("ReachCube").close()
    assert list((tmp_path / "full").iterdir()) == []  # no cut-short file, no temporary one
