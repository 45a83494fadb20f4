"""The SDL backends on their own, driven by SDL virtual pads (no robosuite env)."""

from __future__ import annotations

import pygame
import pytest

from robosuite_sa.devices import VirtualPad
from robosuite_sa.devices.backends import (
    ControllerBackend,
    JoystickBackend,
    PadBackend,
    open_backend,
    start_sdl,
)


def test_a_backend_must_implement_every_method() -> None:
    with pytest.raises(TypeError, match="abstract"):
        PadBackend()  # type: ignore[abstract]

    class Partial(PadBackend):
        def attached(self) -> bool:
            return True

    with pytest.raises(TypeError, match="read_axis"):
        Partial()  # type: ignore[abstract]


@pytest.mark.parametrize(
    ("layout", "kind"),
    [(None, ControllerBackend), ("f310_xinput", JoystickBackend), ("f310_dinput", JoystickBackend)],
    ids=["controller", "f310_xinput", "f310_dinput"],
)
def test_levels_and_events_read_in_standard_names(layout: str | None, kind: type) -> None:
    start_sdl()
    with VirtualPad(layout) as pad:
        backend = open_backend(pad.device_index, None)
        try:
            assert isinstance(backend, kind)
            assert backend.attached()
            pygame.event.get()  # drop the device-added events
            pad.set_stick("left", 0.5, 1.0)  # up is SDL-negative
            pad.press("x")
            pad.set_hat(1, 0)
            updates = [u for e in pygame.event.get() for u in backend.translate(e)]
            assert backend.read_axis("leftx") == pytest.approx(0.5, abs=1e-4)
            assert backend.read_axis("lefty") == pytest.approx(-1.0, abs=1e-4)
            assert backend.read_button("x") and not backend.read_button("y")
            assert backend.read_button("dpright") and not backend.read_button("dpleft")
            assert ("button", "x", 1.0) in updates
            axes = {name: value for kind_, name, value in updates if kind_ == "axis"}
            assert axes["lefty"] == pytest.approx(-1.0, abs=1e-4)
            pad.detach()
            pygame.event.get()
            assert not backend.attached()  # unplugged, seen before it is closed
        finally:
            backend.close()
