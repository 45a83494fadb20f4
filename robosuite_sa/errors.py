"""The package's own exception types.

Every one of them is also a :class:`ValueError` (or :class:`KeyError` for unknown names), so
callers that catch the built-in types keep working, while callers that want to tell the
package's errors apart can catch :class:`RobosuiteSAError`.
"""

from __future__ import annotations

__all__ = [
    "InvalidConfig",
    "InvalidInput",
    "RobosuiteSAError",
    "UnknownName",
    "unknown_name",
]


class RobosuiteSAError(Exception):
    """Base class of every error raised on purpose by robosuite-sa."""


class InvalidConfig(RobosuiteSAError, ValueError):
    """A configuration value is out of its allowed range or of the wrong kind."""


class InvalidInput(RobosuiteSAError, ValueError):
    """An array argument has the wrong shape or holds NaN or inf."""


class UnknownName(RobosuiteSAError, ValueError):
    """A name (task, mode, robot, camera, profile, ...) is not one of the allowed ones."""


def unknown_name(kind: str, name: object, allowed: list[str] | tuple[str, ...]) -> UnknownName:
    """Build an :class:`UnknownName` whose message lists the allowed values."""
    return UnknownName(f"unknown {kind} {name!r}; allowed: {', '.join(map(str, allowed))}")
