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


def journal_entry(participant: int = 0, mode: str = "teleop", **row: Any) -> dict[str, Any]:
    """A study journal record (one line of ``episodes.jsonl``) of the shape
    :func:`robosuite_sa.study.journal.check_entry` accepts; ``row`` overrides its values."""
    import json

    from robosuite_sa.study.journal import ROW_FIELDS

    example = {"int": 3, "float": 0.5, "bool": True, "str": "x"}
    values = {name: example[kind] for name, kind in ROW_FIELDS.items()}
    values.update(participant=participant, condition="ReachCube/0", mode=mode, task="ReachCube")
    values.update(row)
    return {
        "key": json.dumps(["study1", participant, "ReachCube/0", mode]),
        "seeds": [values["env_seed"], values["operator_seed"]],
        "row": values,
        "magnitude": [0.25, 0.5],
    }
