"""The live window of the interactive apps, decoupled from the control loop.

The control loop (:func:`robosuite_sa.loop.run`) owns the physics, the assistance and the
input; it must keep the control rate whatever drawing costs (a 512x512 frame costs about
30 ms on a CPU, more than half of a 20 Hz period). :class:`LiveView` takes drawing off its
path:

1. Between two steps the loop calls :meth:`LiveView.idle`, which first **publishes** a
   snapshot of the state (:class:`Snapshot`: ``qpos``, ``qvel``, ``act``, the mocap bodies
   and the geoms' colours and sizes, which the belief markers change, plus what the HUD
   shows): copies of a few arrays, microseconds, taken while nothing steps.
2. A **render thread** draws the newest snapshot into a render-only copy of the model and
   data (:class:`SnapshotRenderer`: copy in, ``mj_forward``, render, HUD), so drawing never
   reads a state the physics is changing. MuJoCo releases the GIL while it renders, so the
   loop runs meanwhile.
3. The rest of :meth:`~LiveView.idle`, until the next step's deadline, **presents** each new
   frame in the window (a blit and a flip on the thread that owns the window, as SDL wants).

Both hand-overs hold one item: a newer snapshot replaces one not yet drawn, a newer frame one
not yet shown. Frames are dropped, never queued, so the window shows the latest state at
whatever rate the machine leaves, and a slow renderer never delays a step.

The render thread's GL context is made on the thread that makes the view (the window's:
GLFW makes contexts only there) and made current in the render thread; a new model (a hard
reset, a collection episode's XML reload) gets a new ``MjrContext`` in the same GL context.
"""

from __future__ import annotations

import copy
import logging
import os
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Generic, TypeVar

import mujoco
import numpy as np
from numpy.typing import NDArray

from robosuite_sa.checks import check_number
from robosuite_sa.errors import RobosuiteSAError, unknown_name
from robosuite_sa.render import context
from robosuite_sa.render.camera import MAX_FRAME_SIDE, MIN_FRAME_SIDE
from robosuite_sa.render.hud_state import HudState
from robosuite_sa.render.overlay import BeliefOverlay

__all__ = [
    "LiveStats",
    "LiveView",
    "LiveViewError",
    "ShownFrame",
    "Snapshot",
    "SnapshotRenderer",
    "leave_a_core_to_control",
    "live_view",
    "take_snapshot",
]

logger = logging.getLogger(__name__)

_T = TypeVar("_T")


class LiveViewError(RobosuiteSAError, RuntimeError):
    """The render thread failed; the message says how (its exception is the cause)."""


@dataclass(frozen=True, eq=False)
class Snapshot:
    """What the window needs of one instant: the state, copied, and what the HUD shows."""

    seq: int
    """1 for the first snapshot a view published, counting up."""
    model: Any
    """The live ``mujoco.MjModel`` the state belongs to (not a copy: a new one, after a hard
    reset, tells the renderer to copy it; it is never drawn from)."""
    sim_time: float
    qpos: NDArray[np.float64]
    qvel: NDArray[np.float64]
    act: NDArray[np.float64]
    mocap_pos: NDArray[np.float64]
    mocap_quat: NDArray[np.float64]
    geom_rgba: NDArray[np.float32]
    """The model's geom colours and sizes: the belief markers change them every step."""
    geom_size: NDArray[np.float64]
    hud: HudState | None
    taken_at: float
    """``time.perf_counter()`` when it was taken."""


def take_snapshot(sim: Any, hud: HudState | None, seq: int = 0) -> Snapshot:
    """A :class:`Snapshot` of robosuite's ``sim`` now (copies; call it between steps).

    Args:
        sim: a robosuite ``MjSim`` (``sim.model._model``, ``sim.data._data``).
        hud: what the HUD shows (kept: a :class:`HudState` holds a read-only copy of the
            belief), or None for no HUD.
        seq: the snapshot's number.
    """
    model, data = sim.model._model, sim.data._data
    return Snapshot(
        seq=seq,
        model=model,
        sim_time=float(data.time),
        qpos=data.qpos.copy(),
        qvel=data.qvel.copy(),
        act=data.act.copy(),
        mocap_pos=data.mocap_pos.copy(),
        mocap_quat=data.mocap_quat.copy(),
        geom_rgba=model.geom_rgba.copy(),
        geom_size=model.geom_size.copy(),
        hud=hud,
        taken_at=time.perf_counter(),
    )


class SnapshotRenderer:
    """Draws snapshots in a render-only copy of the model and data, with the HUD on top.

    The frames are those :meth:`~robosuite_sa.wrappers.SharedAutonomyWrapper.render_frame`
    gives for the same state: robosuite's own render context and the same cheap settings
    (no multisampling, no reflections) as :class:`~robosuite_sa.render.EnvCamera`.

    Made on one thread (its GL context is made there), used on one other at a time after
    :meth:`release` on the first (or on the same thread throughout).

    Args:
        model: the ``mujoco.MjModel`` to start from (copied).
        overlay: draws the HUD; None: a default :class:`~robosuite_sa.render.BeliefOverlay`.
        collision_mesh: show the collision geoms (robosuite's ``render_collision_mesh``).
        visual_mesh: show the visual geoms (robosuite's ``render_visual_mesh``).
    """

    def __init__(
        self,
        model: Any,
        *,
        overlay: BeliefOverlay | None = None,
        collision_mesh: bool = False,
        visual_mesh: bool = True,
    ) -> None:
        from robosuite.utils.binding_utils import MjRenderContextOffscreen

        self.overlay = overlay if overlay is not None else BeliefOverlay()
        self._source = model
        self._sim = self._copy_sim(model)
        self._ctx = MjRenderContextOffscreen(self._sim, device_id=-1)
        # The geom groups robosuite's env shows (MujocoEnv._reset_internal sets them on its
        # own context): collision meshes in group 0, visual ones in group 1.
        self._ctx.vopt.geomgroup[0] = int(collision_mesh)
        self._ctx.vopt.geomgroup[1] = int(visual_mesh)
        context.cheap_scene_settings(self._sim)

    @staticmethod
    def _copy_sim(model: Any) -> Any:
        from robosuite.utils.binding_utils import MjSim

        raw = copy.deepcopy(model)
        context.cheap_model_settings(raw)
        return MjSim(raw)

    def release(self) -> None:
        """Leave the GL context current nowhere on this thread (before another uses it)."""
        context.release_current(self._ctx.gl_ctx)

    def render(self, snap: Snapshot, camera: str, width: int, height: int) -> NDArray[np.uint8]:
        """The upright ``(height, width, 3)`` frame of ``snap`` from ``camera``, with its HUD.

        A snapshot of another model than the last (a hard reset) copies that model first.
        """
        if snap.model is not self._source:
            self._load(snap.model)
        m, d = self._sim.model._model, self._sim.data._data
        d.time = snap.sim_time
        d.qpos[:] = snap.qpos
        d.qvel[:] = snap.qvel
        d.act[:] = snap.act
        d.mocap_pos[:] = snap.mocap_pos
        d.mocap_quat[:] = snap.mocap_quat
        m.geom_rgba[:] = snap.geom_rgba
        m.geom_size[:] = snap.geom_size
        mujoco.mj_forward(m, d)
        ctx = self._ctx
        ctx.gl_ctx.make_current()
        # robosuite's MjSim.render would take a lock shared by every sim of the process:
        # this context is the render thread's own, so it renders without it.
        ctx.render(width=width, height=height, camera_id=self._sim.model.camera_name2id(camera))
        frame = np.ascontiguousarray(ctx.read_pixels(width, height)[::-1])
        if snap.hud is not None:
            self.overlay.draw_into(frame, snap.hud)
        return frame

    def _load(self, model: Any) -> None:
        """Copy ``model`` and move the render context onto the copy (same GL context)."""
        started = time.perf_counter()
        sim = self._copy_sim(model)
        context.adopt_render_context(self._ctx, sim)
        context.cheap_scene_settings(sim)
        self._sim, self._source = sim, model
        spent = time.perf_counter() - started
        logger.debug("live view: a new model, copied in %.0f ms", 1e3 * spent)

    def free_gl(self) -> None:
        """Free the MuJoCo GL objects (on the thread the context is current on) and release
        the context there."""
        self._ctx.gl_ctx.make_current()
        self._ctx.con.free()
        self.release()

    def free_context(self) -> None:
        """Destroy the GL context (on the thread that made it, after :meth:`free_gl`)."""
        self._ctx.gl_ctx.free()
        self._sim._render_context_offscreen = None


@dataclass(frozen=True)
class _Frame:
    seq: int
    pixels: NDArray[np.uint8]
    snapshot: Snapshot
    rendered_at: float


@dataclass(frozen=True)
class ShownFrame:
    """One frame the window showed, as :class:`LiveView` reports it to ``on_present``."""

    seq: int
    """The snapshot's number."""
    sim_time: float
    """The simulation time of the state it shows."""
    taken_at: float
    """``time.perf_counter()`` when its state was taken."""
    shown_at: float
    """``time.perf_counter()`` right after the flip."""


@dataclass(frozen=True)
class LiveStats:
    """What a :class:`LiveView` did so far."""

    published: int
    """Snapshots taken."""
    rendered: int
    """Frames drawn; ``published - rendered`` snapshots were replaced before being drawn."""
    presented: int
    """Frames shown; ``rendered - presented`` were replaced before being shown."""
    render_s: float
    """Mean seconds the render thread spent on a frame."""
    present_s: float
    """Mean seconds a blit and flip took."""
    shown_span_s: float
    """Seconds from the first frame shown to the last."""

    @property
    def display_fps(self) -> float:
        """Frames shown per second (0 before two were shown)."""
        if self.presented < 2 or self.shown_span_s <= 0:
            return 0.0
        return (self.presented - 1) / self.shown_span_s


class _Latest(Generic[_T]):
    """A hand-over of one item: a newer item replaces one not yet taken."""

    def __init__(self) -> None:
        self._cond = threading.Condition()
        self._item: _T | None = None
        self._seq = 0

    def put(self, item: _T, seq: int) -> None:
        with self._cond:
            self._item, self._seq = item, seq
            self._cond.notify_all()

    def newer(self, than: int, timeout: float) -> _T | None:
        """The item if its number is above ``than``, waiting up to ``timeout`` s for one."""
        with self._cond:
            if self._seq <= than and timeout > 0:
                self._cond.wait_for(lambda: self._seq > than, timeout)
            return self._item if self._seq > than else None

    def wake(self) -> None:
        with self._cond:
            self._cond.notify_all()


class LiveView:
    """A window that shows the latest state of an env, drawn off the control loop's thread.

    Call :meth:`idle` between control steps (``loop.run(..., idle=view.idle)``): it
    publishes the state and shows new frames until the deadline it is given. See the module
    docstring for the design.

    Args:
        window: shows the frames (:class:`~robosuite_sa.render.window.Window`, or anything
            with ``size`` and ``show(frame)``).
        env: a robosuite env or wrapper (its ``sim`` is read at every publish: a hard reset
            makes a new one).
        camera: the camera to show.
        hud: what the HUD shows, called at every publish; None: no HUD.
        overlay: draws the HUD (None: a default :class:`~robosuite_sa.render.BeliefOverlay`);
            the view's own, since an overlay is not thread-safe.
        on_present: called on the window's thread after every frame shown.

    Raises:
        UnknownName: for a camera the model does not have.
        InvalidConfig: for a window size out of [16, 4096].
    """

    def __init__(
        self,
        window: Any,
        env: Any,
        *,
        camera: str,
        hud: Callable[[], HudState] | None = None,
        overlay: BeliefOverlay | None = None,
        on_present: Callable[[ShownFrame], None] | None = None,
    ) -> None:
        self.window = window
        self.size = int(window.size)
        check_number("window size", self.size, MIN_FRAME_SIDE, MAX_FRAME_SIDE)
        self._env = env
        cameras = tuple(env.sim.model.camera_names)
        if camera not in cameras:
            raise unknown_name("camera", camera, cameras)
        self.camera = camera
        self._hud = hud
        self.on_present = on_present
        self._renderer = SnapshotRenderer(
            env.sim.model._model,
            overlay=overlay,
            collision_mesh=bool(getattr(env, "render_collision_mesh", False)),
            visual_mesh=bool(getattr(env, "render_visual_mesh", True)),
        )
        self._renderer.release()  # made here, drawn with in the render thread
        self._snapshots: _Latest[Snapshot] = _Latest()
        self._frames: _Latest[_Frame] = _Latest()
        self._published = self._rendered = self._presented = 0
        self._render_total = self._present_total = 0.0
        self._present_cost = 0.002  # s; the running estimate of a blit and flip
        self._first_shown: float | None = None
        self._last_shown = 0.0
        self._shown_seq = 0
        self._error: BaseException | None = None
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._render_loop, name="live-view", daemon=True)
        self._thread.start()

    # ------------------------------------------------------------------ control thread
    def publish(self) -> int:
        """Snapshot the env's state now for the render thread; returns its number."""
        self._raise_if_failed()
        self._published += 1
        hud = self._hud() if self._hud is not None else None
        self._snapshots.put(take_snapshot(self._env.sim, hud, self._published), self._published)
        return self._published

    def idle(self, until: float) -> None:
        """Publish the state, then show new frames until ``until`` (``time.perf_counter()``).

        Returns by ``until``: a frame is shown only while the time left exceeds what showing
        one costs. With no time left (an unpaced loop, or one running behind) it shows the
        newest frame if one is ready and returns, so the window never freezes. The pacing
        of :func:`robosuite_sa.loop.run` calls it between steps.

        Raises:
            LiveViewError: if the render thread failed.
        """
        self.publish()
        if until <= time.perf_counter():
            frame = self._frames.newer(self._shown_seq, 0.0)
            if frame is not None:
                self._show(frame)
            return
        self._present_until(until)
        left = until - time.perf_counter()
        if left > 0:
            time.sleep(left)

    def flush(self, timeout: float = 5.0) -> bool:
        """Publish the state and show it, waiting up to ``timeout`` s for its frame (the end
        of an episode or a run: the window keeps its last state). Returns whether it was
        shown.

        Raises:
            LiveViewError: if the render thread failed.
        """
        seq = self.publish()
        deadline = time.perf_counter() + timeout
        while self._shown_seq < seq:
            self._raise_if_failed()
            left = deadline - time.perf_counter()
            if left <= 0:
                return False
            frame = self._frames.newer(self._shown_seq, min(left, 0.1))
            if frame is not None:
                self._show(frame)
        return True

    def stats(self) -> LiveStats:
        """Counts and mean costs so far."""
        span = 0.0 if self._first_shown is None else self._last_shown - self._first_shown
        return LiveStats(
            published=self._published,
            rendered=self._rendered,
            presented=self._presented,
            render_s=self._render_total / max(self._rendered, 1),
            present_s=self._present_total / max(self._presented, 1),
            shown_span_s=span,
        )

    def close(self) -> None:
        """Stop the render thread and free its GL context (the window stays open)."""
        if self._thread.is_alive():
            self._stop.set()
            self._snapshots.wake()
            self._thread.join()
        if self._renderer is not None:
            self._renderer.free_context()
            self._renderer = None  # type: ignore[assignment]

    def __enter__(self) -> LiveView:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def _present_until(self, until: float) -> None:
        while True:
            self._raise_if_failed()
            left = until - time.perf_counter() - self._present_cost
            if left <= 0:
                return
            frame = self._frames.newer(self._shown_seq, left)
            if frame is None:
                return
            self._show(frame)

    def _show(self, frame: _Frame) -> None:
        started = time.perf_counter()
        self.window.show(frame.pixels)
        shown = time.perf_counter()
        cost = shown - started
        self._present_total += cost
        # The estimate leans to the slow side: a late flip would delay the next step.
        self._present_cost = max(cost, 0.8 * self._present_cost + 0.2 * cost)
        self._presented += 1
        self._shown_seq = frame.seq
        if self._first_shown is None:
            self._first_shown = shown
        self._last_shown = shown
        if self.on_present is not None:
            snap = frame.snapshot
            self.on_present(ShownFrame(frame.seq, snap.sim_time, snap.taken_at, shown))

    def _raise_if_failed(self) -> None:
        if self._error is not None:
            raise LiveViewError(
                f"the live view's render thread failed: {self._error!r}"
            ) from self._error

    # ------------------------------------------------------------------ render thread
    def _render_loop(self) -> None:
        _lower_priority()
        renderer, drawn = self._renderer, 0
        try:
            while not self._stop.is_set():
                snap = self._snapshots.newer(drawn, 0.1)
                if snap is None or self._stop.is_set():
                    continue
                started = time.perf_counter()
                pixels = renderer.render(snap, self.camera, self.size, self.size)
                done = time.perf_counter()
                self._render_total += done - started
                self._rendered += 1
                drawn = snap.seq
                self._frames.put(_Frame(snap.seq, pixels, snap, done), snap.seq)
        except BaseException as exc:  # reported on the window's thread at its next call
            logger.error("live view: the render thread failed: %r", exc)
            self._error = exc
            self._frames.wake()
        finally:
            try:
                renderer.free_gl()
            except Exception as exc:  # a broken GL context: the first error is the one to see
                logger.debug("live view: freeing the render context failed: %r", exc)


def _lower_priority() -> None:
    """Give the calling thread a lower scheduling priority (Linux: nice is per thread).

    When the machine is short of CPU, the control loop's thread then wins over drawing: a
    dropped frame costs the operator less than a late control step.
    """
    if not hasattr(os, "setpriority"):
        return
    try:
        os.setpriority(os.PRIO_PROCESS, threading.get_native_id(), _RENDER_NICE)
    except OSError:  # not allowed here: drawing keeps the process's priority
        logger.debug("live view: could not lower the render thread's priority")


_RENDER_NICE = 5
"""How much nicer the render thread is than the control loop's."""


#: Mesa's CPU renderer (llvmpipe) reads its thread count from this variable when it makes its
#: first GL context; unset, it draws with as many threads as there are cores.
RENDER_THREADS_VAR = "LP_NUM_THREADS"


def leave_a_core_to_control() -> None:
    """Call before a live app makes its first GL context (before its env): Mesa's CPU renderer
    then draws with one thread fewer than there are cores, so that drawing the kitchen never
    takes the core the control loop needs. On the 2-core machine this raised the control steps
    on time at 512x512 from 59 % to 85 %, idle (``benchmarks/bench_realtime.py``). A value the user
    set is kept; a GPU driver ignores the variable.
    """
    threads = max(1, (os.cpu_count() or 2) - 1)
    if os.environ.setdefault(RENDER_THREADS_VAR, str(threads)) == str(threads):
        logger.debug("%s=%d: drawing leaves a core to control", RENDER_THREADS_VAR, threads)


def live_view(
    wrapper: Any,
    window: Any,
    *,
    camera: str,
    overlay: BeliefOverlay | None = None,
    on_present: Callable[[ShownFrame], None] | None = None,
) -> LiveView:
    """The :class:`LiveView` of a :class:`~robosuite_sa.wrappers.SharedAutonomyWrapper`: its
    env's camera with the belief HUD in the modes that show it, as ``render_frame`` draws it.
    """
    return LiveView(
        window,
        wrapper,
        camera=camera,
        hud=wrapper.hud_state if wrapper.config.shows_belief else None,
        overlay=overlay,
        on_present=on_present,
    )
