"""Registration of the tasks with robosuite's environment registry.

robosuite's :class:`~robosuite.environments.base.EnvMeta` registers every subclass by class
name, intermediate bases included, and silently overwrites an existing entry on a clash.
:class:`SAEnvMeta` undoes that registration and registers instead only concrete classes
(those whose body does not set ``_abstract = True``), refusing a name robosuite already uses
for another class. Re-executing the same class definition (``importlib.reload``) replaces the
entry, so importing twice is harmless.

It is also an :class:`abc.ABCMeta`, so that the tasks' base declares its hooks with
:func:`abc.abstractmethod`: a class missing one is still registered (robosuite lists it) but
cannot be instantiated, and ``suite.make`` of it raises ``TypeError`` naming what is missing.
"""

from __future__ import annotations

from abc import ABCMeta
from typing import Any

from robosuite.environments.base import REGISTERED_ENVS, EnvMeta

from robosuite_sa.errors import RobosuiteSAError

__all__ = ["EnvNameClash", "SAEnvMeta", "registered_task_names"]

_MISSING = object()
_TASKS: dict[str, type] = {}


class EnvNameClash(RobosuiteSAError, RuntimeError):
    """A task's class name is already registered with robosuite for another class."""


def _same_definition(a: type, b: type) -> bool:
    return (a.__module__, a.__qualname__) == (b.__module__, b.__qualname__)


class SAEnvMeta(EnvMeta, ABCMeta):
    """robosuite's env metaclass, with explicit, clash-checked registration and abstract methods.

    A class whose own body sets ``_abstract = True`` is not registered (robosuite would have
    registered it); any other class is registered under its name unless that name already
    belongs to a different class, in which case :class:`EnvNameClash` is raised and robosuite's
    registry is left as it was.
    """

    def __new__(mcs, name: str, bases: tuple[type, ...], namespace: dict[str, Any]) -> type:
        previous = REGISTERED_ENVS.get(name, _MISSING)
        cls = super().__new__(mcs, name, bases, namespace)
        # Undo EnvMeta's unconditional (and possibly overwriting) registration.
        if previous is _MISSING:
            REGISTERED_ENVS.pop(name, None)
        else:
            REGISTERED_ENVS[name] = previous
        if namespace.get("_abstract", False):
            return cls
        if previous is not _MISSING and not _same_definition(previous, cls):
            raise EnvNameClash(
                f"cannot register environment {name!r}: robosuite already has "
                f"{previous.__module__}.{previous.__qualname__} under that name"
            )
        REGISTERED_ENVS[name] = cls
        _TASKS[name] = cls
        return cls


def registered_task_names() -> tuple[str, ...]:
    """Names of the environments this package registered with robosuite, sorted."""
    return tuple(sorted(_TASKS))
