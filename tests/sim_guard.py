"""Keeps the markers true: a test not marked ``sim`` builds no MuJoCo model, and a test not
marked ``render`` opens no MuJoCo render context.

tests/conftest.py installs :func:`patches` around every test (its fixtures included, even
module- and session-scoped ones it sets up) and sets :data:`NO_SIM` / :data:`NO_RENDER`, so
that ``tests/_sim_guard_site/sitecustomize.py`` installs them in the Python processes the
test starts too. A refused call raises :class:`UnmarkedSimulation` naming the test and the
marker to add; ``python -m pytest -m "not sim"`` then never builds a model.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

#: Environment variables naming the running test when it lacks the marker.
NO_SIM = "ROBOSUITE_SA_TEST_NO_SIM"
NO_RENDER = "ROBOSUITE_SA_TEST_NO_RENDER"

#: The ways MuJoCo builds a model (robosuite's MjSim and every loader go through them).
MODEL_BUILDERS = ("from_xml_string", "from_xml_path", "from_binary_path")


class UnmarkedSimulation(RuntimeError):
    """A test built a model (or a render context) without the marker that says so."""


def _refuse(test: str, what: str, marker: str) -> Callable[..., Any]:
    def refuse(*args: Any, **kwargs: Any) -> Any:
        raise UnmarkedSimulation(
            f"{test} {what} but is not marked {marker}: mark it @pytest.mark.{marker} "
            f'(tests/sim_guard.py keeps `-m "not {marker}"` free of it)'
        )

    return refuse


def patches(mujoco: Any, *, sim: bool, render: bool, test: str) -> list[tuple[Any, str, Any]]:
    """``(target, attribute, replacement)`` for what a test without ``sim`` / ``render`` may
    not call."""
    out: list[tuple[Any, str, Any]] = []
    if not sim:
        for name in MODEL_BUILDERS:
            refuse = _refuse(test, f"built a MuJoCo model (mujoco.MjModel.{name})", "sim")
            out.append((mujoco.MjModel, name, staticmethod(refuse)))
    if not render:
        refuse = _refuse(test, "opened a MuJoCo render context (mujoco.MjrContext)", "render")
        out += [(mujoco, "MjrContext", refuse), (mujoco._render, "MjrContext", refuse)]
    return out


def install(mujoco: Any, *, sim: bool, render: bool, test: str) -> Callable[[], None]:
    """Apply :func:`patches`; returns the function that undoes them."""
    saved = []
    for target, name, value in patches(mujoco, sim=sim, render=render, test=test):
        saved.append((target, name, target.__dict__[name]))
        setattr(target, name, value)

    def undo() -> None:
        for target, name, value in reversed(saved):
            setattr(target, name, value)

    return undo
