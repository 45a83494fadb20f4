"""Moved to :mod:`robosuite_sa.render.context`; this name stays for the callers that import it."""

from robosuite_sa.render.context import (
    cheap_model_settings,
    cheap_scene_settings,
    release_offscreen_context,
    render,
    render_in_own_context,
)

__all__ = [
    "cheap_model_settings",
    "cheap_scene_settings",
    "release_offscreen_context",
    "render",
    "render_in_own_context",
]
