"""The package's own exception types.

Every one of them is also a :class:`ValueError` (or :class:`KeyError` for unknown names), so
callers that catch the built-in types keep working, while callers that want to tell the
package's errors apart can catch :class:`RobosuiteSAError`.
"""

from __future__ import annotations

import math
import numbers
import os
from pathlib import Path

__all__ = [
    "InvalidConfig",
    "InvalidInput",
    "RobosuiteSAError",
    "UnknownName",
    "check_number",
    "check_output_dir",
    "is_number",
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


def is_number(value: object) -> bool:
    """True for a finite real number: int, float or a numpy scalar, but not a bool."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        return False
    if type(value).__name__ == "bool_":  # numpy.bool_ is registered as no number, but be sure
        return False
    return math.isfinite(float(value))


def check_number(
    name: str,
    value: object,
    lo: float,
    hi: float,
    *,
    lo_open: bool = False,
    hi_open: bool = False,
    unit: str = "",
) -> float:
    """``value`` as a float if it is a finite number in the range, else InvalidConfig.

    Numpy scalars (``np.int64(60)``, ``np.float32(0.1)``) count as numbers; strings, None and
    bools do not. The message names the field, the range and what was given.
    """
    left, right = "(" if lo_open else "[", ")" if hi_open else "]"
    allowed = f"{left}{lo}, {hi}{right}{unit}"
    if not is_number(value):
        raise InvalidConfig(
            f"`{name}` must be a finite number in the range {allowed}, got {value!r} "
            f"({type(value).__name__})"
        )
    x = float(value)  # type: ignore[arg-type]
    if (x <= lo if lo_open else x < lo) or (x >= hi if hi_open else x > hi):
        raise InvalidConfig(f"`{name}` must be in the range {allowed}, got {value!r}")
    return x


def check_output_dir(directory: Path, flag: str = "--out") -> Path:
    """``directory`` as an output directory, created now (before any simulation starts).

    Raises:
        InvalidConfig: if it is a file, cannot be created or is not writable; the message
            names ``flag``.
    """
    if directory.exists() and not directory.is_dir():
        raise InvalidConfig(f"{flag} {directory} is a file; give a directory")
    try:
        directory.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InvalidConfig(f"{flag} {directory}: cannot create it ({exc.strerror})") from exc
    if not os.access(directory, os.W_OK | os.X_OK):
        raise InvalidConfig(f"{flag} {directory} is not writable")
    return directory
