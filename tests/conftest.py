"""Headless test environment, set before anything imports robosuite or pygame."""

import atexit
import os
import shutil
import tempfile

# robosuite forces EGL on Linux unless osmesa/glx is set; Mesa's EGL renders on the CPU.
os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")
# robosuite.devices imports pynput, which needs an X display unless told otherwise.
os.environ.setdefault("PYNPUT_BACKEND", "dummy")

# The render tests share tests/frame_reference.py (reference frames from a fresh process).
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))

# A shell starts background jobs with SIGINT ignored, and Python then installs no
# KeyboardInterrupt handler, in this process or in the apps it starts: the Ctrl-C tests would
# test the shell, not the apps. Restore Python's default (an exec'd child gets SIG_DFL back).
import signal

if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
    signal.signal(signal.SIGINT, signal.default_int_handler)

# The shared fixtures and the marker guard.
from collections.abc import Iterator

import pytest
import sim_guard

# Compiled models kept between processes (envs/compiled.py) in a directory of this run's own,
# shared by its workers and the apps the tests start, and removed at the end: a run starts
# from no cache, as CI and a new user do, and leaves nothing in the user's ~/.cache.
if "ROBOSUITE_SA_MODEL_CACHE" not in os.environ:
    _models = tempfile.mkdtemp(prefix="robosuite-sa-test-models-")
    os.environ["ROBOSUITE_SA_MODEL_CACHE"] = _models
    atexit.register(shutil.rmtree, _models, ignore_errors=True)

# Transparent huge pages for glibc's large allocations, in the workers (pytest-xdist starts them
# after this file is read, with this environment) and in the apps the tests start. Every hard
# reset copies the compiled scene (60 MB, envs/compiled.py) into a fresh mmap; in 4 KiB pages that
# is 15,000 page faults, about 40 ms of kernel time a reset, and the suite resets 500 times. With
# 2 MiB pages a reset's kernel time is about 4 ms. It changes where memory comes from, not what
# is computed (benchmarks/bench_reset_heap.py measures both). glibc reads it at start-up only.
_TUNABLE = "glibc.malloc.hugetlb=1"
_tunables = os.environ.get("GLIBC_TUNABLES", "")
if "glibc.malloc.hugetlb" not in _tunables:
    os.environ["GLIBC_TUNABLES"] = f"{_tunables}:{_TUNABLE}" if _tunables else _TUNABLE

_GUARD_SITE = str(Path(__file__).parent / "_sim_guard_site")


@pytest.fixture
def quit_pygame() -> Iterator[None]:
    """Shut SDL down after the test, so no virtual pad, window or event leaks into the next
    one (a module uses it with ``pytestmark = pytest.mark.usefixtures("quit_pygame")``)."""
    yield
    import pygame

    pygame.quit()


#: Fixtures (in tests/*/conftest.py) that build a MuJoCo model: a test that requests one is
#: marked ``sim`` here, before ``-m`` deselects, so their many users need not each say so.
SIM_FIXTURES = frozenset({"lift_env", "make_lift", "reach_env", "sim_collection", "playback_env"})


@pytest.hookimpl(tryfirst=True)
def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    for item in items:
        if SIM_FIXTURES & set(getattr(item, "fixturenames", ())):
            item.add_marker(pytest.mark.sim)
    rank = {m: i for i, m in enumerate(SLOW_FIRST)}  # a stable sort: modules stay whole
    items.sort(key=lambda item: rank.get(item.nodeid.split("::", 1)[0], len(rank)))


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_protocol(item: pytest.Item, nextitem: pytest.Item | None) -> Iterator[None]:
    """Around a test and its fixtures' setup and teardown: without the ``sim`` marker building
    a MuJoCo model fails, without ``render`` opening a render context does, here and in the
    Python processes the test starts (tests/sim_guard.py)."""
    sim = item.get_closest_marker("sim") is not None
    render = item.get_closest_marker("render") is not None
    if sim and render:
        yield
        return
    import mujoco

    undo = sim_guard.install(mujoco, sim=sim, render=render, test=item.nodeid)
    saved = {k: os.environ.get(k) for k in (sim_guard.NO_SIM, sim_guard.NO_RENDER, "PYTHONPATH")}
    if not sim:
        os.environ[sim_guard.NO_SIM] = item.nodeid
    if not render:
        os.environ[sim_guard.NO_RENDER] = item.nodeid
    os.environ["PYTHONPATH"] = os.pathsep.join(p for p in (_GUARD_SITE, saved["PYTHONPATH"]) if p)
    try:
        yield
    finally:
        undo()
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


#: The modules that take longest (``--durations``): collected first, so that under
#: pytest-xdist they go to the workers first and no worker is left with one of them at the end
#: while the other idles. Order only; a module not listed runs after these.
SLOW_FIRST = (
    "tests/online/test_browser_crowd.py",
    "tests/online/test_browser.py",
    "tests/study/test_study_durable.py",
    "tests/faults/test_killed_study.py",
    "tests/session/test_session_sim.py",
    "tests/session/test_resume.py",
    "tests/session/test_fit_sessions.py",
    "tests/collection/test_export_faults.py",
    "tests/collection/test_lerobot_export.py",
    "tests/operators/test_simulated.py",
    "tests/wrappers/test_render_frames.py",
    "tests/wrappers/test_approach_targets.py",
    "tests/collection/test_recovery.py",
    "tests/study/test_assistance_helps.py",
    "tests/envs/test_robots.py",
    "tests/wrappers/test_shared_autonomy_wrapper.py",
    "tests/test_window.py",
    "tests/collection/test_collect_sim.py",
    "tests/envs/test_env_tasks.py",
    "tests/envs/test_task_state.py",
    "tests/scripts/test_demo.py",
)

#: Modules that share an expensive session-scoped fixture run on one worker, as one unit.
SAME_WORKER = {
    "tests/session/test_session_sim.py": "two_sessions",
    "tests/session/test_resume.py": "two_sessions",
    "tests/session/test_fit_sessions.py": "two_sessions",
    # torch (and lerobot) imported once, the session's sim_collection recorded once
    "tests/collection/test_export_faults.py": "exports",
    "tests/collection/test_lerobot_export.py": "exports",
    # Ray's modules imported and the study's envs built once
    "tests/study/test_study_durable.py": "killed_studies",
    "tests/faults/test_killed_study.py": "killed_studies",
}


@pytest.hookimpl(optionalhook=True)  # -p no:xdist: no such hook, and none is needed
def pytest_xdist_make_scheduler(config: pytest.Config, log: object) -> object:
    """Under pytest-xdist (``make test``) each worker runs whole modules, so their module- and
    session-scoped envs are built once per worker, not once per test; in collection order."""
    from xdist.scheduler import LoadScopeScheduling

    class ByModule(LoadScopeScheduling):
        def _split_scope(self, nodeid: str) -> str:
            module = nodeid.split("::", 1)[0]
            return SAME_WORKER.get(module, module)

    config.option.loadscopereorder = False
    return ByModule(config, log)
