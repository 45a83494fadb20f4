"""An X server of one's own, for the apps' windows on a machine without a display.

:class:`VirtualDisplay` starts Xvfb (Debian: ``apt-get install xvfb``) on a free display
number and stops it; the window tests and ``benchmarks/bench_realtime.py`` open teleop's and
collection's windows on one, and a person can watch an app there with a screenshot::

    with VirtualDisplay() as display:        # e.g. ":1"
        subprocess.run(["robosuite-sa-teleop", ...], env={**os.environ, "DISPLAY": display})
"""

from __future__ import annotations

import os
import select
import shutil
import subprocess

from robosuite_sa.errors import RobosuiteSAError

__all__ = ["VirtualDisplay", "XvfbError"]


class XvfbError(RobosuiteSAError, RuntimeError):
    """Xvfb is not installed, or did not start."""


class VirtualDisplay:
    """An Xvfb server, started on entering (or :meth:`start`) and stopped on leaving.

    Args:
        width: the screen's width in pixels.
        height: the screen's height in pixels.
        timeout: seconds to wait for the server to be ready.

    Attributes:
        display: the display's name (``":N"``) once started.
    """

    def __init__(self, width: int = 1024, height: int = 768, *, timeout: float = 20.0) -> None:
        self.width, self.height, self.timeout = int(width), int(height), float(timeout)
        self.display: str | None = None
        self._server: subprocess.Popen[bytes] | None = None
        self._pipe: int | None = None

    def start(self) -> str:
        """Start the server (24-bit colour, no TCP); returns the display's name.

        Raises:
            XvfbError: without Xvfb on the PATH, or when it is not ready within the timeout.
        """
        xvfb = shutil.which("Xvfb")
        if xvfb is None:
            raise XvfbError("Xvfb is not installed (Debian: apt-get install xvfb)")
        read, write = os.pipe()
        screen = f"{self.width}x{self.height}x24"  # 24 bits: pixels read back exactly
        self._server = subprocess.Popen(
            [xvfb, "-displayfd", str(write), "-screen", "0", screen, "-nolisten", "tcp"],
            pass_fds=(write,),
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
        os.close(write)
        # Xvfb writes the display number it chose once it accepts clients. The pipe stays
        # open while it runs: with its read end closed, Xvfb accepts no client (measured).
        self._pipe = read
        ready, _, _ = select.select([read], [], [], self.timeout)
        number = os.read(read, 32).decode().strip() if ready else ""
        if not number:
            self.stop()
            raise XvfbError(f"Xvfb did not start within {self.timeout:.0f} s")
        self.display = f":{number}"
        return self.display

    def stop(self) -> None:
        """Stop the server (nothing if it is not running)."""
        if self._server is not None:
            self._server.terminate()
            self._server.wait(10)
            self._server = None
        if self._pipe is not None:
            os.close(self._pipe)
            self._pipe = None
        self.display = None

    def __enter__(self) -> str:
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.stop()
