"""Which modes show the interface."""

from __future__ import annotations

import enum

import pytest

from robosuite_sa.assist import MODES
from robosuite_sa.errors import UnknownName
from robosuite_sa.render import shows_interface


@pytest.mark.parametrize(
    ("mode", "shown"),
    [("teleop", False), ("learning", False), ("communication", True), ("aligned", True)],
)
def test_interface_is_shown_only_in_communication_and_aligned(mode: str, shown: bool) -> None:
    assert shows_interface(mode) is shown


def test_every_mode_of_the_core_is_known() -> None:
    for mode in MODES:
        shows_interface(mode)


@pytest.mark.parametrize("mode", ["auto", "Aligned", "", None, 3])
def test_unknown_mode_lists_the_modes(mode: object) -> None:
    with pytest.raises(UnknownName) as err:
        shows_interface(mode)  # type: ignore[arg-type]
    for name in MODES:
        assert name in str(err.value)


def test_a_str_enum_mode_is_accepted() -> None:
    class Mode(str, enum.Enum):
        ALIGNED = "aligned"
        LEARNING = "learning"

    assert shows_interface(Mode.ALIGNED)
    assert not shows_interface(Mode.LEARNING)
