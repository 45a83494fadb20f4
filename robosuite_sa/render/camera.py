"""How an env's camera is drawn: upright, in the cheap settings, with the belief HUD on top.

:class:`EnvCamera` is what :meth:`~robosuite_sa.wrappers.SharedAutonomyWrapper.render_frame`
asks for a frame: it checks the request against the env, sets the cheap render settings once
per offscreen context (:func:`~robosuite_sa.render.context.use_cheap_settings`), renders in
the sim's own GL context (:func:`~robosuite_sa.render.context.render`) and composites the HUD
(:meth:`~robosuite_sa.render.BeliefOverlay.draw_into`) when given one.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import NDArray

from robosuite_sa.checks import check_number
from robosuite_sa.errors import InvalidConfig, unknown_name
from robosuite_sa.render import context
from robosuite_sa.render.overlay import BeliefOverlay, HudState

__all__ = ["MAX_FRAME_SIDE", "MIN_FRAME_SIDE", "EnvCamera"]

MIN_FRAME_SIDE = 16
"""Smallest width or height of a frame, in pixels."""
MAX_FRAME_SIDE = 4096
"""Largest width or height of a frame, in pixels."""


class EnvCamera:
    """Upright RGB frames of one robosuite env's cameras.

    Args:
        env: a robosuite env (not a wrapper) made with ``has_offscreen_renderer=True``.
        overlay: draws the HUD on frames asked for with one; None: a default
            :class:`~robosuite_sa.render.BeliefOverlay`, made at the first such frame.
        cheap: no multisampling and no reflections, about 3x cheaper on llvmpipe (docs/design.md);
            False keeps the env's own settings.

    Attributes:
        overlay: the overlay the HUD is drawn with (None until one is needed or given).
    """

    def __init__(
        self, env: Any, *, overlay: BeliefOverlay | None = None, cheap: bool = True
    ) -> None:
        context.free_contexts_in_their_own()  # robosuite is imported by now (the env)
        self._env = env
        self.overlay = overlay
        self._cheap = cheap
        self._cheap_context: Any = None  # the context the cheap settings were set on

    def frame(
        self,
        camera: str = "frontview",
        width: int = 256,
        height: int = 256,
        *,
        hud: HudState | Callable[[], HudState] | None = None,
    ) -> NDArray[np.uint8]:
        """The image of ``camera`` now, ``(height, width, 3)`` uint8, upright, a fresh array.

        Args:
            camera: one of the model's cameras.
            width: in pixels, in [16, 4096].
            height: in pixels, in [16, 4096].
            hud: what the HUD shows (or a function returning it, called once the scene is
                drawn), composited onto the frame by :attr:`overlay`; None: no HUD.

        Raises:
            InvalidConfig: if the env was made without ``has_offscreen_renderer=True``, or for
                a size out of [16, 4096].
            UnknownName: for a camera the model does not have, listing those it has.
        """
        env = self._env
        if not getattr(env, "has_offscreen_renderer", False):
            raise InvalidConfig(
                "render_frame() needs the env made with has_offscreen_renderer=True"
            )
        for name, value in (("width", width), ("height", height)):
            check_number(name, value, MIN_FRAME_SIDE, MAX_FRAME_SIDE)
        cameras = tuple(env.sim.model.camera_names)
        if camera not in cameras:
            raise unknown_name("camera", camera, cameras)
        if self._cheap and context.offscreen_context(env.sim) is not self._cheap_context:
            self._cheap_context = context.use_cheap_settings(env.sim)
        frame = context.render(env.sim, camera, int(width), int(height))
        if hud is not None:
            state = hud() if callable(hud) else hud
            if self.overlay is None:
                self.overlay = BeliefOverlay()
            self.overlay.draw_into(frame, state)
        return frame
