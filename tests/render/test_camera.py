"""EnvCamera: an env's camera drawn upright in the cheap settings, with the HUD composited."""

from __future__ import annotations

from typing import Any

import mujoco
import numpy as np
import pytest
import robosuite as suite

import robosuite_sa  # noqa: F401  (registers the tasks)
from robosuite_sa import AssistConfig, SharedAutonomyWrapper
from robosuite_sa.errors import InvalidConfig
from robosuite_sa.render import BeliefOverlay, EnvCamera, HudState

pytestmark = [pytest.mark.sim, pytest.mark.render]

OPTS = {"has_renderer": False, "use_camera_obs": False}


@pytest.fixture(scope="module")
def wrapper() -> Any:
    env = suite.make("ReachCube", robots="Panda", has_offscreen_renderer=True, seed=3, **OPTS)
    w = SharedAutonomyWrapper(env, AssistConfig.paper("aligned"))
    w.reset()
    yield w
    env.close()


def _hud() -> HudState:
    return HudState(
        goal_names=("red", "blue", "green"), belief=(0.2, 0.3, 0.5), alpha=0.4, mode="aligned"
    )


def test_the_frame_is_the_wrappers_and_a_still_scene_gives_it_twice(wrapper: Any) -> None:
    camera = EnvCamera(wrapper.env)
    first = camera.frame("frontview", 64, 48)
    assert first.shape == (48, 64, 3) and first.dtype == np.uint8
    assert first.std() > 5  # a scene, not a blank buffer
    np.testing.assert_array_equal(camera.frame("frontview", 64, 48), first)
    np.testing.assert_array_equal(wrapper.render_frame("frontview", 64, 48, overlay=False), first)


def test_the_hud_changes_only_its_panel(wrapper: Any) -> None:
    camera = EnvCamera(wrapper.env, overlay=BeliefOverlay())
    plain = camera.frame("frontview", 96, 96)
    with_hud = camera.frame("frontview", 96, 96, hud=_hud())
    panel = camera.overlay.layout(plain.shape, _hud()).panel
    outside = np.ones(plain.shape[:2], bool)
    outside[panel.slices] = False
    np.testing.assert_array_equal(with_hud[outside], plain[outside])
    assert np.abs(with_hud[panel.slices].astype(int) - plain[panel.slices]).sum() > 0
    # A function giving the state draws the same HUD as the state itself.
    np.testing.assert_array_equal(camera.frame("frontview", 96, 96, hud=_hud), with_hud)


def test_bad_requests_say_what_is_allowed(wrapper: Any) -> None:
    camera = EnvCamera(wrapper.env)
    with pytest.raises(ValueError, match=r"unknown camera .topview.; allowed: .*frontview"):
        camera.frame("topview")
    with pytest.raises(InvalidConfig, match=r"`width` must be in the range \[16, 4096\]"):
        camera.frame("frontview", 8, 64)
    with pytest.raises(InvalidConfig, match=r"`height` must be a finite number in the range"):
        camera.frame("frontview", 64, "tall")  # type: ignore[arg-type]
    blind = suite.make("ReachCube", robots="Panda", has_offscreen_renderer=False, **OPTS)
    try:
        with pytest.raises(InvalidConfig, match="has_offscreen_renderer=True"):
            EnvCamera(blind).frame()
    finally:
        blind.close()


@pytest.mark.parametrize("cheap", [True, False], ids=["cheap", "own-settings"])
def test_another_envs_context_is_made_cheap_only_when_asked(cheap: bool) -> None:
    env = suite.make("Lift", robots="Panda", has_offscreen_renderer=True, **OPTS)
    try:
        env.reset()
        own = int(env.sim.model.vis.quality.offsamples)
        assert own > 0  # robosuite's default multisampling
        frame = EnvCamera(env, cheap=cheap).frame("frontview", 32, 32)
        assert frame.std() > 5
        ctx = env.sim._render_context_offscreen
        reflection = int(ctx.scn.flags[mujoco.mjtRndFlag.mjRND_REFLECTION])
        if cheap:
            assert (env.sim.model.vis.quality.offsamples, reflection) == (0, 0)
        else:
            assert env.sim.model.vis.quality.offsamples == own
            assert reflection == 1
    finally:
        env.close()


def test_a_dropped_robosuite_env_leaves_the_tasks_frames_as_they_were(wrapper: Any) -> None:
    """robosuite frees a garbage-collected context in whichever GL context is current: with
    the task's current, that deleted the task's framebuffers (every later frame was noise,
    9182 of 9216 values wrong). It is freed in its own context now."""
    import gc

    from robosuite_sa.render.context import render

    before = render(wrapper.env.sim, "frontview", 64, 48)
    lift = suite.make("Lift", robots="Panda", has_offscreen_renderer=True, **OPTS)
    lift.reset()
    lift.sim.render(width=32, height=32, camera_name="frontview")
    render(wrapper.env.sim, "frontview", 64, 48)  # the task's context is current now
    lift.sim._render_context_offscreen = None  # left to the garbage collector, as in a reset
    del lift
    gc.collect()
    np.testing.assert_array_equal(render(wrapper.env.sim, "frontview", 64, 48), before)
