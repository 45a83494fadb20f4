"""The package's argument checks, in one place (the errors they raise live in errors.py).

Every config of the package (``AssistConfig``, ``GamepadConfig``, ``OverlayStyle``,
``OperatorParams``, ``CollectionSettings``) checks its fields with these, so a bad value gives
the same kind of message everywhere: the field, the allowed range or names, and what was given.
"""

from __future__ import annotations

import math
import numbers
import os
from collections.abc import Sequence
from pathlib import Path

from robosuite_sa.errors import (
    InvalidConfig,
    RobosuiteSAError,
    disk_full,
    is_no_space,
    unknown_name,
)

__all__ = [
    "SEED_LIMIT",
    "check_choice",
    "check_color",
    "check_number",
    "check_output_dir",
    "check_seed",
    "has_display",
    "is_number",
]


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
    error: type[RobosuiteSAError] = InvalidConfig,
) -> float:
    """``value`` as a float if it is a finite number in the range, else ``error``.

    ``lo_open``/``hi_open`` exclude that end of the range. Numpy scalars (``np.int64(60)``,
    ``np.float32(0.1)``) count as numbers; strings, None and bools do not. The message names
    the field, the range and what was given. ``error`` is :class:`InvalidConfig` for settings
    and :class:`~robosuite_sa.errors.InvalidInput` for per-call inputs.
    """
    left, right = "(" if lo_open else "[", ")" if hi_open else "]"
    allowed = f"{left}{lo}, {hi}{right}{unit}"
    if not is_number(value):
        raise error(
            f"`{name}` must be a finite number in the range {allowed}, got {value!r} "
            f"({type(value).__name__})"
        )
    x = float(value)  # type: ignore[arg-type]
    if (x <= lo if lo_open else x < lo) or (x >= hi if hi_open else x > hi):
        raise error(f"`{name}` must be in the range {allowed}, got {value!r}")
    return x


SEED_LIMIT = 2**63
"""Seeds are integers in ``[0, 2**63)``: what NumPy's generators and an HDF5 int64 hold."""


def check_seed(value: object, label: str = "`seed`") -> int:
    """``value`` as an int if it is an integer in ``[0, 2**63)``, else InvalidConfig.

    The one seed check of every app and config (a seed that passed and then failed writing
    the episode lost it). ``label`` names it: ``--seed`` on a command line, a field name in
    backticks in a file or a config.
    """
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise InvalidConfig(
            f"{label} must be an integer in the range [0, 2**63), got {value!r} "
            f"({type(value).__name__})"
        )
    if not 0 <= int(value) < SEED_LIMIT:
        raise InvalidConfig(f"{label} must be in the range [0, 2**63), got {value!r}")
    return int(value)


def check_choice(kind: str, value: object, allowed: Sequence[str]) -> str:
    """``value`` if it is one of ``allowed``, else :class:`~robosuite_sa.errors.UnknownName`
    listing them."""
    if not isinstance(value, str) or value not in allowed:
        raise unknown_name(kind, value, tuple(allowed))
    return value


def check_color(name: str, value: Sequence[int]) -> tuple[int, int, int]:
    """``value`` as an RGB triple of integers in [0, 255], else InvalidConfig."""
    try:
        rgb = tuple(int(c) for c in value)
    except (TypeError, ValueError) as exc:
        raise InvalidConfig(f"`{name}` must be three integers in [0, 255], got {value!r}") from exc
    if len(rgb) != 3 or any(not 0 <= c <= 255 for c in rgb):
        raise InvalidConfig(f"`{name}` must be three integers in [0, 255], got {value!r}")
    return (rgb[0], rgb[1], rgb[2])


def check_output_dir(directory: Path, flag: str = "--out") -> Path:
    """``directory`` as an output directory, created now (before any simulation starts).

    Raises:
        InvalidConfig: if it is a file, cannot be created or is not writable; the message
            names ``flag``.
        DiskFull: if the disk is too full to create it.
    """
    if directory.exists() and not directory.is_dir():
        raise InvalidConfig(f"{flag} {directory} is a file; give a directory")
    try:
        directory.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        if is_no_space(exc):
            raise disk_full(directory.parent, f"cannot create {flag} {directory}") from None
        raise InvalidConfig(f"{flag} {directory}: cannot create it ({exc.strerror})") from exc
    if not os.access(directory, os.W_OK | os.X_OK):
        raise InvalidConfig(f"{flag} {directory} is not writable")
    return directory


def has_display() -> bool:
    """Whether a window can be shown here (X11's ``DISPLAY`` or ``WAYLAND_DISPLAY`` is set)."""
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))
