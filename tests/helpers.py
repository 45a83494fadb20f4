"""Helpers shared by the tests (tests/ is on ``sys.path``: ``from helpers import make_env``).

The pygame fixture is in tests/conftest.py (``quit_pygame``); the marker guard in
tests/sim_guard.py.
"""

from __future__ import annotations

from typing import Any


def make_env(name: str, robots: Any = "Panda", **kwargs: Any) -> Any:
    """``robosuite.make(name, robots=robots, ...)`` headless: no viewer, no offscreen
    renderer and no camera observations unless ``kwargs`` ask for them.

    The robosuite-sa tasks are registered first. A test that calls it builds a MuJoCo model:
    mark it ``sim`` (and ``render`` if it asks for the offscreen renderer).
    """
    import robosuite

    import robosuite_sa  # noqa: F401  (registers the tasks)

    opts: dict[str, Any] = {
        "has_renderer": False,
        "has_offscreen_renderer": False,
        "use_camera_obs": False,
    }
    opts.update(kwargs)
    return robosuite.make(name, robots=robots, **opts)
