"""Showing the robot's belief: the HUD drawn on frames, and writing frames to disk.

- :class:`BeliefOverlay` draws a :class:`HudState` (belief per goal, alpha, mode, phase) on
  an upright RGB frame, the paper's "interface"; :class:`OverlayStyle` sets its look.
- :func:`shows_interface` says in which modes the operator sees the belief.
- :class:`VideoRecorder` writes mp4 files; :func:`save_png` writes a still.
- :class:`EnvCamera` draws an env's camera upright and composites the HUD;
  :mod:`robosuite_sa.render.context` keeps robosuite's offscreen render context right.
"""

from robosuite_sa.render.camera import EnvCamera
from robosuite_sa.render.hud_state import HudState
from robosuite_sa.render.layout import GoalRowLayout, HudLayout, Rect
from robosuite_sa.render.modes import shows_interface
from robosuite_sa.render.overlay import BeliefOverlay
from robosuite_sa.render.style import OverlayStyle
from robosuite_sa.render.video import VideoRecorder, save_png

__all__ = [
    "BeliefOverlay",
    "EnvCamera",
    "GoalRowLayout",
    "HudLayout",
    "HudState",
    "OverlayStyle",
    "Rect",
    "VideoRecorder",
    "save_png",
    "shows_interface",
]
