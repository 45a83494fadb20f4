"""The package's argument checks, in one place (the errors they raise live in errors.py).

Every config of the package (``AssistConfig``, ``GamepadConfig``, ``OverlayStyle``,
``OperatorParams``, ``CollectionSettings``) checks its fields with these, so a bad value gives
the same kind of message everywhere: the field, the allowed range or names, and what was given.
The array arguments of the calls (positions, actions, beliefs) are checked by
:func:`check_array` and :func:`check_belief` in the same way: the argument, the shape or entry
found, and what is allowed.

Only numpy and the standard library are imported here: the assistance core uses these checks
and must stay free of the simulator.
"""

from __future__ import annotations

import math
import numbers
import os
import reprlib
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike, NDArray

from robosuite_sa.errors import (
    InvalidConfig,
    InvalidInput,
    RobosuiteSAError,
    disk_full,
    is_no_space,
    unknown_name,
)

__all__ = [
    "BELIEF_TOLERANCE",
    "SEED_LIMIT",
    "check_array",
    "check_belief",
    "check_choice",
    "check_color",
    "check_int",
    "check_number",
    "check_output_dir",
    "check_seed",
    "has_display",
    "is_number",
    "read_json_file",
]


def read_json_file(path: str | Path, what: str) -> object:
    """The JSON document in ``path``.

    Raises:
        InvalidConfig: ``PATH: no such WHAT`` for a missing file, ``PATH is not a readable
            JSON file: ...`` for one that cannot be read or parsed.
    """
    import json

    try:
        return json.loads(Path(path).read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise InvalidConfig(f"{path}: no such {what}") from None
    except (OSError, ValueError) as exc:
        raise InvalidConfig(f"{path} is not a readable JSON file: {exc}") from exc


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


def check_int(
    name: str,
    value: object,
    lo: int,
    hi: int | None = None,
    *,
    none_ok: bool = False,
    error: type[RobosuiteSAError] = InvalidConfig,
) -> int | None:
    """``value`` as an int if it is an integer in ``[lo, hi]`` (``hi`` None: no upper end),
    or None when ``none_ok``; else ``error`` naming the field, the range and what was given.
    Bools are not integers here; numpy integers are."""
    if value is None and none_ok:
        return None
    if (
        isinstance(value, bool)
        or not isinstance(value, numbers.Integral)
        or value < lo
        or (hi is not None and value > hi)
    ):
        allowed = f"in [{lo}, {hi}]" if hi is not None else f"of at least {lo}"
        raise error(
            f"`{name}` must be an integer {allowed}{' or None' if none_ok else ''}, got {value!r}"
        )
    return int(value)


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


BELIEF_TOLERANCE = 1e-6
"""How far from one the sum of a normalised belief may be (float round-off), by default."""

_FEW = 16  # up to this many entries of a vector, Python floats are cheaper than numpy calls
_SHOWN = 12  # arrays of up to this many entries are shown whole in a message


def check_array(
    value: ArrayLike,
    name: str,
    *,
    shape: tuple[int | str, ...] | None = None,
    finite: bool = True,
    low: float | None = None,
    high: float | None = None,
    nonempty: bool = False,
    copy: bool = False,
    shape_note: str = "",
) -> NDArray[np.float64]:
    """``value`` as a float64 array if it passes the checks asked for, else InvalidInput.

    The checks run in this order: numeric, ``shape``, ``nonempty``, ``finite``, ``low`` and
    ``high``. The message names ``name`` and the first check that failed, what was found
    (the shape, or the first offending entry with its index, and the array itself if it is
    small) and what is allowed. The checks run on every control step of some callers, so
    they copy nothing: only ``copy``, or a ``value`` that is not yet a float64 array, makes
    a new array.

    Args:
        value: the array, or anything numpy reads as one (a list, a tuple, a scalar).
        name: the argument's name, shown in backticks.
        shape: the shape required, one entry per axis: an ``int`` is that length, a ``str``
            names an axis of any length (``("T", "A")`` is any 2-D array). None: any shape.
        finite: refuse NaN and inf.
        low: the smallest value an entry may have (None: no bound). NaN entries are not
            compared with the bounds, so with ``finite=False`` they pass. The message shows
            the bounds to 6 significant digits (``1 + 1e-9`` as ``1``).
        high: the largest value an entry may have (None: no bound).
        nonempty: require at least one entry along the first axis (a row of a 2-D array).
        copy: return a new array even when ``value`` already is a float64 array, for a caller
            that changes it or makes it read-only; otherwise ``value`` itself may be returned.
        shape_note: what fixes the required shape, said after it (``"for 2 goal names"``).

    Returns:
        The array, of dtype float64.

    Raises:
        InvalidInput: if ``value`` is not numeric, has another shape, is empty although
            ``nonempty``, holds NaN or inf although ``finite``, or an entry beyond ``low`` or
            ``high``.
    """
    try:
        arr = np.array(value, dtype=np.float64) if copy else np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        of_shape = "" if shape is None else f" of shape {_shape_text(shape)}"
        raise InvalidInput(
            f"`{name}` must be a numeric array{of_shape}, got {reprlib.repr(value)}: its "
            f"entries must be numeric ({exc})"
        ) from exc
    # The shape tuple is read once: the array's attributes cost more than a tuple's items.
    found = arr.shape
    # A fixed shape is one tuple comparison; only named axes need the comparison per axis.
    if shape is not None and found != shape and not _shape_fits(found, shape):
        note = f" {shape_note}" if shape_note else ""
        raise InvalidInput(
            f"`{name}` must have shape {_shape_text(shape)}{note}, got shape {_shape_text(found)}"
        )
    if nonempty and (not found or found[0] == 0):
        kind = "" if shape is None else f" {_shape_text(shape)}"
        raise InvalidInput(
            f"`{name}` must be a non-empty{kind} array, got shape {_shape_text(found)}"
        )
    if finite:
        if len(found) == 1 and found[0] <= _FEW:
            ok = all(map(math.isfinite, arr.tolist()))
        else:
            ok = bool(np.isfinite(arr).all())
        if not ok:
            raise InvalidInput(
                f"`{name}` must be finite (no NaN or inf), got {_found(arr, ~np.isfinite(arr))}"
            )
    for bound, beyond in ((low, np.less), (high, np.greater)):
        if bound is not None and beyond(arr, bound).any():
            raise InvalidInput(
                f"`{name}` entries must be {_range_text(low, high)}, "
                f"got {_found(arr, beyond(arr, bound))}"
            )
    return arr


def _range_text(low: float | None, high: float | None) -> str:
    """The allowed range, its bounds to 6 significant digits: ``in [0, 1]``, ``>= 0``."""
    if low is not None and high is not None:
        return f"in [{low:g}, {high:g}]"
    return f">= {low:g}" if low is not None else f"<= {high:g}"


def check_belief(
    value: ArrayLike,
    name: str,
    *,
    size: int | None = None,
    normalised: bool = True,
    tolerance: float = BELIEF_TOLERANCE,
    copy: bool = False,
    shape_note: str = "",
) -> NDArray[np.float64]:
    """``value`` as a float64 belief over goals if it is one, else InvalidInput.

    A belief is a non-empty 1-D vector (of ``size`` entries if given), finite and
    non-negative, that sums to one within ``tolerance``. With ``normalised=False`` any
    positive sum will do: a prior or marker weights, which the caller scales.

    Args:
        value: the vector, or anything numpy reads as one.
        name: the argument's name, shown in backticks.
        size: the number of entries required (the number of goals); None: any, at least one.
        normalised: require the sum to be one within ``tolerance``, not only positive.
        tolerance: how far from one the sum may be.
        copy: as for :func:`check_array`.
        shape_note: what fixes ``size``, said after the shape (``"for 3 goals"``).

    Returns:
        The vector, of dtype float64 (unchanged: not normalised here).

    Raises:
        InvalidInput: as :func:`check_array` for a value that is not a finite non-empty
            vector of ``size`` entries; for a negative entry; for a sum that is not one
            within ``tolerance`` (or, with ``normalised=False``, not positive).
    """
    b = check_array(
        value,
        name,
        shape=("G",) if size is None else (size,),
        nonempty=True,
        copy=copy,
        shape_note=shape_note,
    )
    if normalised:
        allowed = f"a probability vector (non-negative, summing to 1 within {tolerance:g})"
    else:
        allowed = "non-negative with a positive sum"
    if (b < 0.0).any():
        raise InvalidInput(f"`{name}` must be {allowed}, got {_found(b, b < 0.0)}")
    total = float(b.sum())
    if (abs(total - 1.0) > tolerance) if normalised else not total > 0.0:
        shown = f" for {b.tolist()}" if b.size <= _SHOWN else ""
        raise InvalidInput(f"`{name}` must be {allowed}, got a sum of {total!r}{shown}")
    return b


def _shape_fits(found: tuple[int, ...], shape: tuple[int | str, ...]) -> bool:
    """Whether ``found`` has the axes of ``shape``, of its lengths where they are numbers."""
    return len(found) == len(shape) and all(
        isinstance(want, str) or want == got for want, got in zip(shape, found, strict=True)
    )


def _shape_text(shape: tuple[int | str, ...]) -> str:
    """``shape`` as Python writes a tuple: ``(3,)``, ``(T, A)``, ``()``."""
    axes = [str(axis) for axis in shape]
    return f"({axes[0]},)" if len(axes) == 1 else f"({', '.join(axes)})"


def _found(arr: NDArray[np.float64], bad: NDArray[np.bool_]) -> str:
    """The first entry of ``arr`` where ``bad`` holds, its index, and ``arr`` if it is small."""
    if arr.ndim == 0:
        return repr(float(arr))
    index = tuple(int(i) for i in np.argwhere(bad)[0])
    where = index[0] if len(index) == 1 else index
    shown = f" of {arr.tolist()}" if arr.size <= _SHOWN else f" (shape {_shape_text(arr.shape)})"
    return f"{float(arr[index])!r} at index {where}{shown}"


def has_display() -> bool:
    """Whether a window can be shown here (X11's ``DISPLAY`` or ``WAYLAND_DISPLAY`` is set)."""
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))
