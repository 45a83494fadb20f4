"""Which assistance modes show the robot's belief to the operator.

The paper compares a shared-autonomy baseline without and with an interface that shows the
belief, and its own method, which shows it too (docs/design.md, "Modes"):

| mode            | interface shown |
|-----------------|-----------------|
| ``teleop``      | no              |
| ``learning``    | no              |
| ``communication`` | yes           |
| ``aligned``     | yes             |
"""

from __future__ import annotations

from robosuite_sa.assist.config import INTERFACE_MODES, MODES
from robosuite_sa.errors import unknown_name

__all__ = ["INTERFACE_MODES", "MODES", "check_mode", "shows_interface"]


def check_mode(mode: object) -> str:
    """Return ``mode`` as one of :data:`MODES`.

    Accepts the plain string or any object whose ``value`` is that string (a ``str`` enum), so
    a mode enum defined elsewhere works unchanged. Names are case-sensitive: command-line
    parsing is where case folding belongs.

    Raises:
        UnknownName: listing :data:`MODES` when ``mode`` is not one of them.
    """
    value = getattr(mode, "value", mode)
    if not isinstance(value, str) or value not in MODES:
        raise unknown_name("mode", mode, MODES)
    return value


def shows_interface(mode: str) -> bool:
    """Whether the belief interface is shown to the operator in ``mode``.

    True in ``communication`` and ``aligned``, false in ``teleop`` and ``learning``.

    Raises:
        UnknownName: listing the modes when ``mode`` is not one of them.
    """
    return check_mode(mode) in INTERFACE_MODES
