"""The live window's machinery: snapshots drawn as render_frame draws the live state, frames
dropped rather than queued, a render thread's failure reported on the caller's thread.

The window is a stand-in that keeps what it is shown (the real one: tests/test_window.py).
"""

from __future__ import annotations

import threading
import time
from typing import Any

import numpy as np
import pytest
from helpers import make_env

from robosuite_sa import AssistConfig, SharedAutonomyWrapper
from robosuite_sa.errors import UnknownName
from robosuite_sa.render import live
from robosuite_sa.render.live import LiveView, LiveViewError, live_view, take_snapshot

pytestmark = [pytest.mark.sim, pytest.mark.render]

SIZE = 64
PUSH = np.array([0.0, -1.0, 0.6, 0.0, 0.0, 0.0, -1.0])  # the arm sweeps across the view


class KeptWindow:
    """A window that keeps every frame it is shown."""

    size = SIZE

    def __init__(self) -> None:
        self.frames: list[np.ndarray] = []

    def show(self, frame: np.ndarray) -> None:
        self.frames.append(frame.copy())


@pytest.fixture(scope="module")
def wrapper() -> Any:
    env = make_env("ReachCube", has_offscreen_renderer=True, ignore_done=True, layout=0)
    w = SharedAutonomyWrapper(env, AssistConfig.paper("communication"))  # HUD and markers
    w.reset()
    yield w
    env.close()


def test_a_snapshot_is_drawn_as_render_frame_draws_that_state(wrapper: Any) -> None:
    renderer = live.SnapshotRenderer(wrapper.sim.model._model)
    try:
        states = []
        for _ in range(6):
            wrapper.step(PUSH)
            snap = take_snapshot(wrapper.sim, wrapper.hud_state())
            states.append((snap, wrapper.render_frame("frontview", SIZE, SIZE)))
        # Drawn after the physics went on: each snapshot still shows its own instant.
        frames = [renderer.render(snap, "frontview", SIZE, SIZE) for snap, _ in states]
        for frame, (_, expected) in zip(frames, states, strict=True):
            np.testing.assert_array_equal(frame, expected)
        moved = np.abs(frames[0].astype(int) - frames[-1]).max(axis=-1) > 30
        assert moved.sum() > 20  # pixels: the frames differ where the arm moved
        # A hard reset builds a new model: its snapshot is drawn from a copy of that one.
        old_model = wrapper.sim.model._model
        wrapper.reset()
        assert wrapper.sim.model._model is not old_model
        snap = take_snapshot(wrapper.sim, wrapper.hud_state())
        expected = wrapper.render_frame("frontview", SIZE, SIZE)
        np.testing.assert_array_equal(renderer.render(snap, "frontview", SIZE, SIZE), expected)
    finally:
        renderer.free_gl()
        renderer.free_context()


def test_the_view_shows_the_newest_state_and_drops_what_it_cannot_draw(
    wrapper: Any, monkeypatch: pytest.MonkeyPatch
) -> None:
    real_render = live.SnapshotRenderer.render
    loop_done = threading.Event()

    def slow_render(self: Any, *args: Any) -> np.ndarray:
        # A renderer far slower than the loop, on any machine and under any load: it cannot
        # finish a frame until the loop has published all its states (a fixed sleep was not
        # slower than a step on a loaded machine, where a step took 220 ms).
        loop_done.wait(timeout=120)
        return real_render(self, *args)

    monkeypatch.setattr(live.SnapshotRenderer, "render", slow_render)
    window, shown = KeptWindow(), []
    with live_view(wrapper, window, camera="frontview", on_present=shown.append) as view:
        for _ in range(20):
            wrapper.step(PUSH)
            view.idle(time.perf_counter() + 0.005)
        loop_done.set()
        assert view.flush()
        stats = view.stats()
    assert stats.published == 21  # 20 idles and the flush
    assert stats.rendered < stats.published / 2  # the states it had no time for: dropped
    seqs = [frame.seq for frame in shown]
    assert seqs == sorted(set(seqs)) and seqs[-1] == 21  # never an older one after a newer
    assert stats.presented == len(window.frames) == len(shown)
    np.testing.assert_array_equal(window.frames[-1], wrapper.render_frame("frontview", SIZE, SIZE))
    assert shown[-1].sim_time == pytest.approx(wrapper.sim.data.time)


def test_a_failing_render_thread_is_reported_to_the_caller(
    wrapper: Any, monkeypatch: pytest.MonkeyPatch
) -> None:
    def broken(self: Any, *args: Any) -> np.ndarray:
        raise RuntimeError("no GL today")

    monkeypatch.setattr(live.SnapshotRenderer, "render", broken)
    view = live_view(wrapper, KeptWindow(), camera="frontview")
    try:
        with pytest.raises(LiveViewError, match="no GL today") as caught:
            for _ in range(100):  # the thread fails at the first snapshot
                view.idle(time.perf_counter() + 0.02)
        assert isinstance(caught.value.__cause__, RuntimeError)
    finally:
        view.close()
    assert "live-view" not in [thread.name for thread in threading.enumerate()]


def test_an_unknown_camera_lists_the_cameras(wrapper: Any) -> None:
    with pytest.raises(UnknownName, match="frontview"):
        LiveView(KeptWindow(), wrapper, camera="topview")
