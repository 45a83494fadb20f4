"""robosuite-sa: shared autonomy with communication for robosuite.

Importing the package registers its tasks with robosuite (``Seasoning``, ``Drink``,
``Utensil``, ``ReachCube``), so that ``robosuite.make("Seasoning", robots="Panda")`` works:
at once if robosuite is already imported, else as soon as robosuite is. The package itself
does not import the simulator, so the assistance core (``robosuite_sa.assist``) can be used
without robosuite, mujoco or pygame; ``SharedAutonomyWrapper`` imports them on first use.
"""

from __future__ import annotations

import importlib
import importlib.util
import sys
from importlib.abc import Loader, MetaPathFinder
from importlib.machinery import ModuleSpec
from types import ModuleType
from typing import Any

from robosuite_sa.assist import MODES, AssistConfig, AssistStep, GoalSet, SharedAutonomy

__all__ = [
    "MODES",
    "AssistConfig",
    "AssistStep",
    "GoalSet",
    "SharedAutonomy",
    "SharedAutonomyWrapper",
]
__version__ = "0.1.0"


def _register_tasks() -> None:
    importlib.import_module("robosuite_sa.envs")  # registers the tasks with robosuite


class _RegisterAfterRobosuite(MetaPathFinder):
    """Registers the tasks right after ``import robosuite`` has finished."""

    def find_spec(self, fullname: str, path: Any = None, target: Any = None) -> ModuleSpec | None:
        if fullname != "robosuite":
            return None
        sys.meta_path.remove(self)  # once; and let the other finders find robosuite
        spec = importlib.util.find_spec("robosuite")
        if spec is None or spec.loader is None:
            return spec
        loader = spec.loader

        class _Loader(Loader):
            def create_module(self, spec: ModuleSpec) -> ModuleType | None:
                return loader.create_module(spec)

            def exec_module(self, module: ModuleType) -> None:
                loader.exec_module(module)
                _register_tasks()

        spec.loader = _Loader()
        return spec


if "robosuite" in sys.modules:
    _register_tasks()
elif not any(isinstance(f, _RegisterAfterRobosuite) for f in sys.meta_path):
    sys.meta_path.insert(0, _RegisterAfterRobosuite())


def __getattr__(name: str) -> Any:
    if name == "SharedAutonomyWrapper":
        from robosuite_sa.wrappers import SharedAutonomyWrapper

        return SharedAutonomyWrapper
    if name == "envs":
        return importlib.import_module("robosuite_sa.envs")
    raise AttributeError(f"module 'robosuite_sa' has no attribute {name!r}")
