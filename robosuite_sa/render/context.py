"""robosuite's offscreen render context, handled so that frames stay right.

robosuite 1.5.2 gives each :class:`~robosuite.utils.binding_utils.MjSim` an offscreen
``MjRenderContext`` (an OpenGL context plus MuJoCo's ``MjrContext``) and renders into it without
making it current. Two of its habits break frames:

- A hard reset (robosuite's default) builds a new sim and a new context; the old context, kept
  alive by a reference cycle, is freed whenever the garbage collector runs (an ``import``
  is enough). Its ``__del__`` frees the old ``MjrContext`` in whatever GL context is current,
  which is the new one (the same object names, so it deletes the new framebuffers), and then
  releases the thread's current context. Later renders read noise or a stale buffer.
  :func:`release_offscreen_context` frees the old one at once, with its own context current,
  so that nothing is left for the garbage collector to do. For the contexts of other envs
  (robosuite's own, in the same process) importing the tasks (or making an ``EnvCamera``) makes
  ``MjRenderContext.__del__`` make its own GL context current before it frees the
  ``MjrContext`` (:func:`free_contexts_in_their_own`): a robosuite Lift env dropped while a task's
  context was current turned that task's next frames to noise.
- Nothing makes the context current before a render, so with two envs in a process one
  renders into the other's context: :func:`render_in_own_context` makes a sim's ``render``
  (which robosuite's camera observations call too) make its context current first, and
  :func:`render` does so for any sim.

The cheap settings (no multisampling, no reflections; about 3x cheaper on llvmpipe) are set
before robosuite creates its context: ``offsamples`` in the model (:func:`cheap_model_settings`),
the reflection flag on the scene of each new context (:func:`cheap_scene_settings`). For an
env that made its context otherwise (not a robosuite-sa task), :func:`use_cheap_settings` sets
both and rebuilds the context's ``MjrContext`` (:func:`rebuild_context`).
"""

from __future__ import annotations

import contextlib
import logging
import sys
import weakref
from typing import Any

import mujoco
import numpy as np
from numpy.typing import NDArray

__all__ = [
    "adopt_render_context",
    "carry_render_context",
    "cheap_model_settings",
    "cheap_scene_settings",
    "free_contexts_in_their_own",
    "offscreen_context",
    "rebuild_context",
    "release_current",
    "release_offscreen_context",
    "render",
    "render_in_own_context",
    "use_cheap_settings",
]

logger = logging.getLogger(__name__)


def _free_in_own_context(self: Any) -> None:
    """robosuite 1.5.2's ``MjRenderContext.__del__``, with the context's own GL context made
    current before its ``MjrContext`` is freed (robosuite frees it in whichever is current,
    deleting that context's framebuffers and textures, which have the same names). A context
    whose GL context is gone already keeps its objects (they went with it)."""
    con, gl_ctx = getattr(self, "con", None), getattr(self, "gl_ctx", None)
    if con is not None and gl_ctx is not None:
        try:
            gl_ctx.make_current()
        except Exception:  # freed already (release_offscreen_context): nothing of it to free
            pass
        else:
            con.free()
    if gl_ctx is not None:
        with contextlib.suppress(Exception):  # robosuite ignores a GLError here too
            gl_ctx.free()


def free_contexts_in_their_own() -> None:
    """Make robosuite's ``MjRenderContext.__del__`` :func:`_free_in_own_context` (once robosuite
    is imported: this module does not import it). The tasks' module and
    :class:`~robosuite_sa.render.EnvCamera` (for another env's frames) call it."""
    binding = sys.modules.get("robosuite.utils.binding_utils")
    if binding is not None and binding.MjRenderContext.__del__ is not _free_in_own_context:
        binding.MjRenderContext.__del__ = _free_in_own_context


free_contexts_in_their_own()


def cheap_model_settings(model: Any) -> None:
    """No multisampling in offscreen frames; call before the render context exists.

    Args:
        model: a ``mujoco.MjModel`` (or robosuite's wrapper of one).
    """
    raw = getattr(model, "_model", model)
    raw.vis.quality.offsamples = 0


def cheap_scene_settings(sim: Any) -> None:
    """Reflections off in the scene of ``sim``'s offscreen context, if it has one."""
    ctx = getattr(sim, "_render_context_offscreen", None)
    if ctx is not None:
        ctx.scn.flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = 0


def offscreen_context(sim: Any) -> Any:
    """``sim``'s offscreen ``MjRenderContext``, or None before robosuite made one."""
    return getattr(sim, "_render_context_offscreen", None)


def rebuild_context(sim: Any) -> None:
    """Rebuild the ``MjrContext`` of ``sim``'s offscreen context from the model's settings now.

    With the GL context current: a rebuild without it corrupts every later frame.
    """
    ctx = sim._render_context_offscreen
    ctx.gl_ctx.make_current()
    ctx.con.free()
    ctx._set_mujoco_context_and_buffers()


def use_cheap_settings(sim: Any) -> Any:
    """No multisampling and no reflections in ``sim``'s offscreen context; returns the context.

    The robosuite-sa tasks already build their model and context this way; for another env
    the context's ``MjrContext`` is rebuilt (:func:`rebuild_context`). Returns None (and does
    nothing) while the sim has no offscreen context.
    """
    ctx = offscreen_context(sim)
    if ctx is None:
        return None
    if sim.model.vis.quality.offsamples != 0:
        cheap_model_settings(sim.model)
        rebuild_context(sim)
        logger.debug("offscreen render context rebuilt with offsamples=0")
    cheap_scene_settings(sim)
    return ctx


def release_current(gl_ctx: Any) -> None:
    """Leave ``gl_ctx`` current nowhere on the calling thread, so another can make it current.

    EGL refuses a context current on another thread (``EGL_BAD_ACCESS``); GLFW's contexts
    are made on the main thread and may be used on another once released there. OSMesa has
    no such rule: nothing to do.
    """
    module = type(gl_ctx).__module__
    if "egl" in module:
        from robosuite.renderers.context import egl_context

        egl = egl_context.EGL
        egl.eglMakeCurrent(
            egl_context.EGL_DISPLAY, egl.EGL_NO_SURFACE, egl.EGL_NO_SURFACE, egl.EGL_NO_CONTEXT
        )
    elif "glfw" in module:
        import glfw

        glfw.make_context_current(None)


def adopt_render_context(ctx: Any, sim: Any) -> None:
    """Move the offscreen render context ``ctx`` onto ``sim`` (another model), keeping its GL
    context: the old model's ``MjrContext`` is freed and one for ``sim``'s model made.

    On the thread ``ctx``'s GL context may be current on.
    """
    ctx.gl_ctx.make_current()
    ctx.con.free()
    _move_context(ctx, sim)
    ctx.scn = mujoco.MjvScene(sim.model._model, maxgeom=ctx.scn.maxgeom)
    ctx._set_mujoco_context_and_buffers()


def _move_context(ctx: Any, sim: Any) -> None:
    """Point ``ctx`` at ``sim`` and ``sim`` at ``ctx``; the sim it served no longer has it."""
    old = ctx.sim
    ctx.sim, ctx.model, ctx.data = sim, sim.model, sim.data
    sim._render_context_offscreen = ctx
    if old is not sim and getattr(old, "_render_context_offscreen", None) is ctx:
        old._render_context_offscreen = None


def carry_render_context(old: Any, new: Any) -> bool:
    """Move ``old``'s offscreen render context onto ``new`` if both are copies of one compiled
    model (:mod:`robosuite_sa.envs.compiled`: the same meshes and textures), keeping its GL
    context, its ``MjrContext`` (whose making uploads every mesh and texture, about 1 s of a
    reset on llvmpipe), its scene and its options; True if it did. Otherwise nothing moves.
    """
    ctx = offscreen_context(old) if old is not None else None
    key = getattr(getattr(old, "model", None), "xml_key", None)
    if ctx is None or old is new or key is None or key != getattr(new.model, "xml_key", None):
        return False
    _move_context(ctx, new)
    return True


def release_offscreen_context(sim: Any) -> None:
    """Free ``sim``'s offscreen render context now, with its own GL context current.

    Afterwards the context's ``__del__`` (whenever the garbage collector runs it) finds nothing
    to free, so it cannot delete another context's objects or un-current it.
    """
    ctx = getattr(sim, "_render_context_offscreen", None) if sim is not None else None
    if ctx is None:
        return
    gl_ctx = getattr(ctx, "gl_ctx", None)
    if gl_ctx is not None:
        gl_ctx.make_current()
        ctx.con.free()  # resets the MjrContext to defaults: a second free does nothing
        gl_ctx.free()  # destroys the GL context and forgets it: a second free does nothing
    sim._render_context_offscreen = None
    logger.debug("released the offscreen render context of sim %#x", id(sim))


def render_in_own_context(sim: Any) -> None:
    """Make ``sim.render`` make the sim's offscreen context current before it renders.

    The replacement holds the sim weakly: a closure over the sim (or its bound ``render``),
    stored on the sim, is a reference cycle, and a sim in a cycle outlives its env's hard reset
    (which drops the old sim) until the garbage collector next runs a full collection: each
    reset left a kitchen model copy and its data behind, about 12 MB
    (``benchmarks/bench_reset_heap.py``).
    """
    plain_render = type(sim).render  # unbound: a bound method would hold the sim too
    ref = weakref.ref(sim)

    def render_current(*args: Any, **kwargs: Any) -> Any:
        this = ref()
        if this is None:
            raise RuntimeError("render on a sim that has been freed")
        ctx = this._render_context_offscreen
        if ctx is not None:
            ctx.gl_ctx.make_current()
        return plain_render(this, *args, **kwargs)

    sim.render = render_current


def render(sim: Any, camera: str, width: int, height: int) -> NDArray[np.uint8]:
    """An upright ``(height, width, 3)`` RGB frame of ``sim`` from ``camera``.

    Makes the sim's offscreen context current first: robosuite renders into whatever context
    is current, which after another env was made, or a context was freed, is not this one.
    The returned array is a fresh copy.
    """
    ctx = sim._render_context_offscreen
    ctx.gl_ctx.make_current()
    frame = sim.render(width=int(width), height=int(height), camera_name=camera)
    return np.ascontiguousarray(frame[::-1])
